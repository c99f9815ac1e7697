"""Scenario.run gives the metrics of `rtmanip run --json` for every shipped scenario, and
the time series of its CSV: bit for bit (both are the same C++ prepare/run/report steps),
so the comparison is exact, which implies the 1e-12 the issue asks for."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import rtmanip
from conftest import CONFIG

# Every scenario runs in full except the two longest CVODE runs, shortened for the
# sanitizer build's time budget (11.6 s and 10.1 s in full under ASan): the same --set on
# both sides, so the comparison is as strict.
SHORT = {
    "flexible_link/free_swing.yaml": {"duration_s": 2.0},   # of 10 s
    "master_slave/contact.yaml": {"duration_s": 1.5},       # of 6 s
}
SCENARIOS = sorted(str(p.relative_to(CONFIG)) for p in CONFIG.rglob("*.yaml"))


def sets(overrides: dict) -> list[str]:
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={v}"]
    return out


@pytest.mark.parametrize("name", SCENARIOS)
def test_metrics_equal_the_cli(cli, name):
    path = str(CONFIG / name)
    over = SHORT.get(name, {})
    code, out, err = cli("run", path, "--json", "--out", str(cli.cwd / "out"), *sets(over))
    if code == 2:  # the CLI refuses it: Python raises the same message
        with pytest.raises(rtmanip.ScenarioError) as e:
            rtmanip.load(path, set=over).run()
        assert err == f"rtmanip: error: {e.value}\n"
        return
    assert code == 0, err
    want = json.loads(out)
    scenario = rtmanip.load(path, set=over)
    got = scenario.run(timeseries=False)
    assert got.metrics == want["metrics"]  # exact: same doubles
    for key in ("command", "scenario", "model", "controller", "sample_time_s", "duration_s", "integrator"):
        assert got.report[key] == want[key]
    extra = {k: v for k, v in want.items() if k not in ("outputs",)}
    assert {k: v for k, v in got.report.items() if k != "outputs"} == extra
    # The Scenario's second run starts from the state load() prepared, as the first did:
    # a controller, report or experiment that kept state from the first run differs here.
    assert scenario.run(timeseries=False).report == got.report


def test_the_time_series_is_the_csv(cli, pendulum_file):
    want = cli.run_json(str(pendulum_file))
    csv = next(p for p in want["outputs"] if p.endswith("_timeseries.csv"))
    table = pd.read_csv(csv)
    res = rtmanip.load(pendulum_file).run()
    assert list(res.timeseries) == list(table.columns)
    for c in table.columns:
        np.testing.assert_array_equal(res.timeseries[c], table[c].to_numpy())
    df = res.to_pandas()
    assert df.shape == table.shape and len(df) == 301
    assert res.timeseries["t_s"].dtype == np.float64


def test_overrides_are_the_clis_set(cli, pendulum_file):
    want = cli.run_json(str(pendulum_file), "--set", "controller.kp=80", "--set", "model.mass=2.5",
                        "--set", "reference.to=[0.5]", "--integrator", "heun")
    got = rtmanip.load(pendulum_file, set={"controller.kp": 80, "model.mass": 2.5, "reference.to": [0.5]}).run(
        integrator="heun", timeseries=False)
    assert got.metrics == want["metrics"]
    assert got.report["integrator"] == "heun"
    base = rtmanip.load(pendulum_file).run(timeseries=False)
    assert base.metrics != got.metrics


def test_analyze_equals_the_cli(cli):
    path = str(CONFIG / "armature_arm/table1_err5_payload0.yaml")
    code, out, err = cli("analyze", path, "--json", "--out", str(cli.cwd / "out"))
    assert code == 0, err
    got = rtmanip.load(path).run(command="analyze", timeseries=False)
    assert got.metrics == json.loads(out)["metrics"]
    assert got.report["command"] == "analyze"


def test_ik_equals_the_cli(cli):
    # rtmanip.ik is `rtmanip ik --json`: the same solve, so the same doubles, converged or not.
    path = str(CONFIG / "serial_arm/panda_computed_torque.yaml")
    for pose, extra, solver in (([0.4, 0.1, 0.5, 3.14159, 0.0, 0.0], [], "lm"),
                                ([2.0, 0.0, 0.5, 0.0, 0.0, 0.0], ["--position-only"], "lm"),
                                ([0.4, 0.1, 0.5, 3.14159, 0.0, 0.0], [], "slsqp")):
        code, out, err = cli("ik", path, "--pose", ",".join(repr(v) for v in pose), "--json",
                             "--solver", solver, *extra)
        want = json.loads(out)
        got = rtmanip.ik(path, pose, position_only=bool(extra), solver=solver)
        assert code == (0 if got["converged"] else 3), err
        assert got["solver"] == solver
        assert {k: v for k, v in want.items() if k not in ("command", "scenario", "file", "model")} == got
    with pytest.raises(rtmanip.ScenarioError, match="no link 'hand'"):
        rtmanip.ik(path, [0.4, 0.1, 0.5, 0, 0, 0], frame="hand")
    with pytest.raises(rtmanip.ScenarioError, match="lm or slsqp"):
        rtmanip.ik(path, [0.4, 0.1, 0.5, 0, 0, 0], solver="newton")
