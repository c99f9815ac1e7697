"""Seed 001 Monte Carlo: for delta = 0.01 ... 10 %, random parameter-error patterns of the
controller's model of the armature-driven arm, beside the Lyapunov certificate of
`rtmanip analyze` (max_certified_uncertainty, epsilon_bound); the empirical worst max error
over the move and worst final error against delta. Writes docs/img/seed001_monte_carlo.png.

A pattern draws every mass, length and motor constant of the controller's model
independently and uniformly within +-delta (controller.parameter_errors of
config/armature_arm/errors_by_joint.yaml, one entry per parameter and joint): m2, m3 (with
the payload), l2, l3, and R, L, K_e, K_T and J_rotor of each of the three drives, 19
parameters. The certificate is the one `analyze` gives for the paper's pattern (every
group -delta), the only pattern it takes.

    python examples/monte_carlo_seed001.py [--samples 500] [--jobs 2] [--client tcp://host:8786]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import rtmanip

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "config/armature_arm/errors_by_joint.yaml"
CERTIFIED = ROOT / "config/armature_arm/table1_err5_payload0.yaml"

# (group, joint) of every parameter drawn; joint 1's link is massless and has no length.
PARAMETERS = [("masses", 1), ("masses", 2), ("lengths", 1), ("lengths", 2)] + [
    (g, j) for g in ["resistance", "inductance", "back_emf", "torque_constant", "rotor_inertia"] for j in range(3)
]
MAX_STEPS = 20000
ZERO = {f"controller.parameter_errors.{g}.{j}": 0.0
        for g in ["masses", "lengths", "resistance", "inductance", "back_emf", "torque_constant", "rotor_inertia"]
        for j in range(3)}


def patterns(delta: float, n: int, seed: int):
    """n patterns, every parameter's relative error uniform on [-delta, delta]."""
    return rtmanip.random({f"controller.parameter_errors.{g}.{j}": rtmanip.uniform(-delta, delta)
                           for g, j in PARAMETERS}, n, seed=seed)


def certificate():
    """`rtmanip analyze` of the scenario: the Lyapunov robustness bound."""
    return rtmanip.load(CERTIFIED).run(command="analyze", timeseries=False).metrics


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=500, help="error patterns per delta")
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--client", default=None)
    ap.add_argument("--out", default=str(ROOT / "docs/img/seed001_monte_carlo.png"))
    a = ap.parse_args()
    # CVODE may take at most MAX_STEPS steps per 10 ms sample: a pattern whose loop diverges
    # otherwise keeps it stepping for minutes. The bound is the one the destabilisation test
    # (tests/armature_arm) checks against the paper's stable pattern; a run that exceeds it
    # fails (SolverError) and is counted as diverged.
    base = rtmanip.load(SCENARIO, set={"record_every": 200, "cvode.max_steps": MAX_STEPS, **ZERO})
    client = None
    if a.client:
        from dask.distributed import Client
        client = Client(a.client)
    # Below 1 % as well, on a log scale, down to the order of the certified delta (1.4e-4).
    deltas = np.array([0.01, 0.03, 0.1, 0.3] + list(range(1, 11))) / 100.0
    bounded_max, bounded_final, median_max, diverged = [], [], [], []
    for i, d in enumerate(deltas):
        # Seeds: 100-109 for 1-10 % (as before the smaller deltas were added), 200-203 below.
        seed = 99 + int(round(100 * d)) if d >= 0.01 else 200 + i
        df = rtmanip.sweep(base, patterns(float(d), a.samples, seed), client=client, jobs=a.jobs, progress=False)
        ok = df[df.error.isna()]
        # Diverged: the joint error left the workspace (max |e| > 1 rad, 57 deg), or the run
        # failed (CVODE needed more than MAX_STEPS steps in one sample).
        bounded = ok[ok["max_abs_error"] <= 1.0]
        diverged.append(1.0 - len(bounded) / len(df))
        bounded_max.append(bounded["max_abs_error"].max() if len(bounded) else np.nan)
        finals = bounded[[c for c in bounded.columns if c.startswith("final_error.")]].abs().to_numpy()
        bounded_final.append(finals.max() if finals.size else np.nan)
        median_max.append(float(np.median(np.concatenate([ok["max_abs_error"].to_numpy(),
                                                          np.full(len(df) - len(ok), np.inf)]))))
        print(f"delta {100 * d:.2f} %: {len(ok)}/{len(df)} runs completed, {len(bounded)} bounded; worst bounded max |e| "
              f"{bounded_max[-1]:.3e} rad, worst bounded final |e| {bounded_final[-1]:.3e} rad, median max |e| "
              f"{median_max[-1]:.3e} rad, diverged {diverged[-1]:.1%}")
    cert = certificate()

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    ax.loglog(deltas * 100, bounded_max, "o-", label="worst max |e| of the bounded patterns (rad)")
    ax.loglog(deltas * 100, bounded_final, "s-", label="worst final |e| of the bounded patterns (rad)")
    ax.loglog(deltas * 100, median_max, "d--", label="median max |e| of all patterns (rad)")
    # The certificate holds while its epsilon(delta) stays below epsilon_bound; the delta
    # where they meet is max_certified_uncertainty, marked here (epsilon_bound itself is
    # dimensionless and has no place on this axis).
    certified = float(np.min(cert["max_certified_uncertainty"]))
    ax.axvline(100 * certified, color="C2", ls=":",
               label=f"certified delta: epsilon(delta) = epsilon_bound = {float(np.max(cert['epsilon_bound'])):.3f} "
                     f"at {100 * certified:.4f} %")
    ax2 = ax.twinx()
    ax2.semilogx(deltas * 100, np.array(diverged) * 100, "^:", color="C4", label="diverged (max |e| > 1 rad), %")
    ax2.set_ylabel("patterns diverged (%)")
    ax2.set_ylim(0, 100)
    ax2.legend(loc="lower right")
    ax.set_xlabel("parameter error delta (%)")
    ax.set_ylabel("error (rad)")
    ax.set_title(f"Seed 001: {a.samples} random error patterns per delta (19 parameters within +-delta)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
