#pragma once
// A small dense linear program with bounded variables, solved in place (no allocation,
// no exceptions, a bounded number of pivots):
//
//   minimize c^T x   subject to   A x = b,   0 <= x_j <= ub_j   (j < n),
//
// for m <= M equality rows and n <= V variables (the capacities are template arguments).
// It is the planner of the near-minimum-time controller's horizon rule (m = states,
// n = 2 inputs x horizon), where m is small and n a few hundred.
//
// Method: the bounded-variable primal simplex on a full tableau (Dantzig's rule, Bland's
// smallest-index rule after a run of degenerate pivots, so that it cannot cycle). Phase 1
// starts from x = 0 with one artificial variable per row and minimises their sum; the
// problem is feasible when that sum reaches `tolerance` (scaled by 1 + |b|_1). Phase 2 keeps
// any artificial still basic fixed at 0 and minimises c^T x. Each pivot costs m n
// operations; at most `max_pivots` pivots are made over both phases.
//
// Warm start: start_at_upper(j) makes phase 1 start with x_j at its upper bound instead of 0
// (the artificials then carry the residual b - A x_start). A caller that knows a nearly
// optimal point (a receding-horizon plan shifted by one sample) puts each variable at the
// bound nearer to it, and phase 1 has only the residual to remove. The program solved is the
// same: the feasibility test keeps its tolerance scaled by 1 + |b|_1 of the original b, and
// the optimum is the same (a different vertex only where several have the optimal cost).
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace rtmanip {

enum class LpStatus {
  optimal,     ///< feasible, and no variable improves c^T x
  infeasible,  ///< phase 1 ended (optimal or at max_pivots) with the artificial sum above tolerance
  pivot_limit,  ///< max_pivots reached in phase 2: the point is feasible, maybe not optimal
  bad_input,    ///< sizes out of capacity, or non-finite data
};

template <class Scalar, int M, int V>
class BoundedLp {
 public:
  static constexpr int kRows = M;
  static constexpr int kVars = V;
  static constexpr int kCols = V + M;  // variables, then one artificial per row

  /// Sets the sizes and clears A, b, c and the bounds (within the sizes: nothing outside
  /// them is read).
  void resize(int rows, int vars) noexcept {
    m_ = rows;
    n_ = vars;
    ok_ = rows >= 1 && rows <= M && vars >= 1 && vars <= V;
    if (!ok_) m_ = n_ = 0;
    for (int i = 0; i < m_; ++i) std::fill_n(t_[idx(i)].begin(), n_, Scalar(0));
    b_.fill(Scalar(0));
    std::fill_n(c_.begin(), n_, Scalar(0));
    std::fill_n(ub_.begin(), n_, Scalar(0));
    std::fill_n(start_upper_.begin(), n_, false);
  }
  [[nodiscard]] int rows() const noexcept { return m_; }
  [[nodiscard]] int vars() const noexcept { return n_; }
  Scalar& a(int i, int j) noexcept { return t_[idx(i)][idx(j)]; }
  Scalar& b(int i) noexcept { return b_[idx(i)]; }
  Scalar& cost(int j) noexcept { return c_[idx(j)]; }
  Scalar& upper(int j) noexcept { return ub_[idx(j)]; }
  /// Phase 1 starts with x_j at its upper bound (default: at 0). Cleared by resize().
  void start_at_upper(int j, bool at_upper = true) noexcept { start_upper_[idx(j)] = at_upper; }

  /// Solves; A, b and the bounds are overwritten by the tableau (set them again before the
  /// next solve). The solution is read with x(j).
  LpStatus solve(int max_pivots, Scalar tolerance) noexcept {
    pivots_ = 0;
    feasible_ = false;
    status_ = LpStatus::bad_input;
    if (!ok_ || !(tolerance > Scalar(0))) return status_;
    for (int i = 0; i < m_; ++i) {
      if (!std::isfinite(b_[idx(i)])) return status_;
      for (int j = 0; j < n_; ++j)
        if (!std::isfinite(t_[idx(i)][idx(j)])) return status_;
    }
    for (int j = 0; j < n_; ++j)
      if (!(ub_[idx(j)] >= Scalar(0)) || !std::isfinite(ub_[idx(j)]) || !std::isfinite(c_[idx(j)]))
        return status_;
    // Start: every variable at its lower bound 0, rows signed so that b >= 0, the
    // artificials basic. (The artificials' columns of the tableau are never read: they
    // never re-enter and the ratio test reads only the entering column, so they are not
    // stored, and every row operation runs over the n structural columns only.)
    Scalar bnorm = Scalar(0);
    for (int i = 0; i < m_; ++i) bnorm += std::abs(b_[idx(i)]);
    // Variables started at their upper bound move their columns to the right-hand side.
    for (int j = 0; j < n_; ++j) {
      upper_[idx(j)] = start_upper_[idx(j)];
      if (!start_upper_[idx(j)]) continue;
      const Scalar u = ub_[idx(j)];
      for (int i = 0; i < m_; ++i) b_[idx(i)] -= t_[idx(i)][idx(j)] * u;
    }
    for (int i = 0; i < m_; ++i) {
      if (b_[idx(i)] < Scalar(0)) {
        b_[idx(i)] = -b_[idx(i)];
        for (int j = 0; j < n_; ++j) t_[idx(i)][idx(j)] = -t_[idx(i)][idx(j)];
      }
      basis_[idx(i)] = V + i;
      xb_[idx(i)] = b_[idx(i)];
    }
    for (int j = n_; j < kCols; ++j) upper_[idx(j)] = false;
    for (int j = 0; j < n_; ++j) basic_[idx(j)] = false;
    for (int k = 0; k < m_; ++k) ub_[idx(V + k)] = std::numeric_limits<Scalar>::infinity();
    const Scalar feas_tol = tolerance * (Scalar(1) + bnorm);

    // Phase 1: minimise the artificial sum.
    set_phase_costs(true);
    LpStatus st = iterate(max_pivots);
    if (st == LpStatus::bad_input) return status_ = st;
    Scalar infeas = Scalar(0);
    for (int i = 0; i < m_; ++i)
      if (basis_[idx(i)] >= V) infeas += xb_[idx(i)];
    if (infeas > feas_tol) return status_ = LpStatus::infeasible;
    feasible_ = true;
    // Phase 2: artificials fixed at 0.
    for (int k = 0; k < m_; ++k) ub_[idx(V + k)] = Scalar(0);
    for (int i = 0; i < m_; ++i)
      if (basis_[idx(i)] >= V) xb_[idx(i)] = Scalar(0);
    set_phase_costs(false);
    st = iterate(max_pivots);
    return status_ = st;
  }

  /// x_j of the last solve (0 <= x_j <= ub_j).
  [[nodiscard]] Scalar x(int j) const noexcept {
    for (int i = 0; i < m_; ++i)
      if (basis_[idx(i)] == j) return std::clamp(xb_[idx(i)], Scalar(0), ub_[idx(j)]);
    return upper_[idx(j)] ? ub_[idx(j)] : Scalar(0);
  }
  [[nodiscard]] int pivots() const noexcept { return pivots_; }
  [[nodiscard]] LpStatus status() const noexcept { return status_; }
  /// True when the last solve reached a feasible point (optimal, or pivot_limit in phase 2).
  [[nodiscard]] bool feasible() const noexcept { return feasible_; }

 private:
  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }

  void set_phase_costs(bool phase1) noexcept {
    // Reduced costs d_j = c_j - c_B^T T_j over the structural columns.
    for (int j = 0; j < n_; ++j) {
      Scalar cj = phase1 ? Scalar(0) : c_[idx(j)];
      for (int i = 0; i < m_; ++i) {
        const int bj = basis_[idx(i)];
        const Scalar cb =
            phase1 ? (bj >= V ? Scalar(1) : Scalar(0)) : (bj >= V ? Scalar(0) : c_[idx(bj)]);
        cj -= cb * t_[idx(i)][idx(j)];
      }
      d_[idx(j)] = cj;
    }
  }

  LpStatus iterate(int max_pivots) noexcept {
    constexpr Scalar eps = std::numeric_limits<Scalar>::epsilon();
    const Scalar dtol = Scalar(1e3) * eps;
    const Scalar ptol = std::sqrt(eps) * Scalar(1e-2);
    int degenerate = 0;
    while (true) {
      // Entering column: an improving non-basic variable (artificials never re-enter).
      const bool bland = degenerate > 2 * (m_ + 1);
      int enter = -1;
      Scalar best = Scalar(0);
      for (int j = 0; j < n_; ++j) {
        if (basic_[idx(j)]) continue;
        const Scalar dj = d_[idx(j)];
        const Scalar gain = upper_[idx(j)] ? dj : -dj;  // > 0 improves
        if (gain > dtol && (enter < 0 || (!bland && gain > best))) {
          enter = j;
          best = gain;
          if (bland) break;
        }
      }
      if (enter < 0) return LpStatus::optimal;
      if (pivots_ >= max_pivots) return LpStatus::pivot_limit;
      ++pivots_;
      const Scalar s = upper_[idx(enter)] ? Scalar(-1) : Scalar(1);  // direction of x_enter
      // Ratio test: the entering variable's own bound, then each basic variable's.
      Scalar theta = ub_[idx(enter)];
      int leave = -1;
      bool leave_to_upper = false;
      for (int i = 0; i < m_; ++i) {
        const Scalar alpha = s * t_[idx(i)][idx(enter)];  // x_B(i) changes by -alpha theta
        const int bj = basis_[idx(i)];
        Scalar lim;
        bool to_upper;
        if (alpha > ptol) {
          lim = xb_[idx(i)] / alpha;
          to_upper = false;
        } else if (alpha < -ptol && std::isfinite(ub_[idx(bj)])) {
          lim = (ub_[idx(bj)] - xb_[idx(i)]) / (-alpha);
          to_upper = true;
        } else {
          continue;
        }
        lim = std::max(lim, Scalar(0));
        if (lim < theta || (leave >= 0 && lim == theta && bj < basis_[idx(leave)])) {
          theta = lim;
          leave = i;
          leave_to_upper = to_upper;
        }
      }
      if (!std::isfinite(theta)) return LpStatus::bad_input;  // unbounded: cannot happen
      degenerate = theta <= ptol ? degenerate + 1 : 0;
      for (int i = 0; i < m_; ++i) xb_[idx(i)] -= s * theta * t_[idx(i)][idx(enter)];
      if (leave < 0) {  // the entering variable moves to its other bound
        upper_[idx(enter)] = !upper_[idx(enter)];
        continue;
      }
      const Scalar enter_value = upper_[idx(enter)] ? ub_[idx(enter)] - theta : theta;
      const int out = basis_[idx(leave)];
      upper_[idx(out)] = leave_to_upper;
      upper_[idx(enter)] = false;
      // Pivot on (leave, enter).
      // (Row operations through Eigen maps, which vectorise them; the same operations
      // element by element.)
      using RowMap = Eigen::Map<Eigen::Array<Scalar, Eigen::Dynamic, 1>>;
      const Scalar piv = t_[idx(leave)][idx(enter)];
      RowMap prow(t_[idx(leave)].data(), n_);
      prow /= piv;
      for (int i = 0; i < m_; ++i) {
        if (i == leave) continue;
        const Scalar f = t_[idx(i)][idx(enter)];
        if (f == Scalar(0)) continue;
        RowMap(t_[idx(i)].data(), n_) -= f * prow;
      }
      const Scalar fd = d_[idx(enter)];
      RowMap(d_.data(), n_) -= fd * prow;
      if (out < V) basic_[idx(out)] = false;
      basic_[idx(enter)] = true;
      basis_[idx(leave)] = enter;
      xb_[idx(leave)] = enter_value;
    }
  }

  std::array<std::array<Scalar, static_cast<std::size_t>(V)>, static_cast<std::size_t>(M)> t_{};
  std::array<Scalar, static_cast<std::size_t>(M)> b_{};
  std::array<Scalar, static_cast<std::size_t>(M)> xb_{};
  std::array<int, static_cast<std::size_t>(M)> basis_{};
  std::array<Scalar, static_cast<std::size_t>(kCols)> c_{};
  std::array<Scalar, static_cast<std::size_t>(kCols)> ub_{};
  std::array<Scalar, static_cast<std::size_t>(kCols)> d_{};
  std::array<bool, static_cast<std::size_t>(kCols)> upper_{};
  std::array<bool, static_cast<std::size_t>(V)> basic_{};        ///< structural column in the basis
  std::array<bool, static_cast<std::size_t>(V)> start_upper_{};  ///< warm start (phase 1)
  int m_ = 0, n_ = 0;
  int pivots_ = 0;
  bool ok_ = false;
  bool feasible_ = false;
  LpStatus status_ = LpStatus::bad_input;
};

}  // namespace rtmanip
