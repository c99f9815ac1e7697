#!/usr/bin/env python3
"""Draw the arm of a run moving: a 3-D stick figure of its links from the forward kinematics,
the tool's path, the contact planes and the contact force as an arrow (rtmanip.animate).

    .venv/bin/python scripts/animate.py out/panda_press_force_timeseries.csv \\
        --scenario config/serial_arm/panda_press_force.yaml -o press.gif
    scripts/animate.py RUN.csv --scenario S.yaml -o frames.png   (PNG frames frames_0000.png, ...)

The scenario is the one the run was made from (its model draws the arm; --set as for the
run). Needs the rtmanip module (PYTHONPATH=build/<preset>/python, or `pip install ./python`)
and matplotlib in the same interpreter (scripts/deps.sh puts both in .venv)."""
import argparse
import sys

import rtmanip


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", help="the run's time series (rtmanip run --out DIR writes it)")
    ap.add_argument("--scenario", required=True, help="the run's scenario (a path; a relative one not found is looked up in $RTMANIP_CONFIG_DIR)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override, as the run's --set (repeatable)")
    ap.add_argument("-o", "--output", required=True, help="a .gif, or a .png that names the frames")
    ap.add_argument("--fps", type=float, default=20.0, help="frames per second (default 20)")
    ap.add_argument("--speed", type=float, default=1.0, help="simulated seconds per second (default 1)")
    ap.add_argument("--size", type=float, default=4.0, help="image size in inches (default 4)")
    ap.add_argument("--dpi", type=int, default=80, help="pixels per inch (default 80)")
    a = ap.parse_args(argv)
    sets = dict(s.split("=", 1) for s in a.set)
    try:
        sc = rtmanip.load(a.scenario, set=sets)
        info = rtmanip.animate(sc, a.csv, a.output, fps=a.fps, speed=a.speed, size_in=a.size, dpi=a.dpi)
    except rtmanip.ScenarioError as e:
        print(f"animate.py: {e}", file=sys.stderr)
        return 2
    print(f"animate.py: {info['frames']} frames -> {a.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
