#!/usr/bin/env python3
"""Runs the per-call benchmarks (every step() and derivative(), registered as "PerCall/...")
of each bench_* program of a build and prints one table: benchmark, CPU ns per call
(median of the repetitions), heap allocations per call (largest over the repetitions) and
the fraction of a 1 ms control period one call uses. Exits 1 if any benchmark allocates,
fails, or reports no allocation counter; 2 on bad usage. Standard library only.
"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import sys

PERIOD_NS = 1e6
TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def run_program(exe, repetitions, min_time):
    cmd = [exe, "--benchmark_filter=^PerCall/", "--benchmark_format=json",
           f"--benchmark_repetitions={repetitions}", f"--benchmark_min_time={min_time}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"{os.path.basename(exe)} exited with {proc.returncode}:\n{proc.stderr}")
    if not proc.stdout.strip():  # the program has no per-call benchmark
        return {"benchmarks": []}
    return json.loads(proc.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build_dir", nargs="?", default="build/release",
                    help="CMake build directory holding bench/bench_* (default build/release)")
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--min-time", default="0.1", help="--benchmark_min_time per repetition (s)")
    ap.add_argument("--json", help="also write the rows to this JSON file")
    args = ap.parse_args()

    exes = sorted(p for p in glob.glob(os.path.join(args.build_dir, "bench", "bench_*"))
                  if os.access(p, os.X_OK) and os.path.isfile(p)
                  and not os.path.basename(p).startswith("bench_peers"))
    if not exes:
        print(f"table.py: no bench_* programs in {args.build_dir}/bench "
              "(build the bench targets first)", file=sys.stderr)
        return 2

    rows, problems, context = [], [], None
    for exe in exes:
        try:
            out = run_program(exe, args.repetitions, args.min_time)
        except (RuntimeError, json.JSONDecodeError) as e:
            problems.append(f"{os.path.basename(exe)}: {e}")
            continue
        context = context or out.get("context", {})
        runs = {}
        for b in out.get("benchmarks", []):
            if b.get("run_type") != "iteration":
                continue
            name = b.get("run_name", b["name"])
            if b.get("error_occurred"):
                problems.append(f"{name}: {b.get('error_message', 'error')}")
                continue
            runs.setdefault(name, []).append(b)
        for name, bs in runs.items():
            ns = statistics.median(b["cpu_time"] * TO_NS[b["time_unit"]] / 1.0 for b in bs)
            if any("allocs_per_call" not in b for b in bs):
                problems.append(f"{name}: no allocs_per_call counter")
                allocs = float("nan")
            else:
                allocs = max(b["allocs_per_call"] for b in bs)
            rows.append({"program": os.path.basename(exe), "benchmark": name, "ns_per_call": ns,
                         "allocs_per_call": allocs, "period_fraction": ns / PERIOD_NS})

    if context:
        print(f"{context.get('host_name', '')}: {context.get('num_cpus', '?')} CPUs at "
              f"{context.get('mhz_per_cpu', '?')} MHz, load average "
              f"{' '.join(f'{v:.2f}' for v in context.get('load_avg', []))}; "
              f"CPU time, median of {args.repetitions} repetitions")
    width = max([len(r["benchmark"]) for r in rows] + [9])
    print(f"{'benchmark':<{width}}  {'ns/call':>10}  {'allocs/call':>11}  {'of 1 ms':>9}")
    print(f"{'-' * width}  {'-' * 10}  {'-' * 11}  {'-' * 9}")
    for r in rows:
        flag = "" if r["allocs_per_call"] == 0 else "  <-- allocates"
        print(f"{r['benchmark']:<{width}}  {r['ns_per_call']:>10.1f}  {r['allocs_per_call']:>11.3g}  "
              f"{r['period_fraction']:>9.2e}{flag}")
    allocating = [r for r in rows if r["allocs_per_call"] != 0]
    for r in allocating:
        problems.append(f"{r['benchmark']}: {r['allocs_per_call']:.3g} allocations per call")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=2)
    print(f"{len(rows)} per-call benchmarks in {len(exes)} programs; "
          f"{len(rows) - len(allocating)} allocate nothing")
    if not rows:
        problems.append("no per-call benchmarks found")
    for p in problems:
        print(f"table.py: FAILED: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
