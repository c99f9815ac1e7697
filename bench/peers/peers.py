#!/usr/bin/env python3
"""Times the same work in rtmanip and in Python peers (numpy, python-control, scipy,
Pinocchio) in one run, prints the ratios and writes them (results.json, results.md).

The rtmanip side is bench_peers_rtmanip (bench/peers/bench_peers_rtmanip.cpp): it prints
the matrices, the arm parameters and check points, its own timings and results as JSON,
and this script does the same work with the same numbers:

  a. 1 ms discrete closed loop of a 6-state plant, u_k = K (r - x_k), 10 s (10000 samples),
     Phi and Gamma from rtmanip's c2d_zoh: a numpy loop, python-control's forced_response
     and scipy.signal.dlsim on the closed-loop system, against rtmanip's DiscreteLti loop
     and its ClosedLoop with an exact-ZOH advancer.
  b. the 3-link arm of seed 003 built in Pinocchio from the same DH parameters, masses,
     centres of mass and inertias, through its Python bindings and (with --pinocchio-cpp,
     bench/peers/pinocchio_cpp.cpp) its C++ API; the mass matrix, RNEA, gravity and forward
     dynamics (and the mass matrix from the CRBA of the arm's serial model,
     serial_arm_spec_from_dh_arm) must agree with rtmanip to 1e-9 before anything is timed, and (C++) the RNEA
     and ABA derivatives (computeRNEADerivatives, computeABADerivatives against rtmanip's
     rnea_derivatives and aba_derivatives on the arm's serial model) to 1e-9 relative.
  c. 2 s of the arm under the continuous law u = Kp (q_d - q) - Kd q_dot + g(q) (the same
     right-hand side on both sides): scipy solve_ivp RK45 and LSODA at rtol 1e-8
     (atol 1e-10) with Pinocchio's ABA against rtmanip's RK4 at 1 ms and CVODE
     (rtol 1e-8, atol 1e-10); accuracy is the largest |x - x_ref| over the states at
     every 0.1 s, the reference being solve_ivp DOP853 at rtol 1e-12 (atol 1e-14),
     itself checked against rtmanip's CVODE BDF at rtol 1e-12.
  d. the six- and seven-joint arms of config/serial_arm/ (ur5.urdf, panda.urdf): rtmanip
     reads them with its URDF loader, Pinocchio with pinocchio.buildModelFromUrdf (the model
     is then passed joint by joint to bench/peers/pinocchio_cpp.cpp); the mass matrix, RNEA,
     gravity, forward dynamics, Coriolis matrix, last-link Jacobian, joint torque regressor
     (rtmanip's first 10 N columns, the links' parameters, against computeJointTorqueRegressor;
     its armature and friction columns have no counterpart) and (C++) the RNEA and ABA
     derivatives (dtau/dq, dtau/dv, dqdd/dq, dqdd/dv, M^-1) must agree to 1e-10 (relative to
     the largest entry) before rnea, crba, aba, gravity, computeCoriolisMatrix, the Jacobian,
     computeRNEADerivatives, computeABADerivatives and computeJointTorqueRegressor are timed
     in C++ (crba and aba in both of Pinocchio's conventions,
     LOCAL and WORLD; the faster is compared). These times are the smallest per call over 400
     batches of 500 calls in each program (the least disturbed batch), not the best of the
     repetitions.

Times are CPU time (time.process_time here, the thread's CPU time in the C++ programs),
best of the repetitions. Exits non-zero on any failure, including a failed model check.
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

TOL_MODEL = 1e-9
DERIVATIVE_KEYS = ("rnea_dtau_dq", "rnea_dtau_dv", "aba_ddq_dq", "aba_ddq_dv", "aba_minv")


def cpu_best(fn, repetitions, calls=1):
    """Smallest over the repetitions of the CPU seconds per call of fn (the least disturbed
    repetition on a shared machine; the C++ programs use the same rule)."""
    samples = []
    for _ in range(repetitions):
        t0 = time.process_time()
        for _ in range(calls):
            fn()
        samples.append((time.process_time() - t0) / calls)
    return min(samples)


def fmt_time(s):
    if s < 1e-6:
        return f"{s * 1e9:.0f} ns"
    if s < 1e-3:
        return f"{s * 1e6:.2f} µs"
    if s < 1.0:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def machine():
    info = {"python": platform.python_version()}
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            key, _, val = line.partition(":")
            if key.strip() in ("Model name", "CPU(s)", "Thread(s) per core", "Hypervisor vendor"):
                info[key.strip()] = val.strip()
    except (OSError, subprocess.CalledProcessError):
        info["Model name"] = platform.processor()
    info["load average (1, 5, 15 min)"] = " ".join(f"{v:.2f}" for v in os.getloadavg())
    return info


# ---- a. 6-state discrete closed loop ------------------------------------------------------

def linear6(d, reps):
    import control
    import scipy.signal

    phi = np.array(d["phi"])
    gam = np.array(d["gamma"])
    k = np.array(d["k"])
    r = np.array(d["r"])
    x0 = np.array(d["x0"])
    h = d["h"]
    n = d["n_samples"]
    x_rt = np.array(d["x_final"]["discrete_lti"])
    if np.max(np.abs(x_rt - np.array(d["x_final"]["closed_loop"]))) > 1e-12:
        raise RuntimeError("rtmanip DiscreteLti and ClosedLoop disagree")

    result = {}

    def numpy_loop():
        x = x0.copy()
        for _ in range(n):
            u = k @ (r - x)
            x = phi @ x + gam @ u
        result["numpy loop"] = x

    # The closed loop as one discrete system driven by r: x+ = (Phi - Gamma K) x + Gamma K r.
    acl = phi - gam @ k
    bcl = gam @ k
    t = np.arange(n + 1) * h
    u_r = np.tile(r, (n + 1, 1))
    sys_cl = control.ss(acl, bcl, np.eye(6), np.zeros((6, 6)), dt=h)

    def forced():
        resp = control.forced_response(sys_cl, T=t, U=u_r.T, X0=x0)
        result["python-control forced_response"] = np.asarray(resp.states)[:, n]

    def dlsim():
        _, _, xout = scipy.signal.dlsim((acl, bcl, np.eye(6), np.zeros((6, 6)), h), u_r, t=t, x0=x0)
        result["scipy.signal.dlsim"] = xout[n]

    times = {
        "numpy loop": cpu_best(numpy_loop, reps),
        "python-control forced_response": cpu_best(forced, reps),
        "scipy.signal.dlsim": cpu_best(dlsim, reps),
    }
    rows = []
    for name, tp in times.items():
        err = float(np.max(np.abs(result[name] - x_rt)))
        if err > 1e-9:
            raise RuntimeError(f"{name}: final state differs from rtmanip's by {err:.3g}")
        rows.append({
            "peer": name, "peer_s": tp, "max_abs_diff_final_state": err,
            "ratio_vs_discrete_lti": tp / d["time_s"]["discrete_lti"],
            "ratio_vs_closed_loop": tp / d["time_s"]["closed_loop"],
        })
    return {"rtmanip_s": d["time_s"], "rows": rows, "n_samples": n}


# ---- b. 3-link arm in Pinocchio --------------------------------------------------------

def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def build_pinocchio(arm):
    """Standard DH: joint i turns about z_{i-1}; frame i = frame i-1 Rot_z(q_i + offset_i)
    Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i). Pinocchio joint i is placed at frame i-1
    (rotated by the offset), and link i's inertia is expressed in that joint's frame."""
    import pinocchio as pin

    model = pin.Model()
    model.gravity = pin.Motion(np.array(arm["gravity"]), np.zeros(3))
    parent = 0
    distal = pin.SE3.Identity()  # Trans_z(d) Trans_x(a) Rot_x(alpha) of the previous link
    for i, link in enumerate(arm["links"]):
        placement = distal * pin.SE3(rot_z(link["theta_offset"]), np.zeros(3))
        jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        rx = rot_x(link["alpha"])
        p = np.array([link["a"], 0.0, link["d"]])
        com = p + rx @ np.array(link["com"])
        inertia = rx @ np.array(link["inertia_com"]) @ rx.T
        model.appendBodyToJoint(jid, pin.Inertia(link["mass"], com, inertia), pin.SE3.Identity())
        distal = pin.SE3(rx, p)
        parent = jid
    return model, model.createData()


def full_mass_matrix(model, data, q):
    import pinocchio as pin

    m = pin.crba(model, data, q).copy()
    return np.triu(m) + np.triu(m, 1).T


def arm_check_and_time(arm, reps, pinocchio_cpp=None):
    import pinocchio as pin

    model, data = build_pinocchio(arm)
    worst = {"mass_matrix": 0.0, "mass_matrix_serial": 0.0, "rnea": 0.0, "gravity": 0.0,
             "forward_dynamics": 0.0}
    for c in arm["checks"]:
        q, qd, qdd, u = (np.array(c[key]) for key in ("q", "qd", "qdd", "u"))
        for key in ("mass_matrix", "mass_matrix_serial"):
            worst[key] = max(worst[key], float(np.max(np.abs(
                full_mass_matrix(model, data, q) - np.array(c[key])))))
        worst["rnea"] = max(worst["rnea"], float(np.max(np.abs(
            pin.rnea(model, data, q, qd, qdd) - np.array(c["rnea"])))))
        worst["gravity"] = max(worst["gravity"], float(np.max(np.abs(
            pin.computeGeneralizedGravity(model, data, q) - np.array(c["gravity"])))))
        worst["forward_dynamics"] = max(worst["forward_dynamics"], float(np.max(np.abs(
            pin.aba(model, data, q, qd, u) - np.array(c["forward_dynamics"])))))
    print(f"model check, Pinocchio vs rtmanip at {len(arm['checks'])} fixed-seed random points "
          f"(max abs difference, tolerance {TOL_MODEL:g}):")
    for key, val in worst.items():
        print(f"  {key:17s} {val:.3e}  {'ok' if val <= TOL_MODEL else 'FAILED'}")
    if any(v > TOL_MODEL for v in worst.values()):
        raise RuntimeError("the Pinocchio model does not match rtmanip's DhArm<3>")

    cpp = None
    if pinocchio_cpp:
        cpp = pinocchio_cpp_run(pinocchio_cpp, arm)

    q = np.array([0.1, 0.2, 0.3])
    qd = np.array([0.4, -0.5, 0.6])
    qdd = np.array([1.0, 2.0, -3.0])
    u = np.array([10.0, 50.0, 20.0])
    calls = 20000
    times = {
        "rnea": cpu_best(lambda: pin.rnea(model, data, q, qd, qdd), reps, calls),
        "mass_matrix": cpu_best(lambda: pin.crba(model, data, q), reps, calls),
        "forward_dynamics": cpu_best(lambda: pin.aba(model, data, q, qd, u), reps, calls),
        "rnea_derivatives": cpu_best(lambda: pin.computeRNEADerivatives(model, data, q, qd, qdd),
                                     reps, calls),
        "aba_derivatives": cpu_best(lambda: pin.computeABADerivatives(model, data, q, qd, u),
                                    reps, calls),
    }
    names = {"rnea": "RNEA (pin.rnea)", "mass_matrix": "mass matrix (pin.crba)",
             "forward_dynamics": "forward dynamics (pin.aba; rtmanip: LDLT of M)",
             "rnea_derivatives": "RNEA derivatives (computeRNEADerivatives; rtmanip: "
                                 "rnea_derivatives on the serial model)",
             "aba_derivatives": "ABA derivatives (computeABADerivatives; rtmanip: "
                                "aba_derivatives on the serial model)"}
    # The serial arm's CRBA against the same Pinocchio crba times as the DhArm mass matrix.
    times["mass_matrix_serial"] = times["mass_matrix"]
    names["mass_matrix_serial"] = "mass matrix, serial arm (pin.crba; rtmanip: crba on the serial model)"
    rows = []
    for key, tp in times.items():
        peer_key = "mass_matrix" if key == "mass_matrix_serial" else key
        row = {"what": names[key], "peer_s": tp, "rtmanip_s": arm["time_s"][key],
               "ratio": tp / arm["time_s"][key]}
        if cpp:
            row["peer_cpp_s"] = cpp["time_s"][peer_key]
            row["ratio_cpp"] = cpp["time_s"][peer_key] / arm["time_s"][key]
        rows.append(row)
    out = {"check_max_abs_diff": worst, "rows": rows}
    if cpp:
        out["check_cpp_max_abs_diff"] = cpp["check"]
    return out, model, data


def pinocchio_cpp_run(exe, arm):
    """Runs the C++ Pinocchio program on the same arm and checks its results too."""
    vals = [len(arm["links"])]
    for link in arm["links"]:
        vals += [link["a"], link["alpha"], link["d"], link["theta_offset"], link["mass"]]
        vals += list(link["com"]) + [v for row in link["inertia_com"] for v in row]
    vals += list(arm["gravity"]) + [len(arm["checks"])]
    for c in arm["checks"]:
        vals += c["q"] + c["qd"] + c["qdd"] + c["u"]
    text = " ".join(repr(float(v)) if not isinstance(v, int) else str(v) for v in vals)
    proc = subprocess.run([exe], input=text, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        raise RuntimeError(f"{exe} exited with {proc.returncode}")
    res = json.loads(proc.stdout)
    worst = {}
    for key in ("mass_matrix", "rnea", "gravity", "forward_dynamics"):
        worst[key] = max(float(np.max(np.abs(np.array(p[key]) - np.array(c[key]))))
                         for p, c in zip(res["checks"], arm["checks"]))
    worst["mass_matrix_serial"] = max(
        float(np.max(np.abs(np.array(p["mass_matrix"]) - np.array(c["mass_matrix_serial"]))))
        for p, c in zip(res["checks"], arm["checks"]))
    for key in DERIVATIVE_KEYS:
        worst[key] = max(rel_diff(c[key], p[key]) for p, c in zip(res["checks"], arm["checks"]))
    print("model check, Pinocchio C++ vs rtmanip (max abs difference; derivatives relative): " +
          ", ".join(f"{k} {v:.3e}" for k, v in worst.items()))
    if any(v > TOL_MODEL for v in worst.values()):
        raise RuntimeError("the C++ Pinocchio model does not match rtmanip's DhArm<3>")
    return {"time_s": res["time_s"], "check": worst}


# ---- c. 2 s closed-loop arm simulation ---------------------------------------------------

def arm_sim(sim, model, data, reps):
    import pinocchio as pin
    from scipy.integrate import solve_ivp

    kp, kd, q_d = (np.array(sim[key]) for key in ("kp", "kd", "q_d"))
    x0 = np.array(sim["x0"])
    t_out = np.array(sim["t_out"])
    nfev = {"count": 0}

    def rhs(_t, x):
        nfev["count"] += 1
        q = x[:3]
        v = x[3:]
        u = kp * (q_d - q) - kd * v + pin.computeGeneralizedGravity(model, data, q)
        return np.concatenate((v, pin.aba(model, data, q, v, u)))

    def run(method, rtol, atol):
        out = {}

        def once():
            nfev["count"] = 0
            sol = solve_ivp(rhs, (0.0, sim["duration"]), x0, method=method, rtol=rtol, atol=atol,
                            t_eval=t_out)
            if not sol.success:
                raise RuntimeError(f"solve_ivp {method}: {sol.message}")
            out["states"] = sol.y.T
            out["rhs_evals"] = nfev["count"]

        out["time_s"] = cpu_best(once, reps)
        return out

    ref = run("DOP853", 1e-12, 1e-14)
    x_ref = ref["states"]
    runs = {
        "scipy RK45 rtol=1e-8": run("RK45", 1e-8, 1e-10),
        "scipy LSODA rtol=1e-8": run("LSODA", 1e-8, 1e-10),
        "scipy DOP853 rtol=1e-12 (reference)": ref,
    }
    for name, r in sim["runs"].items():
        runs[name] = {"time_s": r["time_s"], "rhs_evals": r["rhs_evals"],
                      "states": np.array(r["states"])}
    t_rk4 = sim["runs"]["rtmanip RK4 h=1ms"]["time_s"]
    t_cv = sim["runs"]["rtmanip CVODE BDF rtol=1e-8"]["time_s"]
    rows = []
    for name, r in runs.items():
        err = float(np.max(np.abs(r["states"] - x_ref)))
        rows.append({"run": name, "time_s": r["time_s"], "rhs_evals": r["rhs_evals"],
                     "max_abs_error": err, "ratio_vs_rtmanip_rk4": r["time_s"] / t_rk4,
                     "ratio_vs_rtmanip_cvode_bdf": r["time_s"] / t_cv})
    cross = float(np.max(np.abs(runs["rtmanip CVODE BDF rtol=1e-12"]["states"] - x_ref)))
    if cross > 1e-7:
        raise RuntimeError(f"the references disagree: CVODE 1e-12 vs DOP853 1e-12 {cross:.3g}")
    return {"rows": rows, "reference_cross_check": cross}


# ---- d. six- and seven-joint arms from URDF ---------------------------------------------

TOL_SERIAL = 1e-10
PIN_JOINTS = {"JointModelRX": "RX", "JointModelRY": "RY", "JointModelRZ": "RZ",
              "JointModelPX": "PX", "JointModelPY": "PY", "JointModelPZ": "PZ",
              "JointModelRevoluteUnaligned": "RU", "JointModelPrismaticUnaligned": "PU"}


def rel_diff(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / (1.0 + np.max(np.abs(b))))


def link_regressor(c, dof):
    """The link columns (the first 10 N) of rtmanip's joint torque regressor at check c: the
    columns of Pinocchio's computeJointTorqueRegressor, which has no armature or friction."""
    return np.asarray(c["joint_torque_regressor"], dtype=float)[:, :10 * dof]


