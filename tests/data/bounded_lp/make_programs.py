#!/usr/bin/env python3
"""Random bounded linear programs of the near-minimum-time controller's form, solved by
HiGHS (scipy.optimize.linprog), for tests/core/test_bounded_lp.cpp.

The controller's minimum_time_plan (include/rtmanip/control/near_min_time.hpp, try_plan)
asks, for a horizon of n samples of a plant with NX = 6 states and N = 3 inputs:

    minimize  sum_k w_k sum_i (p_ki + q_ki)
    s.t.      sum_k G_k U (p_k - q_k) = b           (6 equality rows)
              0 <= p_ki <= (U_i - U_f,i) / U_i,  0 <= q_ki <= (U_i + U_f,i) / U_i

with G_k = Phi^(n-1-k) Gamma the discretised plant's input-to-final-state maps, U the
torque limits, U_f the holding torque, w_k = (k + 1)^e and every row divided by its
largest coefficient. The programs below are built the same way from random plants (three
damped masses on springs, coupled, discretised exactly at h), random limits, holding
torques, exponents e in {0, 1, 2} and horizons up to the controller's capacity of 32
samples (2 N n = 192 variables). The right-hand side is A v for a random v strictly
inside the box (feasible by construction), or A v for a v well outside it, kept only
when the program is infeasible by a clear margin (min ||A x - b||_1 over the box above
1e-3 (1 + ||b||_1)), so that no case sits on the feasibility boundary.

HiGHS's dual simplex solves each program with primal and dual feasibility tolerances of
1e-10. The optimum value is then known to within

    value_tolerance = ||y||_inf * 6 * 2e-10 * (1 + ||b||_1) + 2e-10 * sum_j ub_j

y the equality rows' duals: each solver's point satisfies the rows to about 1e-10
(1 + ||b||_1) (rtmanip's phase 1 accepts an artificial sum up to 1.5e-10 (1 + ||b||_1),
HiGHS a violation of 1e-10 per row), which moves the optimum by at most ||y|| times the
row error; and a reduced cost within 1e-10 of optimal costs at most 1e-10 per unit of a
variable's range. The factor 2 covers both solvers.

Run with a Python that has numpy and scipy (e.g. /work/peers-venv/bin/python); it writes
programs.json beside itself. The tests read the JSON; CI does not run this script.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import scipy
from scipy.linalg import expm
from scipy.optimize import linprog

NX, N = 6, 3
SEED = 20240611
TOL = 1e-10


def plant(rng):
    """Phi, Gamma of three coupled damped masses on springs, discretised exactly at h."""
    m = rng.uniform(0.5, 3.0, N)
    k = rng.uniform(5.0, 60.0, N)
    c = rng.uniform(0.05, 2.0, N)
    kc = rng.uniform(0.0, 10.0)
    K = np.diag(k) + kc * (np.eye(N) * 2 - np.ones((N, N)))  # coupling: SPD for kc >= 0
    A = np.zeros((NX, NX))
    A[:N, N:] = np.eye(N)
    A[N:, :N] = -K / m[:, None]
    A[N:, N:] = -np.diag(c / m)
    B = np.zeros((NX, N))
    B[N:, :] = np.diag(1.0 / m)
    h = rng.choice([0.005, 0.01, 0.02])
    M = np.zeros((NX + N, NX + N))
    M[:NX, :NX] = A * h
    M[:NX, NX:] = B * h
    E = expm(M)
    return E[:NX, :NX], E[:NX, NX:]


def program(rng, n):
    """A, ub, cost of the controller's program for a horizon of n samples."""
    phi, gamma = plant(rng)
    u_max = rng.uniform(5.0, 50.0, N)
    u_f = u_max * rng.uniform(-0.6, 0.6, N)
    e = int(rng.integers(0, 3))
    cols = 2 * N * n
    A = np.zeros((NX, cols))
    ub = np.zeros(cols)
    cost = np.zeros(cols)
    acc = np.eye(NX)
    for k in range(n - 1, -1, -1):
        g = acc @ gamma
        w = float(k + 1) ** e
        for i in range(N):
            jp = 2 * (k * N + i)
            a = g[:, i] * u_max[i]
            A[:, jp], A[:, jp + 1] = a, -a
            ub[jp] = (u_max[i] - u_f[i]) / u_max[i]
            ub[jp + 1] = (u_max[i] + u_f[i]) / u_max[i]
            cost[jp] = cost[jp + 1] = w
        acc = acc @ phi
    A /= np.abs(A).max(axis=1, keepdims=True)
    return A, ub, cost


def solve(A, b, ub, cost):
    return linprog(cost, A_eq=A, b_eq=b, bounds=list(zip(np.zeros_like(ub), ub)), method="highs-ds",
                   options={"primal_feasibility_tolerance": TOL, "dual_feasibility_tolerance": TOL})


def infeasibility(A, b, ub):
    """min ||A x - b||_1 over the box (x, s+, s-): 0 for a feasible program."""
    m, n = A.shape
    c = np.concatenate([np.zeros(n), np.ones(2 * m)])
    Aeq = np.hstack([A, np.eye(m), -np.eye(m)])
    bounds = [(0.0, u) for u in ub] + [(0.0, None)] * (2 * m)
    r = linprog(c, A_eq=Aeq, b_eq=b, bounds=bounds, method="highs-ds")
    assert r.status == 0, r.message
    return r.fun


def main() -> int:
    rng = np.random.default_rng(SEED)
    out = []
    feasible_horizons = [1, 2, 4, 8, 12, 16, 20, 24, 28, 32, 32, 32, 32, 32, 32, 32]
    infeasible_horizons = [2, 8, 16, 32, 32, 32]
    for n in feasible_horizons:
        A, ub, cost = program(rng, n)
        v = ub * rng.uniform(0.05, 0.95, ub.size)
        b = A @ v
        out.append((A, b, ub, cost))
    for n in infeasible_horizons:
        while True:
            A, ub, cost = program(rng, n)
            v = ub * rng.uniform(0.0, 6.0, ub.size)
            b = A @ v
            if infeasibility(A, b, ub) > 1e-3 * (1.0 + np.abs(b).sum()):
                break
        out.append((A, b, ub, cost))
    programs = []
    for A, b, ub, cost in out:
        r = solve(A, b, ub, cost)
        assert r.status in (0, 2), r.message
        p = {"rows": int(A.shape[0]), "vars": int(A.shape[1]), "A": A.tolist(), "b": b.tolist(),
             "upper": ub.tolist(), "cost": cost.tolist(), "feasible": r.status == 0}
        if r.status == 0:
            y = np.asarray(r.eqlin.marginals)
            p["optimum"] = float(r.fun)
            p["value_tolerance"] = float(np.abs(y).max() * NX * 2 * TOL * (1.0 + np.abs(b).sum())
                                         + 2 * TOL * ub.sum())
        programs.append(p)
    doc = {
        "generator": "tests/data/bounded_lp/make_programs.py",
        "seed": SEED,
        "solver": f"scipy {scipy.__version__} linprog(method='highs-ds'), feasibility tolerances {TOL}",
        "programs": programs,
    }
    path = Path(__file__).resolve().parent / "programs.json"
    path.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    print(f"{path}: {len(programs)} programs, "
          f"{sum(p['feasible'] for p in programs)} feasible, largest {max(p['vars'] for p in programs)} variables")
    return 0


if __name__ == "__main__":
    sys.exit(main())
