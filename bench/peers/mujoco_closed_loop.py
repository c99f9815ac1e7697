"""The Panda's closed loop in rtmanip and in MuJoCo, in process on both sides.

Per-joint PD with gravity compensation on the Panda-class arm of config/serial_arm/panda.urdf
(the start, target, gains and effort limits of config/serial_arm/panda_pid_gravity.yaml, the
integral term left out), 4 s at a 1 ms control period:

- rtmanip: the `pd` controller (u = Kp e - Kd q' + g(q), clipped to +-u_max, sampled and
  held for 1 ms) on the `serial_arm` model, through the Python module's `Scenario.run` (the
  scenario prepared once by `rtmanip.load`; every run computes the metrics and the model's
  report) and through `rtmanip.simulate` (the bare C++ loop);
- MuJoCo: the same URDF compiled by MuJoCo with contacts and joint limits off, one position
  actuator per joint (gain kp, bias -kp q - kv q'), body gravity compensation routed through
  the actuators (`actuatorgravcomp`), and the effort limit as the joint's actuator force range,
  which clips PD + gravity as rtmanip's u_max does; `mj_step(model, data, nstep)` in one call.

Two pairs, as the issue asks:
- `rk4`: rtmanip's RK4 with 2 substeps per 1 ms sample against MuJoCo's RK4 at h = 0.5 ms;
- `euler`: rtmanip's `semi_implicit_euler` at 1 ms against MuJoCo's (semi-implicit) Euler at
  1 ms. MuJoCo evaluates its actuators at the start of each step, so at h = T its loop is the
  sampled loop: the two trajectories are the same discrete map and must agree to round-off.
  (Under RK4 MuJoCo re-evaluates the actuators at every stage, a continuous-time PD, so the
  RK4 trajectories differ by the sampling; only their cost is compared.)

Checked before timing: the mass matrix and the gravity torque at the start (rtmanip's model
against MuJoCo's `mj_fullM` and `qfrc_bias` at zero velocity, to 1e-12 relative to the largest
entry) and the Euler trajectories (every 1 ms sample, to 1e-9 rad).

Timing: CPU seconds (time.process_time) of each run, repeated; the least disturbed (the
minimum) of each side is kept, both sides measured alternately in the same run. Prints one
JSON object: microseconds per simulated 1 ms period for each side and the ratio.

Usage (a Release build of the module, e.g. `pip install ./python` into a venv that also has
`mujoco` from the package index):
    python bench/peers/mujoco_closed_loop.py [--repetitions 15]
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

import mujoco
import rtmanip

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "config" / "serial_arm" / "panda.urdf"
DURATION = 4.0
T = 1e-3
Q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
QF = [0.5, -0.3, 0.3, -1.8, 0.3, 1.8, 1.2]
KP = [237.0, 624.0, 357.0, 243.0, 7.5, 9.9, 1.47]
KD = [23.7, 62.4, 35.7, 24.3, 0.75, 0.99, 0.147]
U_MAX = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
GRAVITY = -9.81


def scenario_text(integrator: str, substeps: int) -> str:
    def lst(v):
        return "[" + ", ".join(repr(x) for x in v) + "]"
    return f"""\
name: panda_pd_gravity_peer
sample_time_s: {T}
duration_s: {DURATION}
integrator: {integrator}
substeps: {substeps}
model:
  type: serial_arm
  urdf: {URDF}
  gravity_m_s2: [0.0, 0.0, {GRAVITY}]
  initial_q: {lst(Q0)}
reference:
  type: constant
  value: {lst(QF)}
controller:
  type: pd
  kp: {lst(KP)}
  kd: {lst(KD)}
  gravity_compensation: true
  u_max: {lst(U_MAX)}
