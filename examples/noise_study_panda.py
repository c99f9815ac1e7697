"""The noise study of the Panda's identification (docs/identification.md, "How the error
grows with the noise"): config/serial_arm/panda_identification.yaml identified without a
record (its run simulated and measured with its 19-bit encoder) at five torque noise levels
and three record lengths, four noise seeds each, on a Dask LocalCluster bound to 127.0.0.1.
Writes docs/img/panda_noise_study.png and prints the table of the page.

    python examples/noise_study_panda.py [--out PNG] [--workers 2]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import rtmanip

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "config/serial_arm/panda_identification.yaml"
NOISE = [0.05, 0.1, 0.2, 0.5, 1.0]  # N m
LENGTH = [10.0, 15.0, 20.0]  # s
SEEDS = [1, 2, 3, 4]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs/img/panda_noise_study.png"))
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    import distributed
    sc = rtmanip.load(SCENARIO)
    samples = rtmanip.grid({"identify.noise.torque_n_m": NOISE, "duration_s": LENGTH, "identify.seed": SEEDS})
    with distributed.LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        df = rtmanip.sweep(sc, samples, command="identify", client=client, progress=False)
    if df["error"].notna().any():
        raise SystemExit(df[df["error"].notna()][["identify.noise.torque_n_m", "duration_s", "error"]])
    excess = np.mean([df[f"validation_rms.{j}"] / df[f"validation_rms_model.{j}"] - 1.0 for j in range(7)], axis=0)
    df["validation_excess"] = excess
    g = df.groupby(["identify.noise.torque_n_m", "duration_s"])
    table = g.agg(relative_error=("relative_error", "median"), std_dev_norm=("std_dev_norm", "median"),
                  error_norm=("error_norm", "median"), within_3_sigma=("within_3_sigma", "mean"),
                  validation_excess=("validation_excess", "median"))
    print("median over 4 seeds; within 3 sigma: the share of the 62 base parameters, mean over seeds;")
    print("validation excess: the estimate's validation torque rms over the truth's, less 1, mean of the joints")
    print(f"{'noise N m':>9} {'T s':>4} {'rel. error':>11} {'|error|':>9} {'|sigma|':>9} {'within 3':>9} {'valid. excess':>13}")
    for (s, T), r in table.iterrows():
        print(f"{s:9.2f} {T:4.0f} {r.relative_error:11.3e} {r.error_norm:9.3g} {r.std_dev_norm:9.3g} "
              f"{r.within_3_sigma:9.0%} {r.validation_excess:13.2%}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for T in LENGTH:
        rows = table.xs(T, level="duration_s")
        line, = axes[0].loglog(rows.index, rows["error_norm"], "o-", label=f"|error|, {T:.0f} s")
        axes[0].loglog(rows.index, rows["std_dev_norm"], "--", color=line.get_color(), label=f"|sigma|, {T:.0f} s")
        axes[1].semilogx(rows.index, 100 * rows["validation_excess"], "o-", color=line.get_color(), label=f"{T:.0f} s")
    axes[0].set_xlabel("torque noise (N m)")
    axes[0].set_ylabel("2-norm over the 62 base parameters")
    axes[0].set_title("error against the truth, and the standard deviations")
    axes[0].grid(True, alpha=0.3, which="both")
    axes[0].legend(fontsize=8, ncol=2)
    axes[1].set_xlabel("torque noise (N m)")
    axes[1].set_ylabel("validation torque rms over the truth's, less 1 (%)")
    axes[1].set_ylim(0, 8)
    axes[1].set_title("the estimate on the validation run")
    axes[1].grid(True, alpha=0.3, which="both")
    axes[1].legend()
    fig.suptitle("Panda identification: noise and record length (19-bit encoder, median of 4 seeds)")
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
