"""Scenarios, results, models and the low-level closed loop."""
from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from . import _core


def value_text(v) -> str:
    """An override value as the text `--set key=value` would carry (parsed as YAML)."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return _core.format_number(float(v))
    if isinstance(v, str):
        return v
    if isinstance(v, (Sequence, np.ndarray)):
        return "[" + ", ".join(value_text(x) for x in v) + "]"
    raise TypeError(f"cannot give {type(v).__name__} {v!r} as a scenario value")


def _overrides(set) -> list[tuple[str, str]]:
    if set is None:
        return []
    if isinstance(set, Mapping):
        return [(str(k), value_text(v)) for k, v in set.items()]
    return [(str(k), value_text(v)) for k, v in set]


class Scenario:
    """A scenario checked as `rtmanip run --check` checks it: its YAML text, the name it
    reports as its file, and the overrides applied (in order). Cheap to pickle: it ships
    as text, which is how a sweep sends it to Dask workers.

    It is prepared once, here: parsed, checked, its model and controller built, and the
    files it names (a URDF, say) read. Every ``run()`` of its own command and integrator
    starts from that prepared state, so it gives what a fresh load would, without that work
    again; load the file again to pick up a change to a file it names."""

    def __init__(self, text: str, file: str, overrides=(), integrator: str | None = None):
        self.text = text
        self.file = file
        self.overrides = list(overrides)
        self.integrator = integrator or ""
        self._prepared = _core.prepare(self.text, self.file, self.overrides, self.integrator, "run")
        (self.name, self.description, self.model_type, self.controller_type,
         self.sample_time_s, self.duration_s, self.integrator_used) = self._prepared.info

    def with_overrides(self, set) -> "Scenario":
        """The same scenario with more overrides applied after its own."""
        return Scenario(self.text, self.file, self.overrides + _overrides(set), self.integrator)

    def run(self, integrator: str | None = None, timeseries: bool = True, command: str = "run") -> "Result":
        """Runs the closed loop (or the paper experiment) as `rtmanip run` does, in memory;
        command="analyze" or "modes" as those commands do. Raises ScenarioError for bad
        input, SolverError when a solver fails, DivergedError when the state becomes
        non-finite."""
        integrator = integrator if integrator is not None else self.integrator
        if command == self._prepared.command and integrator == self._prepared.integrator:
            report, outputs = self._prepared.run(timeseries)
        else:
            report, outputs = _core.run(self.text, self.file, self.overrides, integrator, timeseries, command)
        return Result(json.loads(report), outputs, self)

    def ik(self, pose, frame: str | None = None, position_only: bool = False,
           max_iterations: int = 100, solver: str = "lm") -> dict:
        """The joint angles that place the tip (or the origin of the link ``frame``) at
        ``pose`` = (x, y, z, roll, pitch, yaw) in the base frame (m, rad; URDF's
        R = Rz(yaw) Ry(pitch) Rx(roll)), from the scenario's initial joints, as `rtmanip ik
        --json` prints them: a dict with q, status, converged, residual, position_error_m,
        rotation_error_rad, iterations. A pose the solver does not reach is returned with
        converged False (the command line's exit 3) and the closest pose found.
        ``solver`` is "lm" (Levenberg-Marquardt, the real-time solver) or "slsqp" (NLopt's
        SLSQP with the joint limits as bounds; ``max_iterations`` is then its budget of
        evaluations). Raises ScenarioError for a frame that is no link, a pose of other than
        six numbers or another solver."""
        return json.loads(_core.ik(self.text, self.file, self.overrides,
                                   [float(v) for v in pose], frame or "", position_only,
                                   max_iterations, solver))

    def identify(self, data=None, cutoff_hz: float = 10.0, weighted: bool = True,
                 margin: int = -1, held: bool = False, consistent: bool = False, validation=None):
        """`rtmanip identify --json`: the scenario's arm's base parameters estimated from the
        record ``data`` (a CSV path: a run's timeseries, or any CSV with its t_s, q and tau
        columns; docs/identification.md), or with ``data=None`` from the scenario's own run
        measured as its identify: block says (noise, quantisation; the truth then known).
        Returns a pandas DataFrame indexed by the base parameters' names with columns model
        (the scenario model's value), estimate and std_dev (and, for a simulated record,
        error and relative_error); ``attrs`` holds the rest of the report (samples,
        condition, joint_sigma, residual_rms, simulation with its validation run, ...).
        ``held``: the torque is a command held over each sample, as in a run's CSV (else a
        measured torque; a simulated record always is). ``consistent``: also the physically
        consistent parameters nearest the estimate (a column ``consistent``;
        ``attrs["consistent"]`` holds how far they moved and the standard parameters behind
        them). ``validation``: a second recorded CSV (with ``data``), not fitted:
        ``attrs["validation"]`` gives the torque rms per joint each parameter set predicts
        along it (a simulated record takes its identify.validation block instead). Raises
        ScenarioError for a bad record, naming its line."""
        import pandas as pd
        data = "" if data is None else os.fspath(data)
        validation = "" if validation is None else os.fspath(validation)
        r = json.loads(_core.identify(self.text, self.file, self.overrides, data,
                                      float(cutoff_hz), bool(weighted), int(margin),
                                      bool(held), bool(consistent), validation))
        params = r.pop("parameters")
        df = pd.DataFrame(params).set_index("name")
        df.attrs.update(r)
        return df

    def model(self) -> "_core.Model":
        """The scenario's model, built by its model entry."""
        return _core.model(self.text, self.file, self.overrides)

    def controller(self) -> "_core.Controller":
        """The scenario's controller as its controller entry builds it for `rtmanip run`
        (the same gains, limits, estimate and sample checks), to step from a Python loop or a
        hardware script: ``u = c.step(y, r)`` with y the measurement (``c.measurement_size``
        values: what the entry reads, e.g. [q, q'] for pd/pid, the plant output for
        feedback_linearization) and r the reference value per joint, optionally followed by
        its rate, acceleration and jerk; ``c.reset()``, ``c.faults``. Raises ScenarioError."""
        return _core.controller(self.text, self.file, self.overrides)

    def __repr__(self) -> str:
        return (f"Scenario({self.name!r}, file={self.file!r}, model={self.model_type!r}, "
                f"controller={self.controller_type!r}, overrides={self.overrides!r})")

    def __getstate__(self):
        return {"text": self.text, "file": self.file, "overrides": self.overrides,
                "integrator": self.integrator}

    def __setstate__(self, s):
        self.__init__(s["text"], s["file"], s["overrides"], s["integrator"])


class Result:
    """One run: ``report`` is the object `rtmanip run --json` prints (``outputs`` empty),
    ``metrics`` its metrics, ``timeseries`` the CSV's columns as float64 arrays."""

    def __init__(self, report: dict, outputs, scenario: "Scenario | None" = None):
        self.report = report
        self.scenario = scenario
        self.metrics: dict = report["metrics"]
        self.tables: dict[str, dict[str, np.ndarray]] = {}
        self.files: dict[str, str] = {}
        for file_name, columns, values, text in outputs:
            if columns:
                # values is (columns, rows): each column a contiguous view, nothing copied
                self.tables[file_name] = {c: values[i] for i, c in enumerate(columns)}
            else:
                self.files[file_name] = text
        name = f"{report['scenario']}_timeseries.csv"
        self.timeseries: dict[str, np.ndarray] = self.tables.get(name, {})

    def animate(self, path, **options) -> dict:
        """The arm drawn moving along this run (:func:`rtmanip.animate`): ``path`` a .gif, or
        a .png whose stem names the frames. Needs matplotlib."""
        if self.scenario is None or not self.timeseries:
            raise ValueError("animate needs a run of a scenario with its time series")
        from ._animate import animate
        return animate(self.scenario, self, path, **options)

    def to_pandas(self, table: str | None = None):
        """The time series (or another table the run streamed) as a pandas DataFrame."""
        import pandas as pd
        return pd.DataFrame(self.timeseries if table is None else self.tables[table])

    def __repr__(self) -> str:
        return f"Result({self.report['scenario']!r}, metrics={self.metrics!r})"


def _config_candidates(path: str) -> list[Path]:
    out = [Path(path)]
    env = os.environ.get("RTMANIP_CONFIG_DIR")
    if env:
        out.append(Path(env) / path)
    return out


def load(path, set=None, integrator: str | None = None) -> Scenario:
    """Loads a scenario file with `--set`-style overrides, e.g. set={"model.mass": 2.0}.
    A relative path not found is looked up in $RTMANIP_CONFIG_DIR, as the CLI does."""
    for p in _config_candidates(str(path)):
        if p.is_file():
            return Scenario(p.read_text(), str(p), _overrides(set), integrator)
    if Path(path).is_dir():
        raise _core.ScenarioError(f"{path}: (file): is a directory, not a scenario file")
    raise _core.ScenarioError(f"{path}: (file): no such scenario file")


def loads(text: str, set=None, name: str = "<string>", integrator: str | None = None) -> Scenario:
    """A scenario from YAML text; `name` is its file in messages."""
    return Scenario(text, name, _overrides(set), integrator)


def ik(path, pose, frame: str | None = None, position_only: bool = False,
       max_iterations: int = 100, set=None, solver: str = "lm") -> dict:
    """`rtmanip ik`: :meth:`Scenario.ik` of the scenario file ``path`` (or a Scenario)."""
    sc = path if isinstance(path, Scenario) else load(path, set=set)
    return sc.ik(pose, frame=frame, position_only=position_only, max_iterations=max_iterations,
                 solver=solver)


def identify(path, data=None, cutoff_hz: float = 10.0, weighted: bool = True, margin: int = -1,
             held: bool = False, consistent: bool = False, validation=None, set=None):
    """`rtmanip identify`: :meth:`Scenario.identify` of the scenario file ``path`` (or a
    Scenario)."""
    sc = path if isinstance(path, Scenario) else load(path, set=set)
    return sc.identify(data, cutoff_hz=cutoff_hz, weighted=weighted, margin=margin, held=held,
                       consistent=consistent, validation=validation)


def model(type: str, **params) -> "_core.Model":
    """A model built by its model entry from the keys of a scenario's model: block, e.g.
    rtmanip.model("pendulum", mass=1.0, length=0.5)."""
    doc = {"name": "model", "sample_time_s": 0.001, "duration_s": 1.0, "model": {"type": type, **params}}
    return _core.model(json.dumps(doc), f"model({type})", [])


def simulate(model, controller, reference, h: float, n: int, x0=None, integrator: str = "rk4",
             substeps: int = 1) -> dict:
    """The C++ closed loop of a model and a controller: n samples of period h with the
    command held between them, plus the final one. The controller is a PID/PD object
    (measuring the joint state; `reference` is [q_d, q_d']) or a scenario's controller
    (Scenario.controller(): its measurement is taken of the model's state as `rtmanip run`
    takes it; `reference` is the value per joint, optionally followed by its rate,
    acceleration and jerk). `reference` is constant or one row per sample (n + 1 rows).
    Returns {"t", "x", "u", "r", "faults"} as float64 arrays (faults as uint32)."""
    ref = np.asarray(reference, dtype=np.float64)
    if ref.ndim == 1:
        ref = ref.reshape(1, -1)
    t, x, u, r, f = _core.simulate(model, controller, np.ascontiguousarray(ref), float(h), int(n),
                                   None if x0 is None else np.asarray(x0, dtype=np.float64),
                                   integrator, int(substeps))
    return {"t": t[:, 0], "x": x, "u": u, "r": r, "faults": f[:, 0].astype(np.uint32)}