def regressor_diff(c, dof, peer):
    peer = np.asarray(peer, dtype=float)
    ours = link_regressor(c, dof)
    if peer.shape != ours.shape:
        raise RuntimeError(f"joint torque regressor: Pinocchio's is {peer.shape}, rtmanip's link "
                           f"columns {ours.shape}")
    return rel_diff(ours, peer)


def pin_serial_model(arm):
    import pinocchio as pin

    model = pin.buildModelFromUrdf(arm["urdf"])
    if model.nq != arm["dof"] or model.nv != arm["dof"]:
        raise RuntimeError(f"{arm['urdf']}: Pinocchio has nq = {model.nq}, nv = {model.nv}, "
                           f"rtmanip {arm['dof']} joints")
    model.gravity = pin.Motion(np.array(arm["gravity"]), np.zeros(3))
    model.armature = np.array(arm["armature"])
    return model, model.createData()


def pin_serial_input(model, arm):
    """The Pinocchio model, joint by joint, in pinocchio_cpp's "model" input format."""
    vals = ["model", str(model.njoints - 1)]
    for j in range(1, model.njoints):
        jm = model.joints[j]
        kind = PIN_JOINTS.get(jm.shortname())
        if kind is None:
            raise RuntimeError(f"{arm['urdf']}: joint {j} is a {jm.shortname()}, not supported")
        vals += [str(model.parents[j]), kind]
        if kind in ("RU", "PU"):
            vals += [repr(float(v)) for v in jm.extract().axis]
        placement = model.jointPlacements[j]
        inertia = model.inertias[j]
        vals += [repr(float(v)) for v in np.asarray(placement.rotation).flatten()]
        vals += [repr(float(v)) for v in placement.translation]
        vals += [repr(float(inertia.mass))] + [repr(float(v)) for v in inertia.lever]
        vals += [repr(float(v)) for v in np.asarray(inertia.inertia).flatten()]
    vals += [repr(float(v)) for v in arm["gravity"]] + [repr(float(v)) for v in arm["armature"]]
    vals.append(str(len(arm["checks"])))
    for c in arm["checks"]:
        for key in ("q", "qd", "qdd", "u"):
            vals += [repr(float(v)) for v in c[key]]
    return " ".join(vals)