"""


def mujoco_model(integrator: str, h: float) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_string(URDF.read_text())
    spec.option.timestep = h
    spec.option.integrator = {"rk4": mujoco.mjtIntegrator.mjINT_RK4,
                              "euler": mujoco.mjtIntegrator.mjINT_EULER}[integrator]
    spec.option.gravity = [0.0, 0.0, GRAVITY]
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_LIMIT)
    for b in spec.bodies:
        b.gravcomp = 1.0
    for i, j in enumerate(spec.joints):
        j.actgravcomp = True
        j.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        j.actfrcrange = [-U_MAX[i], U_MAX[i]]
        a = spec.add_actuator()
        a.name = j.name + "_pd"
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.target = j.name
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.gainprm[0] = KP[i]
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        a.biasprm[0:3] = [0.0, -KP[i], -KD[i]]
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    m = spec.compile()
    # The URDF has no <dynamics>: no damping, armature or dry friction on either side.
    assert not (np.any(m.dof_damping) or np.any(m.dof_armature) or np.any(m.dof_frictionloss))
    return m


def mujoco_data(m: mujoco.MjModel) -> mujoco.MjData:
    d = mujoco.MjData(m)
    d.qpos[:] = Q0
    d.qvel[:] = 0.0
    d.ctrl[:] = QF
    mujoco.mj_forward(m, d)
    return d


def check_models(sc) -> dict:
    arm = sc.model()
    q0 = np.array(Q0)
    m = mujoco_model("euler", T)
    d = mujoco_data(m)
    mj_m = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, mj_m)
    mj_g = d.qfrc_bias.copy()  # at zero velocity: the gravity torque
    rt_m = np.asarray(arm.mass_matrix(q0))
    rt_g = np.asarray(arm.gravity(q0))
    dm = float(np.max(np.abs(rt_m - mj_m)) / np.max(np.abs(rt_m)))
    dg = float(np.max(np.abs(rt_g - mj_g)) / np.max(np.abs(rt_g)))
    if not (dm <= 1e-12 and dg <= 1e-12):
        raise SystemExit(f"the models differ: M by {dm:.3g}, g by {dg:.3g} (relative)")
    return {"mass_matrix_relative_difference": dm, "gravity_relative_difference": dg}


def euler_trajectories() -> dict:
    sc = rtmanip.loads(scenario_text("semi_implicit_euler", 1), name=str(URDF.parent / "peer.yaml"))
    res = sc.run(timeseries=True)
    table = next(iter(res.tables.values()))
    names = [f"panda_joint{i}_rad" for i in range(1, 8)]
    missing = [c for c in names if c not in table]
    if missing:
        raise SystemExit(f"no columns {missing} in the time series: {sorted(table)[:20]} ...")
    q_rt = np.stack([table[c] for c in names], axis=1)  # rows at t = 0, T, ..., DURATION
    m = mujoco_model("euler", T)
    d = mujoco_data(m)
    q_mj = [d.qpos.copy()]
    for _ in range(q_rt.shape[0] - 1):
        mujoco.mj_step(m, d)
        q_mj.append(d.qpos.copy())
    q_mj = np.array(q_mj)
    diff = float(np.max(np.abs(q_rt - q_mj)))
    if not diff <= 1e-9:
        raise SystemExit(f"the Euler trajectories differ by {diff:.3g} rad")
    return {"euler_trajectory_max_difference_rad": diff, "samples": int(q_rt.shape[0]),
            "final_error_rad": float(np.max(np.abs(q_rt[-1] - np.array(QF))))}


def cpu(f) -> float:
    t0 = time.process_time()
    f()
    return time.process_time() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repetitions", type=int, default=15)
    args = ap.parse_args()
    periods = round(DURATION / T)
    out: dict = {"periods": periods, "load_average": os.getloadavg()[0]}
    pairs = {"rk4": ("rk4", 2, "rk4", T / 2), "euler": ("semi_implicit_euler", 1, "euler", T)}
    first = rtmanip.loads(scenario_text("rk4", 2), name=str(URDF.parent / "peer.yaml"))
    out.update(check_models(first))
    out.update(euler_trajectories())
    for key, (rt_int, substeps, mj_int, h) in pairs.items():
        sc = rtmanip.loads(scenario_text(rt_int, substeps), name=str(URDF.parent / "peer.yaml"))
        model, ctl = sc.model(), sc.controller()
        x0 = np.concatenate([Q0, np.zeros(7)])
        m = mujoco_model(mj_int, h)
        nstep = round(DURATION / h)
        best = {"run": np.inf, "simulate": np.inf, "mujoco": np.inf}
        for _ in range(args.repetitions):
            best["run"] = min(best["run"], cpu(lambda: sc.run(timeseries=False)))
            best["simulate"] = min(best["simulate"], cpu(lambda: rtmanip.simulate(
                model, ctl, np.array(QF), h=T, n=periods, x0=x0, integrator=rt_int,
                substeps=substeps)))
            d = mujoco_data(m)
            best["mujoco"] = min(best["mujoco"], cpu(lambda: mujoco.mj_step(m, d, nstep=nstep)))
        us = {k: 1e6 * v / periods for k, v in best.items()}
        out[key] = {
            "rtmanip": f"{rt_int}, {substeps} substep(s) per 1 ms sample",
            "mujoco": f"{mj_int}, h = {h * 1e3:g} ms",
            "us_per_period_scenario_run": us["run"],
            "us_per_period_simulate": us["simulate"],
            "us_per_period_mujoco": us["mujoco"],
            "mujoco_over_scenario_run": us["mujoco"] / us["run"],
            "mujoco_over_simulate": us["mujoco"] / us["simulate"],
        }
    out["load_average_end"] = os.getloadavg()[0]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
