"""Pinocchio's values for the published arms of this folder: writes reference.json.

Run by hand, not in CI, from the repository root with the peers' virtual environment
(numpy 2.4, pin = Pinocchio 4.1.0, example-robot-data 6.0.0):

    /work/peers-venv/bin/python tests/data/real_robots/make_reference.py

It overwrites tests/data/real_robots/reference.json; the numbers depend only on the URDFs,
on Pinocchio and on the fixed seed below. tests/serial_arm/test_real_robots.cpp reads the
file.

For each arm: the full model from pin.buildModelFromUrdf (mimic joints as plain joints,
no root joint: the URDF root is the fixed base). The chain is the path from the root to the
tip link (pin.Model.supports of the tip frame's joint). Every other joint is locked with
pin.buildReducedModel at the position rtmanip's loader takes by default: 0, or the
joint's lower limit where 0 lies outside its limits; a mimic joint at multiplier * (its
leader's value) + offset. Those rules are applied here from the URDF's own <limit> and
<mimic> elements, independently of the C++ loader. The gravity is rtmanip's default,
(0, 0, -9.80665) m/s^2 in the base frame.

Per arm the JSON has: the file, the tip link, the chain's joint names, the locked joints
(URDF file order, with the value and for a mimic joint its leader), the gravity, the total
mass of the chain's moving bodies (the reduced model's bodies, locked subtrees included)
and five states drawn within the position limits (continuous joints in [-pi, pi]), the last
two at low speed (|qdot| < 0.005, inside the Coulomb smoothing width 0.01 rad/s). Per state:
q, qdot, qddot, tau (rad, rad/s, rad/s^2, N m; m, m/s, m/s^2, N for prismatic joints; a
continuous joint's angle, which Pinocchio stores as (cos, sin)), and
  M (crba, made symmetric), g (computeGeneralizedGravity), nle = C(q, qdot) qdot + g
  (nonLinearEffects), rnea(q, qdot, qddot), aba(q, qdot, tau) (no friction: Pinocchio's
  dynamics leave the URDF's <dynamics> out, as rtmanip's rnea/aba do), the tip frame's pose
  in the base (tip_R, tip_p), its Jacobian in LOCAL_WORLD_ALIGNED (rows [v; w] of the frame
  origin), the tip's classical acceleration at qddot = 0 in LOCAL_WORLD_ALIGNED
  (tip_bias_acceleration = J' qdot, [a; alpha], getFrameClassicalAcceleration),
  computeRNEADerivatives (dtau_dq, dtau_dv), computeABADerivatives (dqdd_dq,
  dqdd_dv, Minv, made symmetric) and computeJointTorqueRegressor (Y: tau = Y theta, theta the
  bodies' dynamic parameters in chain order, each in Pinocchio's order, see
  "regressor_parameters").
Matrices are lists of rows. Before writing, the script checks its own output: rnea =
M qddot + nle, aba inverts rnea, Y theta = rnea with theta from the reduced model's
inertias, Minv M = I (each to 1e-9 relative).
"""

import json
import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
GRAVITY = [0.0, 0.0, -9.80665]
STATES = 5
LOW_SPEED = 2  # the last LOW_SPEED states have |qdot| < 0.005
SEED = 20240611

ARMS = [
    ("ur5", "ur5/ur5_robot.urdf", "tool0"),
    ("panda", "panda/panda.urdf", "panda_link8"),
    ("kinova_j2s6s200", "kinova_j2s6s200/kinova.urdf", "j2s6s200_end_effector"),
    ("xarm7", "xarm7/xarm7.urdf", "link_eef"),
    ("z1", "z1/z1.urdf", "link06"),
    ("tiago_pro", "tiago_pro/tiago_pro.urdf", "arm_left_tool_link"),
]

REGRESSOR_PARAMETERS = [
    "m", "m c_x", "m c_y", "m c_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz"]


class UrdfJoint:
    def __init__(self, element):
        self.name = element.get("name")
        self.type = element.get("type")
        limit = element.find("limit")
        self.lower = -math.inf
        self.upper = math.inf
        if limit is not None and self.type in ("revolute", "prismatic"):
            self.lower = float(limit.get("lower", "0"))
            self.upper = float(limit.get("upper", "0"))
        mimic = element.find("mimic")
        self.leader = None if mimic is None else mimic.get("joint")
        self.multiplier = 1.0 if mimic is None else float(mimic.get("multiplier", "1"))
        self.offset = 0.0 if mimic is None else float(mimic.get("offset", "0"))


def urdf_joints(path):
    """The URDF's joints in file order."""
    return [UrdfJoint(e) for e in ET.parse(path).getroot().findall("joint")]


def default_lock(joint, by_name):
    """The loader's default position of an off-chain joint."""
    if joint.leader is not None:
        return joint.multiplier * default_lock(by_name[joint.leader], by_name) + joint.offset
    return 0.0 if joint.lower <= 0.0 <= joint.upper else joint.lower


def set_joint(model, q, joint_id, value):
    """Writes angle/displacement `value` into Pinocchio's configuration vector."""
    jm = model.joints[joint_id]
    if jm.nq == 1:
        q[jm.idx_q] = value
    elif jm.nq == 2 and jm.nv == 1:  # continuous: (cos, sin)
        q[jm.idx_q] = math.cos(value)
        q[jm.idx_q + 1] = math.sin(value)
    else:
        raise ValueError("joint %s: nq = %d" % (model.names[joint_id], jm.nq))


def matrix(a):
    return [[float(x) for x in row] for row in np.atleast_2d(a)]


def vector(a):
    return [float(x) for x in np.asarray(a).ravel()]


def symmetric(a):
    """Pinocchio fills the upper triangle of M (and of Minv)."""
    return np.triu(a) + np.triu(a, 1).T


