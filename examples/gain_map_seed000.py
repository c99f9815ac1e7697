"""Seed 000 gain map: overshoot, settling time and tip reverse motion of the flexible link's
0 -> 45 deg move over a K_p x K_d grid around the paper's gains (K_i, b and N as the
paper), with the paper's point marked. Writes docs/img/seed000_gain_map.png.

    python examples/gain_map_seed000.py [--n 9] [--jobs 2] [--client tcp://host:8786]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import rtmanip

ROOT = Path(__file__).resolve().parents[1]
KP, KD = 0.9960, 0.7207  # the paper's gains (config/flexible_link/position_pid.yaml)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=9, help="points per gain (n x n runs)")
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--client", default=None, help="a Dask scheduler address")
    ap.add_argument("--out", default=str(ROOT / "docs/img/seed000_gain_map.png"))
    a = ap.parse_args()
    sc = rtmanip.load(ROOT / "config/flexible_link/position_pid.yaml")
    samples = rtmanip.grid({"controller.kp": (0.5 * KP, 1.5 * KP, a.n), "controller.kd": (0.5 * KD, 1.5 * KD, a.n)})
    client = None
    if a.client:
        from dask.distributed import Client
        client = Client(a.client)
    df = rtmanip.sweep(sc, samples, client=client, jobs=a.jobs)
    bad = df[df.error.notna()]
    if len(bad):
        print(bad[["controller.kp", "controller.kd", "error"]])
    kp = np.sort(df["controller.kp"].unique())
    kd = np.sort(df["controller.kd"].unique())

    def field(col):
        z = df.pivot(index="controller.kd", columns="controller.kp", values=col).astype(float)
        return z.loc[kd, kp].to_numpy()

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    panels = [("overshoot_percent", "overshoot (%)"), ("settling_time_s", "settling time, 2 % band (s)"),
              ("tip_reverse_x_m", "tip reverse motion (m)")]
    for ax, (col, title) in zip(axes, panels):
        if col not in df:
            ax.set_title(f"{title}: not reported")
            continue
        z = field(col)
        if col == "tip_reverse_x_m":
            z = np.abs(z)
        m = ax.pcolormesh(kp, kd, z, shading="nearest", cmap="viridis")
        fig.colorbar(m, ax=ax)
        ax.plot(KP, KD, marker="*", color="red", markersize=14, label="paper's gains")
        ax.set_xlabel("K_p (N m/rad)")
        ax.set_ylabel("K_d (N m s/rad)")
        ax.set_title(title)
    axes[0].legend(loc="upper right")
    fig.suptitle(f"Seed 000 flexible link, 0 -> 45 deg, modified PID (K_i 2.0462, b 0.3, N 5000): {len(df)} runs")
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