def serial_arms(arms, pinocchio_cpp):
    import pinocchio as pin

    out = {}
    for name, arm in arms.items():
        model, data = pin_serial_model(arm)
        worst = {"mass_matrix": 0.0, "rnea": 0.0, "gravity": 0.0, "forward_dynamics": 0.0,
                 "forward_dynamics_crba": 0.0, "coriolis_matrix": 0.0, "last_link_jacobian": 0.0,
                 "joint_torque_regressor": 0.0}
        for c in arm["checks"]:
            q, qd, qdd, u = (np.array(c[key]) for key in ("q", "qd", "qdd", "u"))
            acc = pin.aba(model, data, q, qd, u)
            worst["mass_matrix"] = max(worst["mass_matrix"],
                                       rel_diff(c["mass_matrix"], full_mass_matrix(model, data, q)))
            worst["rnea"] = max(worst["rnea"], rel_diff(c["rnea"], pin.rnea(model, data, q, qd, qdd)))
            worst["gravity"] = max(worst["gravity"],
                                   rel_diff(c["gravity"], pin.computeGeneralizedGravity(model, data, q)))
            worst["forward_dynamics"] = max(worst["forward_dynamics"], rel_diff(c["forward_dynamics"], acc))
            worst["forward_dynamics_crba"] = max(worst["forward_dynamics_crba"],
                                                 rel_diff(c["forward_dynamics_crba"], acc))
            worst["coriolis_matrix"] = max(worst["coriolis_matrix"], rel_diff(
                c["coriolis_matrix"], pin.computeCoriolisMatrix(model, data, q, qd)))
            pin.computeJointJacobians(model, data, q)
            jac = pin.getJointJacobian(model, data, model.njoints - 1, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            worst["last_link_jacobian"] = max(worst["last_link_jacobian"],
                                              rel_diff(c["last_link_jacobian"], jac))
            worst["joint_torque_regressor"] = max(worst["joint_torque_regressor"], regressor_diff(
                c, arm["dof"], pin.computeJointTorqueRegressor(model, data, q, qd, qdd)))
        print(f"{name} ({arm['dof']} joints): Pinocchio (Python, from the same URDF) vs rtmanip, "
              "max difference relative to the largest entry: " +
              ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
        if any(v > TOL_SERIAL for v in worst.values()):
            raise RuntimeError(f"{name}: Pinocchio and rtmanip disagree beyond {TOL_SERIAL:g}")
        entry = {"dof": arm["dof"], "check_rel_diff": worst, "rtmanip_s": arm["time_s"]}
        if pinocchio_cpp:
            proc = subprocess.run([pinocchio_cpp], input=pin_serial_input(model, arm),
                                  capture_output=True, text=True, check=False)
            if proc.returncode != 0:
                sys.stderr.write(proc.stderr)
                raise RuntimeError(f"{pinocchio_cpp} exited with {proc.returncode}")
            res = json.loads(proc.stdout)
            cworst = {}
            for key, ref in (("mass_matrix", "mass_matrix"), ("mass_matrix_world", "mass_matrix"),
                             ("rnea", "rnea"), ("gravity", "gravity"),
                             ("forward_dynamics", "forward_dynamics"),
                             ("forward_dynamics_world", "forward_dynamics"),
                             ("coriolis_matrix", "coriolis_matrix"),
                             ("last_link_jacobian", "last_link_jacobian")) + tuple(
                                 (k, k) for k in DERIVATIVE_KEYS):
                cworst[key] = max(rel_diff(c[ref], p_[key]) for p_, c in zip(res["checks"], arm["checks"]))
            cworst["joint_torque_regressor"] = max(
                regressor_diff(c, arm["dof"], p_["joint_torque_regressor"])
                for p_, c in zip(res["checks"], arm["checks"]))
            print(f"{name}: Pinocchio C++ vs rtmanip (relative): " +
                  ", ".join(f"{k} {v:.1e}" for k, v in cworst.items()))
            if any(v > TOL_SERIAL for v in cworst.values()):
                raise RuntimeError(f"{name}: Pinocchio C++ and rtmanip disagree beyond {TOL_SERIAL:g}")
            entry["check_cpp_rel_diff"] = cworst
            entry["pinocchio_cpp_s"] = res["time_s"]
        out[name] = entry
    return out


# ---- report ------------------------------------------------------------------------------

def markdown(res):
    lines = []
    m = res["machine"]
    lines.append("Machine: " + ", ".join(f"{k} {v}" for k, v in m.items()))
    lines.append("Versions: " + ", ".join(f"{k} {v}" for k, v in res["versions"].items()))
    lines.append("")
    a = res["linear6"]
    lines.append(f"a. 6-state discrete closed loop, {a['n_samples']} samples at 1 ms "
                 f"(rtmanip DiscreteLti loop {fmt_time(a['rtmanip_s']['discrete_lti'])}, "
                 f"ClosedLoop + exact-ZOH advancer {fmt_time(a['rtmanip_s']['closed_loop'])})")
    lines.append("")
    lines.append("| peer | CPU time | / DiscreteLti | / ClosedLoop | final state vs rtmanip |")
    lines.append("|---|---|---|---|---|")
    for r in a["rows"]:
        lines.append(f"| {r['peer']} | {fmt_time(r['peer_s'])} | {r['ratio_vs_discrete_lti']:.0f}x "
                     f"| {r['ratio_vs_closed_loop']:.0f}x | {r['max_abs_diff_final_state']:.1e} |")
    lines.append("")
    b = res["arm"]
    chk = ", ".join(f"{k} {v:.1e}" for k, v in b["check_max_abs_diff"].items())
    lines.append(f"b. 3-link arm (seed 003) per call; Pinocchio vs rtmanip max abs difference: {chk}")
    if "check_cpp_max_abs_diff" in b:
        lines.append("")
        lines.append("| what | Pinocchio (Python) | Pinocchio (C++) | rtmanip (C++) | Python / rtmanip "
                     "| C++ / rtmanip |")
        lines.append("|---|---|---|---|---|---|")
        for r in b["rows"]:
            lines.append(f"| {r['what']} | {fmt_time(r['peer_s'])} | {fmt_time(r['peer_cpp_s'])} | "
                         f"{fmt_time(r['rtmanip_s'])} | {r['ratio']:.1f}x | {r['ratio_cpp']:.2f}x |")
    else:
        lines.append("")
        lines.append("| what | Pinocchio (Python) | rtmanip (C++) | ratio |")
        lines.append("|---|---|---|---|")
        for r in b["rows"]:
            lines.append(f"| {r['what']} | {fmt_time(r['peer_s'])} | {fmt_time(r['rtmanip_s'])} "
                         f"| {r['ratio']:.1f}x |")
    lines.append("")
    c = res["arm_sim"]
    lines.append("c. 2 s closed-loop arm simulation (PD + gravity compensation, continuous law); "
                 "error = max |x - x_ref| over the states every 0.1 s, reference DOP853 rtol 1e-12 "
                 f"(rtmanip CVODE BDF rtol 1e-12 differs from it by {c['reference_cross_check']:.1e})")
    lines.append("")
    lines.append("| run | CPU time | rhs evals | max error | / rtmanip RK4 | / rtmanip CVODE BDF |")
    lines.append("|---|---|---|---|---|---|")
    for r in c["rows"]:
        lines.append(f"| {r['run']} | {fmt_time(r['time_s'])} | {r['rhs_evals']} | "
                     f"{r['max_abs_error']:.1e} | {r['ratio_vs_rtmanip_rk4']:.1f}x | "
                     f"{r['ratio_vs_rtmanip_cvode_bdf']:.1f}x |")
    lines.append("")
    if "serial_arms" in res:
        lines.append("d. six- and seven-joint arms from the same URDF (config/serial_arm/), CPU time per "
                     "call in C++ (least disturbed of 400 batches of 500 calls); Pinocchio in its LOCAL "
                     "(default) and WORLD conventions; ratio = "
                     "Pinocchio's faster / rtmanip (> 1: rtmanip faster)")
        lines.append("")
        lines.append("| arm | algorithm | Pinocchio LOCAL | Pinocchio WORLD | rtmanip | ratio |")
        lines.append("|---|---|---|---|---|---|")
        for name, e in res["serial_arms"].items():
            p_ = e.get("pinocchio_cpp_s")
            r_ = e["rtmanip_s"]
            label = f"{name} (N = {e['dof']})"
            if p_:
                lines.append(f"| {label} | RNEA | {fmt_time(p_['rnea'])} | | {fmt_time(r_['rnea'])} | "
                             f"{p_['rnea'] / r_['rnea']:.2f}x |")
                lines.append(f"| {label} | CRBA (mass matrix) | {fmt_time(p_['mass_matrix_local'])} | "
                             f"{fmt_time(p_['mass_matrix_world'])} | {fmt_time(r_['mass_matrix'])} | "
                             f"{p_['mass_matrix'] / r_['mass_matrix']:.2f}x |")
                lines.append(f"| {label} | ABA (forward dynamics) | {fmt_time(p_['forward_dynamics_local'])} | "
                             f"{fmt_time(p_['forward_dynamics_world'])} | {fmt_time(r_['forward_dynamics'])} | "
                             f"{p_['forward_dynamics'] / r_['forward_dynamics']:.2f}x |")
                lines.append(f"| {label} | gravity | {fmt_time(p_['gravity'])} | | {fmt_time(r_['gravity'])} | "
                             f"{p_['gravity'] / r_['gravity']:.2f}x |")
                lines.append(f"| {label} | Coriolis matrix | {fmt_time(p_['coriolis_matrix'])} | | "
                             f"{fmt_time(r_['coriolis_matrix'])} | "
                             f"{p_['coriolis_matrix'] / r_['coriolis_matrix']:.2f}x |")
                lines.append(f"| {label} | kinematics + last-link Jacobian | {fmt_time(p_['last_link_jacobian'])} "
                             f"| | {fmt_time(r_['last_link_jacobian'])} | "
                             f"{p_['last_link_jacobian'] / r_['last_link_jacobian']:.2f}x |")
                lines.append(f"| {label} | RNEA derivatives | {fmt_time(p_['rnea_derivatives'])} | | "
                             f"{fmt_time(r_['rnea_derivatives'])} | "
                             f"{p_['rnea_derivatives'] / r_['rnea_derivatives']:.2f}x |")
                lines.append(f"| {label} | ABA derivatives | {fmt_time(p_['aba_derivatives'])} | | "
                             f"{fmt_time(r_['aba_derivatives'])} | "
                             f"{p_['aba_derivatives'] / r_['aba_derivatives']:.2f}x |")
                lines.append(f"| {label} | joint torque regressor (rtmanip: all 13 N columns) | "
                             f"{fmt_time(p_['joint_torque_regressor'])} | | "
                             f"{fmt_time(r_['joint_torque_regressor'])} | "
                             f"{p_['joint_torque_regressor'] / r_['joint_torque_regressor']:.2f}x |")
                lines.append(f"| {label} | rtmanip CRBA + Cholesky forward dynamics | | | "
                             f"{fmt_time(r_['forward_dynamics_crba'])} | "
                             f"{p_['forward_dynamics'] / r_['forward_dynamics_crba']:.2f}x |")
            else:
                for key in ("rnea", "mass_matrix", "forward_dynamics", "gravity"):
                    lines.append(f"| {label} | {key} | | | {fmt_time(r_[key])} | |")
        chk = "; ".join(f"{name}: " + ", ".join(f"{k} {v:.0e}" for k, v in e["check_rel_diff"].items())
                        for name, e in res["serial_arms"].items())
        lines.append("")
        lines.append(f"Values vs Pinocchio (relative to the largest entry): {chk}")
        lines.append("")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtmanip", required=True, help="path of bench_peers_rtmanip")
    ap.add_argument("--out", required=True, help="directory for results.json and results.md")
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--pinocchio-cpp", help="path of the compiled bench/peers/pinocchio_cpp.cpp")
    args = ap.parse_args()

    import control
    import pinocchio as pin
    import scipy

    proc = subprocess.run([args.rtmanip, "--repetitions", str(args.repetitions)],
                          capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        raise RuntimeError(f"{args.rtmanip} exited with {proc.returncode}")
    rt = json.loads(proc.stdout)

    res = {"machine": machine(),
           "versions": {"python": platform.python_version(), "numpy": np.__version__,
                        "scipy": scipy.__version__, "control": control.__version__,
                        "pin": pin.__version__},
           "repetitions": args.repetitions}
    res["linear6"] = linear6(rt["linear6"], args.repetitions)
    res["arm"], model, data = arm_check_and_time(rt["arm"], args.repetitions, args.pinocchio_cpp)
    res["arm_sim"] = arm_sim(rt["arm_sim"], model, data, max(1, min(args.repetitions, 3)))
    res["serial_arms"] = serial_arms(rt["serial_arms"], args.pinocchio_cpp)

    md = markdown(res)
    print()
    print(md)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "results.json"), "w", encoding="utf-8") as f:
        json.dump(res, f, indent=2)
    with open(os.path.join(args.out, "results.md"), "w", encoding="utf-8") as f:
        f.write(md)
    print(f"written: {os.path.join(args.out, 'results.json')}, {os.path.join(args.out, 'results.md')}")


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # report and fail
        print(f"peers.py: error: {e}", file=sys.stderr)
        sys.exit(1)
