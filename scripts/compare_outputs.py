#!/usr/bin/env python3
"""Runs every shipped scenario (config/**/*.yaml) with two rtmanip binaries and lists the
ones whose outputs differ: the JSON report (without the paths of its outputs) and every file
written to --out, compared byte for byte.

    scripts/compare_outputs.py OLD_RTMANIP NEW_RTMANIP [--jobs N] [--only SUBSTRING]

A scenario runs under the first of `run`, `analyze`, `modes` that accepts it (--check), as
tests/cli/test_cli.cpp's EveryShippedScenarioValidates picks it. Exit 0 when every output
is identical, 1 otherwise."""
import argparse
import concurrent.futures
import filecmp
import json
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent


def command_for(binary, scenario):
    for cmd in ("run", "analyze", "modes"):
        r = subprocess.run([binary, cmd, "--check", str(scenario)], capture_output=True, text=True)
        if r.returncode == 0:
            return cmd
    return None


def run(binary, cmd, scenario, out):
    r = subprocess.run([binary, cmd, str(scenario), "--json", "--out", str(out)],
                       capture_output=True, text=True)
    report = None
    if r.returncode == 0:
        report = json.loads(r.stdout)
        for key in ("outputs", "file"):
            report.pop(key, None)
    return r.returncode, report, r.stderr


def compare(old, new, scenario):
    cmd = command_for(old, scenario)
    if cmd is None:
        return scenario, "no command accepts it (old binary)"
    with tempfile.TemporaryDirectory() as d:
        a, b = pathlib.Path(d, "old"), pathlib.Path(d, "new")
        ca, ra, ea = run(old, cmd, scenario, a)
        cb, rb, eb = run(new, cmd, scenario, b)
        if ca != cb:
            return scenario, f"{cmd}: exit {ca} against {cb}: {ea.strip()[:200]} | {eb.strip()[:200]}"
        if ra != rb:
            keys = sorted(k for k in set(ra or {}) | set(rb or {})
                          if (ra or {}).get(k) != (rb or {}).get(k))
            return scenario, f"{cmd}: the reports differ in {keys}"
        fa = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file()) if a.exists() else []
        fb = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file()) if b.exists() else []
        if fa != fb:
            return scenario, f"{cmd}: different files written: {fa} against {fb}"
        for f in fa:
            if not filecmp.cmp(a / f, b / f, shallow=False):
                return scenario, f"{cmd}: {f} differs"
    return scenario, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--only", default="")
    args = ap.parse_args()
    scenarios = sorted(p for p in (ROOT / "config").rglob("*.yaml") if args.only in str(p))
    differ = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for scenario, why in pool.map(lambda s: compare(args.old, args.new, s), scenarios):
            rel = scenario.relative_to(ROOT)
            if why is None:
                print(f"same     {rel}")
            else:
                differ += 1
                print(f"DIFFERS  {rel}: {why}")
    print(f"{len(scenarios) - differ} of {len(scenarios)} scenarios give identical outputs")
    return 0 if differ == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
