#pragma once
#include <stdexcept>
#include <string>

namespace rtmanip::solvers {

/// A numerical solver failed. what() reads "<solver>: <where>: <detail>", e.g.
/// "CVODE: CV_TOO_MUCH_WORK at t = 1.234: ...", or "NLopt: root 3 on [a, b]: ...".
class SolverError : public std::runtime_error {
 public:
  SolverError(std::string solver, std::string where, const std::string& detail)
      : std::runtime_error(solver + ": " + where + ": " + detail),
        solver_(std::move(solver)),
        where_(std::move(where)) {}
  [[nodiscard]] const std::string& solver() const noexcept { return solver_; }
  [[nodiscard]] const std::string& where() const noexcept { return where_; }

 private:
  std::string solver_;
  std::string where_;
};

}  // namespace rtmanip::solvers
