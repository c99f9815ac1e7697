"""Seed 001 with integral action: the joint errors of Table 1's 5 %, 0 kg run
(config/armature_arm/table1_integral_err5_payload0.yaml, analog law, to 10 s) with the
paper's law and with controller.integral. Writes docs/img/seed001_integral_action.png.

    python examples/integral_action_seed001.py [--out PNG]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import rtmanip

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "config/armature_arm/table1_integral_err5_payload0.yaml"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs/img/seed001_integral_action.png"))
    a = ap.parse_args()
    runs = {
        "paper's law": rtmanip.load(SCENARIO, set={"controller.integral": False}).run(),
        "with integral action": rtmanip.load(SCENARIO).run(),
    }
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True, constrained_layout=True)
    for j, ax in enumerate(axes):
        for (label, r), style in zip(runs.items(), ["--", "-"]):
            ax.plot(r.timeseries["t_s"], r.timeseries[f"e{j + 1}_deg"], style, label=label)
        ax.axvline(2.0, color="0.6", lw=0.8)
        ax.set_ylabel(f"e{j + 1} (deg)")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("t (s); the move ends at T = 2 s")
    fig.suptitle("Seed 001, 5 % parameter error (all groups low), no payload: joint errors")
    fig.savefig(a.out, dpi=110)
    for label, r in runs.items():
        print(label, "final error (deg):", r.metrics["final_error_deg"], "max error (deg):", r.metrics["max_error_deg"])
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