def rel(a, b):
    return np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b)))


def reference_of(name, file, tip, rng):
    path = os.path.join(HERE, file)
    full = pin.buildModelFromUrdf(path)
    joints = urdf_joints(path)
    by_name = {j.name: j for j in joints}
    tip_frame = full.getFrameId(tip, pin.BODY)
    if tip_frame >= full.nframes:
        raise ValueError("%s: no frame %s" % (name, tip))
    chain_ids = [int(i) for i in full.supports[full.frames[tip_frame].parentJoint] if i > 0]
    chain_names = [full.names[i] for i in chain_ids]
    q_ref = pin.neutral(full)
    locked_ids, locked = [], []
    for j in joints:  # file order
        if j.type == "fixed" or j.name in chain_names:
            continue
        value = default_lock(j, by_name)
        jid = full.getJointId(j.name)
        set_joint(full, q_ref, jid, value)
        locked_ids.append(jid)
        entry = {"name": j.name, "value": value}
        if j.leader is not None:
            entry["leader"] = j.leader
        locked.append(entry)
    model = pin.buildReducedModel(full, sorted(locked_ids), q_ref)
    model.gravity.linear = np.array(GRAVITY)
    data = model.createData()
    names = [model.names[i] for i in range(1, model.njoints)]
    assert names == chain_names, (names, chain_names)
    frame = model.getFrameId(tip, pin.BODY)
    n = model.nv
    lower = np.array([by_name[nm].lower for nm in names])
    upper = np.array([by_name[nm].upper for nm in names])
    lower = np.where(np.isfinite(lower), lower, -math.pi)
    upper = np.where(np.isfinite(upper), upper, math.pi)
    effort = np.array([model.effortLimit[model.joints[i].idx_v] for i in range(1, model.njoints)])
    theta = np.concatenate([model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)])
    states = []
    for k in range(STATES):
        q = rng.uniform(lower, upper)
        speed = 0.004 if k >= STATES - LOW_SPEED else 1.5
        qd = rng.uniform(-speed, speed, n)
        qdd = rng.uniform(-3.0, 3.0, n)
        tau = rng.uniform(-0.3, 0.3, n) * np.minimum(effort, 100.0)
        qp = pin.neutral(model)
        for i in range(1, model.njoints):
            set_joint(model, qp, i, q[i - 1])
        M = symmetric(pin.crba(model, data, qp))
        g = pin.computeGeneralizedGravity(model, data, qp).copy()
        nle = pin.nonLinearEffects(model, data, qp, qd).copy()
        tau_id = pin.rnea(model, data, qp, qd, qdd).copy()
        qdd_fd = pin.aba(model, data, qp, qd, tau).copy()
        pin.framesForwardKinematics(model, data, qp)
        pose = data.oMf[frame]
        J = pin.computeFrameJacobian(model, data, qp, frame, pin.LOCAL_WORLD_ALIGNED).copy()
        # J' qdot: the tip's classical acceleration at qddot = 0 (origin, world axes).
        pin.forwardKinematics(model, data, qp, qd, np.zeros(n))
        bias = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        tip_bias = np.concatenate([bias.linear, bias.angular])
        dtau_dq, dtau_dv, _ = pin.computeRNEADerivatives(model, data, qp, qd, qdd)
        dtau_dq, dtau_dv = dtau_dq.copy(), dtau_dv.copy()
        dqdd_dq, dqdd_dv, minv = pin.computeABADerivatives(model, data, qp, qd, tau)
        dqdd_dq, dqdd_dv, minv = dqdd_dq.copy(), dqdd_dv.copy(), symmetric(minv)
        Y = pin.computeJointTorqueRegressor(model, data, qp, qd, qdd).copy()
        # The script's own checks.
        assert rel(M @ qdd + nle, tau_id) < 1e-9, name
        assert rel(M @ qdd_fd + nle, tau) < 1e-9, name
        assert rel(Y @ theta, tau_id) < 1e-9, name
        assert rel(minv @ M, np.eye(n)) < 1e-9, name
        assert np.max(np.abs(qd)) < 0.005 or k < STATES - LOW_SPEED
        states.append({
            "q": vector(q), "qdot": vector(qd), "qddot": vector(qdd), "tau": vector(tau),
            "M": matrix(M), "g": vector(g), "nle": vector(nle), "rnea": vector(tau_id),
            "aba": vector(qdd_fd), "tip_R": matrix(pose.rotation), "tip_p": vector(pose.translation),
            "tip_jacobian": matrix(J), "tip_bias_acceleration": vector(tip_bias),
            "dtau_dq": matrix(dtau_dq), "dtau_dv": matrix(dtau_dv),
            "dqdd_dq": matrix(dqdd_dq), "dqdd_dv": matrix(dqdd_dv), "Minv": matrix(minv),
            "regressor": matrix(Y),
        })
    return {
        "file": file,
        "tip": tip,
        "joint_names": names,
        "locked_joints": locked,
        "gravity": GRAVITY,
        "moving_mass": float(sum(model.inertias[i].mass for i in range(1, model.njoints))),
        "states": states,
    }


def main():
    rng = np.random.default_rng(SEED)
    out = {
        "generator": "tests/data/real_robots/make_reference.py",
        "pinocchio": pin.__version__,
        "regressor_parameters": REGRESSOR_PARAMETERS,
        "regressor_note": "per body in chain order, in the body's joint frame; the inertia "
                          "about that frame's origin (Pinocchio's Inertia.toDynamicParameters)",
        "arms": {},
    }
    for name, file, tip in ARMS:
        out["arms"][name] = reference_of(name, file, tip, rng)
    with open(os.path.join(HERE, "reference.json"), "w", encoding="utf-8") as f:
        json.dump(out, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
