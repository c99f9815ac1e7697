"""Seed 002 tendon selection over the catalogue [40.2, 70.6, 158.4, 296.2, 409.6] N m/rad for
the master (K_m) and slave (K_s) tendons of the teleoperator of config/master_slave/sim1.yaml
(bilateral PD, gains of eq. 18 designed for each pair): two heat maps,
  - the distance from an uncontrollable mode: |f_slave - f_master| of the open-loop drive
    modes (`rtmanip analyze`: equal tendons make the symmetric mode uncontrollable, the
    residual oscillation of sim1), with the pairs where analyze reports one marked;
  - the tracking error: its IAE over the 3 s run from the 10 deg master offset (rad s).
Writes docs/img/seed002_tendon_selection.png.

    python examples/tendon_selection_seed002.py [--jobs 2] [--client tcp://host:8786]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import rtmanip

ROOT = Path(__file__).resolve().parents[1]
CATALOG = [40.2, 70.6, 158.4, 296.2, 409.6]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--client", default=None)
    ap.add_argument("--out", default=str(ROOT / "docs/img/seed002_tendon_selection.png"))
    a = ap.parse_args()
    sc = rtmanip.load(ROOT / "config/master_slave/sim1.yaml")
    n = len(CATALOG)
    distance = np.zeros((n, n))
    uncontrollable = np.zeros((n, n), dtype=bool)
    for i, ks in enumerate(CATALOG):
        for j, km in enumerate(CATALOG):
            an = sc.with_overrides({"model.km": km, "model.ks": ks}).run(command="analyze", timeseries=False).report
            distance[i, j] = abs(an["open_loop_hz"]["slave"] - an["open_loop_hz"]["master"])
            uncontrollable[i, j] = len(an["uncontrollable_modes_hz"]) > 0
    client = None
    if a.client:
        from dask.distributed import Client
        client = Client(a.client)
    df = rtmanip.sweep(sc, rtmanip.grid({"model.ks": CATALOG, "model.km": CATALOG}), client=client, jobs=a.jobs)
    if df.error.notna().any():
        print(df[df.error.notna()][["model.km", "model.ks", "error"]])
    err = df["iae"].astype(float).to_numpy().reshape(n, n)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), constrained_layout=True)
    labels = [f"{k:g}" for k in CATALOG]
    for ax, z, title, fmt in [(axes[0], distance, "|f_slave - f_master| of the drive modes (Hz)", "{:.1f}"),
                              (axes[1], err, "tracking error: IAE over the run (rad s)", "{:.4f}")]:
        im = ax.imshow(z, origin="lower", cmap="viridis")
        fig.colorbar(im, ax=ax)
        ax.set_xticks(range(n), labels)
        ax.set_yticks(range(n), labels)
        ax.set_xlabel("K_m, master tendon (N m/rad)")
        ax.set_ylabel("K_s, slave tendon (N m/rad)")
        ax.set_title(title)
        for i in range(n):
            for j in range(n):
                mark = " (U)" if uncontrollable[i, j] else ""
                ax.text(j, i, fmt.format(z[i, j]) + mark, ha="center", va="center", color="w", fontsize=8)
    fig.suptitle("Seed 002 tendon catalogue, bilateral PD (eq. 18 gains per pair); (U): analyze reports an uncontrollable mode")
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
