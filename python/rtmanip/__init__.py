"""rtmanip from Python: scenarios run by the C++ runner of the ``rtmanip`` command line,
parameter sweeps (locally or on a Dask cluster), the models and controllers.

    import rtmanip
    sc = rtmanip.load("config/pendulum/pd_step.yaml", set={"controller.kp": 80.0})
    res = sc.run()
    res.metrics["max_abs_error"], res.to_pandas()
    df = rtmanip.sweep(sc, rtmanip.grid({"controller.kp": (20, 80, 7)}))

The metrics are those of ``rtmanip run --json`` bit for bit: both come from the same C++
prepare/run/report steps (src/runner/command.hpp). The GIL is released while C++ runs.
"""
from ._core import DivergedError, ScenarioError, SolverError
from ._animate import animate
from ._scenario import Result, Scenario, identify, ik, load, loads, model, simulate
from ._sweep import grid, normal, random, relative, sweep, uniform
from . import controllers

__all__ = [
    "ScenarioError", "SolverError", "DivergedError", "Scenario", "Result", "load", "loads",
    "ik", "identify", "model", "simulate", "sweep", "grid", "random", "normal", "uniform", "relative", "controllers",
]
