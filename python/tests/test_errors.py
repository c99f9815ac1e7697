"""Bad input raises ScenarioError naming file, line and key (as the CLI's exit-2 line); a
solver failure raises SolverError."""
from __future__ import annotations

import pytest

import rtmanip
from conftest import PENDULUM


def test_a_bad_value_in_the_file_names_file_line_and_key(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text(PENDULUM.replace("mass: 1.0", "mass: heavy"))
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.load(p)
    assert (e.value.file, e.value.line, e.value.key) == (str(p), 5, "model.mass")
    assert str(e.value) == f"{p}:5: model.mass: expected a number, got 'heavy'"
    assert isinstance(e.value, ValueError)


def test_a_bad_override_names_its_key(pendulum_file):
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.load(pendulum_file, set={"model.mass": -2.0})
    assert e.value.key == "model.mass" and e.value.line == 0
    assert str(e.value).endswith("model.mass: must be > 0, got -2 (value given with --set)")
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.load(pendulum_file, set={"controller.kq": 1})
    assert e.value.key == "controller.kq"
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.load(pendulum_file).run(integrator="leapfrog")
    assert "leapfrog" in str(e.value)


def test_missing_files_syntax_and_pairs(tmp_path):
    with pytest.raises(rtmanip.ScenarioError, match="no such scenario file"):
        rtmanip.load(tmp_path / "none.yaml")
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.loads("name: x\nmodel: [1, 2\n", name="s.yaml")
    assert e.value.key == "(syntax)" and e.value.file == "s.yaml"
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.loads(PENDULUM.replace("type: pid, kp: 40.0, ki: 5.0, kd: 3.0, u_max: 6.0",
                                       "type: feedback_linearization"), name="fl.yaml")
    assert e.value.key == "controller.type"
    assert "feedback_linearization needs a third-order drive model; pendulum has none" in str(e.value)


def test_a_solver_failure_raises_solver_error(pendulum_file):
    sc = rtmanip.load(pendulum_file, set={"integrator": "cvode", "cvode.max_steps": 1})
    with pytest.raises(rtmanip.SolverError) as e:
        sc.run()
    assert e.value.solver == "CVODE"
    assert str(e.value).startswith("CVODE: ")


def test_a_diverging_run_raises_diverged_error(pendulum_file):
    # A hinge damping c = 1e5 N m s/rad on m l^2 = 0.25 kg m^2 at h = 1 ms: h c / (m l^2) =
    # 400, which RK4 (the pendulum's damping explicit) amplifies by 1.06e9 a sample from the
    # step at 0.05 s; the rate passes 1.8e308 within 35 samples, by t = 0.085 s
    # (tests/cli/test_sweep.cpp).
    sc = rtmanip.load(pendulum_file, set={"model.damping": 1e5})
    with pytest.raises(rtmanip.DivergedError) as e:
        sc.run()
    assert 0.05 < e.value.time < 0.09
    assert e.value.state in ("theta_rad", "omega_rad_per_s")
    assert e.value.cause.startswith("probable cause: ")
    assert str(e.value).startswith("the run diverged at t = ")
    assert isinstance(e.value, RuntimeError)
