"""The controllers as objects with step(y, r), reset() and faults, for a Python loop or a
hardware script. Each is the header-only C++ controller (include/rtmanip/control/)."""
from __future__ import annotations

import numpy as np

from . import _core


def _list(v) -> list[float]:
    a = np.atleast_1d(np.asarray(v, dtype=np.float64))
    return [float(x) for x in a]


def PID(kp, ki=0.0, kd=0.0, h: float = 1e-3, u_max=0.0, feedforward=0.0,
        anti_windup: str = "conditional", tracking_time=1.0) -> "_core.PID":
    """Per-joint PID (rtmanip::JointPid): y = [q, q'], r = [q_d, q_d'], u = Kp e + I +
    Kd (q_d' - q') + u_ff clipped to u_max (0: no limit), I += Ki h e, anti-windup
    none | conditional | back_calculation. Gains are numbers or one per joint (1 to 6)."""
    return _core.PID(_list(kp), _list(ki), _list(kd), float(h), _list(u_max), _list(feedforward),
                     anti_windup, _list(tracking_time))


def PD(kp, kd=0.0, h: float = 1e-3, u_max=0.0, feedforward=0.0) -> "_core.PID":
    """Per-joint PD: the PID with Ki = 0 and no anti-windup (the `pd` controller entry)."""
    return PID(kp, 0.0, kd, h, u_max, feedforward, "none", 1.0)


__all__ = ["PID", "PD"]
