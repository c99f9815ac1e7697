"""rtmanip from Python, timed (bench/README.md, "Python"): one 10 s closed loop at 1 ms
through Scenario.run (the scenario prepared once, by rtmanip.load; load and run together
are timed too) and through
rtmanip.simulate (the model and the controller built beforehand, as the numpy loop's are)
against the same loop written with numpy (RK4, PD + feed-forward on the pendulum of
config/pendulum/pd_step.yaml) and python-control's forced_response of its linearization;
the call overhead of controller.step; sweep throughput (runs per second)
serially, on 2 C++ threads, on 2 worker processes and on a 2-worker Dask LocalCluster
(samples: the seed 000 flexible link scenario, 10 s at 1 ms; a process pool is started per
sweep, so its rate includes that start).
Prints one JSON object. Run it against a Release module (pip install ./python).

    python bench/peers/python_api.py [--repetitions 5] [--sweep-samples 40]
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

import rtmanip
from rtmanip.controllers import PD

ROOT = Path(__file__).resolve().parents[2]
M, L, B, G = 1.0, 0.5, 0.05, 9.81
KP, KD, FF, R = 40.0, 3.0, 3.5186, 0.8
H, N = 1e-3, 10000


def best(f, reps):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def numpy_loop():
    x = np.zeros(2)
    ml2 = M * L * L

    def f(x, u):
        return np.array([x[1], (u - B * x[1] - M * G * L * math.sin(x[0])) / ml2])

    xs = np.empty((N + 1, 2))
    for k in range(N + 1):
        xs[k] = x
        u = KP * (R - x[0]) + KD * (0.0 - x[1]) + FF
        if k == N:
            break
        k1 = f(x, u); k2 = f(x + H / 2 * k1, u); k3 = f(x + H / 2 * k2, u); k4 = f(x + H * k3, u)
        x = x + H / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return xs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--sweep-samples", type=int, default=40)
    a = ap.parse_args()
    out = {}
    sc = rtmanip.load(ROOT / "config/pendulum/pd_step.yaml", set={"duration_s": 10.0})
    out["scenario_run_s"] = best(lambda: sc.run(), a.repetitions)
    out["load_and_run_s"] = best(
        lambda: rtmanip.load(ROOT / "config/pendulum/pd_step.yaml", set={"duration_s": 10.0}).run(), a.repetitions)
    out["numpy_loop_s"] = best(numpy_loop, max(1, a.repetitions // 2))
    out["speedup_vs_numpy"] = out["numpy_loop_s"] / out["scenario_run_s"]
    out["speedup_load_and_run_vs_numpy"] = out["numpy_loop_s"] / out["load_and_run_s"]
    ref = sc.run().timeseries["theta_rad"]
    out["numpy_vs_rtmanip_max_abs_theta_difference"] = float(np.max(np.abs(numpy_loop()[:, 0] - ref)))
    model = sc.model()

    def simulate_pd():  # a fresh controller each time, so every run starts from its reset state
        return rtmanip.simulate(model, PD(KP, KD, h=H, feedforward=FF), [R, 0.0], H, N)

    out["simulate_s"] = best(simulate_pd, a.repetitions)
    out["speedup_simulate_vs_numpy"] = out["numpy_loop_s"] / out["simulate_s"]
    out["numpy_vs_simulate_max_abs_theta_difference"] = float(
        np.max(np.abs(numpy_loop()[:, 0] - simulate_pd()["x"][:, 0])))
    try:
        import control
        # the loop linearized about the set point: m l^2 e'' + (b + Kd) e' + (Kp + m g l cos r) e = 0
        a_lin = np.array([[0, 1], [-(KP + M * G * L * math.cos(R)) / (M * L * L), -(B + KD) / (M * L * L)]])
        sys_lin = control.ss(a_lin, np.array([[0], [1 / (M * L * L)]]), np.eye(2), np.zeros((2, 1)))
        t = np.arange(N + 1) * H
        out["python_control_forced_response_s"] = best(
            lambda: control.forced_response(sys_lin, t, np.zeros_like(t), X0=[-R, 0]), a.repetitions)
    except ImportError:
        out["python_control_forced_response_s"] = None
    c = PD(KP, KD, h=H, feedforward=FF)
    y, r = np.array([0.1, 0.0]), np.array([R, 0.0])
    n = 100000
    out["controller_step_us"] = best(lambda: [c.step(y, r) for _ in range(n)], 3) / n * 1e6

    # Sweep samples of a realistic size: the seed 000 flexible link, 10 s at 1 ms (RK4).
    samples = rtmanip.grid({"controller.kp": (0.5, 1.5, a.sweep_samples)})
    sw = rtmanip.load(ROOT / "config/flexible_link/position_pid.yaml")
    rates = {}
    for name, kw in [("serial", {"jobs": 1}), ("threads_2", {"jobs": 2}), ("processes_2", {"jobs": 2, "pool": "processes"})]:
        rates[name] = a.sweep_samples / best(lambda: rtmanip.sweep(sw, samples, progress=False, **kw), 3)
    try:
        from distributed import Client, LocalCluster
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cl, Client(cl) as client:
            rtmanip.sweep(sw, samples.head(4), client=client, progress=False)  # warm the workers
            rates["dask_2"] = a.sweep_samples / best(lambda: rtmanip.sweep(sw, samples, client=client, progress=False), 3)
    except ImportError:
        rates["dask_2"] = None
    out["sweep_runs_per_s"] = rates
    out["sweep_scaling_threads_2"] = rates["threads_2"] / rates["serial"]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
