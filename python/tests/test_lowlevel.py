"""The controller objects step exactly like hand-computed PID samples; the models are their
C++ model entries; simulate() is the runner's loop."""
from __future__ import annotations

import math

import numpy as np
import pytest

import rtmanip
from conftest import CONFIG
from rtmanip.controllers import PD, PID

# Dyadic numbers: every product and sum below is exact in binary, so the hand computation
# and the C++ controller must agree to the last bit.
KP, KI, KD, H = 2.0, 0.5, 0.25, 0.125


def test_pid_steps_like_the_law_by_hand():
    c = PID(KP, KI, KD, h=H)
    integral = 0.0
    for q, qd, r, rd in [(0.0, 0.0, 1.0, 0.0), (0.25, 0.5, 1.0, 0.0), (0.5, 1.0, 1.0, 0.5), (1.5, -0.5, 1.0, 0.0)]:
        e = r - q
        u = KP * e + integral + KD * (rd - qd)
        integral += KI * H * e
        got = c.step(np.array([q, qd]), np.array([r, rd]))
        assert got.tolist() == [u]
        assert c.integral.tolist() == [integral]
        assert c.faults == []
    c.reset()
    assert c.integral.tolist() == [0.0]
    assert c.step(np.array([0.0, 0.0]), np.array([1.0, 0.0])).tolist() == [KP * 1.0]


def test_pid_saturates_with_conditional_anti_windup_per_joint():
    c = PID([KP, 8.0], KI, 0.0, h=H, u_max=[0.0, 1.0])
    # joint 1: v = 8 * 0.5 = 4 > 1: clipped, and the error pushes outward, so I holds.
    u = c.step(np.array([0.0, 0.0, 0.0, 0.0]), np.array([0.5, 0.5, 0.0, 0.0]))
    assert u.tolist() == [KP * 0.5, 1.0]
    assert c.integral.tolist() == [KI * H * 0.5, 0.0]
    assert c.faults == ["saturated"] and c.latched_faults == ["saturated"]
    u = c.step(np.array([0.5, 0.5, 0.0, 0.0]), np.array([0.5, 0.5, 0.0, 0.0]))
    assert u.tolist() == [KI * H * 0.5, 0.0]
    assert c.faults == [] and c.latched_faults == ["saturated"]


def test_pd_and_bad_input_hold_the_last_command():
    c = PD(KP, KD, h=H)
    u = c.step(np.array([0.5, 1.0]), np.array([1.0, 0.0]))
    assert u.tolist() == [KP * 0.5 - KD * 1.0]
    held = c.step(np.array([np.nan, 0.0]), np.array([1.0, 0.0]))
    assert held.tolist() == u.tolist()
    assert c.faults == ["non_finite_input"] and c.fault_count == 1
    assert c.step(np.array([0.5, 1.0]), np.array([1.0, 0.0]), 0.0).tolist() == u.tolist()
    assert "bad_sample_time" in c.faults
    with pytest.raises(ValueError, match="expected 2 values"):
        c.step(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="kp"):
        PID(-1.0)


def test_models_are_their_entries():
    m = rtmanip.model("pendulum", mass=2.0, length=0.5, damping=0.25)
    assert (m.type, m.n_states, m.n_inputs) == ("pendulum", 2, 1)
    x, u = np.array([0.5, 1.5]), np.array([0.75])
    ml2 = 2.0 * 0.5 * 0.5
    want = (0.75 - 0.25 * 1.5 - 2.0 * 9.81 * 0.5 * math.sin(0.5)) / ml2
    assert m.derivative(0.0, x, u).tolist() == [1.5, want]
    assert m.gravity(np.array([0.5])).tolist() == [2.0 * 9.81 * 0.5 * math.sin(0.5)]
    q, qd, qdd = np.array([0.5]), np.array([1.5]), np.array([-2.0])
    assert m.rnea(q, qd, qdd)[0] == pytest.approx(ml2 * -2.0 + 0.25 * 1.5 + 2.0 * 9.81 * 0.5 * math.sin(0.5), rel=1e-15)
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.model("pendulum", mass=-1.0, length=0.5)
    assert e.value.key == "model.mass"


def test_the_dh_arm_inverse_dynamics(pendulum_file):
    from conftest import CONFIG
    arm = rtmanip.load(CONFIG / "combos/dh_arm_pid_gravity.yaml").model()
    q, qd, qdd = np.array([0.1, -0.4, 1.2]), np.array([0.3, 2.0, -1.0]), np.array([1.0, -0.5, 2.0])
    tau = arm.rnea(q, qd, qdd)
    np.testing.assert_allclose(tau, arm.mass_matrix(q) @ qdd + arm.bias(q, qd), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(arm.rnea(q, np.zeros(3), np.zeros(3)), arm.gravity(q))
    M = arm.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, rtol=1e-14, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    with pytest.raises(TypeError, match="has no mass_matrix"):
        rtmanip.load(CONFIG / "master_slave/sim1.yaml").model().mass_matrix(np.zeros(2))


def test_simulate_is_the_runners_loop(pendulum_file):
    text = """\
name: sim
sample_time_s: 0.01
duration_s: 2.0
integrator: rk4
model: {type: pendulum, mass: 1.0, length: 0.5, damping: 0.05}
reference: {type: constant, value: [0.8]}
controller: {type: pid, kp: 40.0, ki: 5.0, kd: 3.0, u_max: 6.0}
"""
    res = rtmanip.loads(text).run()
    m = rtmanip.model("pendulum", mass=1.0, length=0.5, damping=0.05)
    c = PID(40.0, 5.0, 3.0, h=0.01, u_max=6.0)
    out = rtmanip.simulate(m, c, [0.8, 0.0], h=0.01, n=200)
    ts = res.timeseries
    np.testing.assert_array_equal(out["t"], ts["t_s"])
    np.testing.assert_array_equal(out["x"][:, 0], ts["theta_rad"])
    np.testing.assert_array_equal(out["x"][:, 1], ts["omega_rad_per_s"])
    np.testing.assert_array_equal(out["u"][:, 0], ts["torque_Nm"])
    np.testing.assert_array_equal(out["faults"], ts["faults"])
    assert out["faults"].max() == 4  # saturated at the start


def a_run_of_about(pendulum_file, wall_s: float) -> rtmanip.Scenario:
    """The pendulum scenario lengthened to a run of about wall_s seconds on this build (long
    enough for the other thread to be scheduled while it runs; nothing asserts a time)."""
    import time
    t0 = time.perf_counter()
    rtmanip.load(pendulum_file, set={"duration_s": 10.0}).run(timeseries=False)
    per_s = (time.perf_counter() - t0) / 10.0  # wall time per simulated second, this build
    return rtmanip.load(pendulum_file, set={"duration_s": min(5e4, max(10.0, wall_s / per_s))})


def test_the_gil_is_released_while_cpp_runs(pendulum_file):
    """A Python thread runs while another runs a scenario. The interpreter's switch interval
    is made so long that a thread holding the GIL never has it taken away: the main thread
    can only run Python between the worker's `started` and `done` events if the worker gave
    the GIL up itself, and the only place it can do that is inside Scenario.run (C++). With
    the GIL held for the whole run, the main thread would first run again once the worker
    has set `done` and ended: it would count 0 turns."""
    import sys
    import threading
    sc = a_run_of_about(pendulum_file, 0.5)
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        sc.run(timeseries=False)
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        t = threading.Thread(target=work)
        t.start()
        started.wait()
        turns = 0
        while not done.wait(0.001):  # waiting gives the GIL up: the worker can take it to end
            turns += 1
        t.join()
    finally:
        sys.setswitchinterval(interval)
    assert turns > 0


def test_a_scenarios_runs_do_not_carry_a_reports_counts_over():
    # Seed 003's minimum_time_plan report counts the samples it planned (plan_steps) as the
    # run goes. Every run of one Scenario starts from the state load() prepared, so the
    # second run counts from zero again, as a fresh load's run does.
    set = {"duration_s": 0.2, "controller.selection": "minimum_time_plan"}
    sc = rtmanip.load(CONFIG / "near_min_time/case_a.yaml", set=set)
    first, second = sc.run(timeseries=False), sc.run(timeseries=False)
    fresh = rtmanip.load(CONFIG / "near_min_time/case_a.yaml", set=set).run(timeseries=False)
    assert first.metrics["plan_steps"] > 0
    assert second.metrics == first.metrics == fresh.metrics


def test_one_scenario_run_from_two_threads_at_once_gives_each_the_same_run(pendulum_file):
    """Scenario.run uses the state load() prepared; a second thread that finds it in use
    prepares its own. Both runs, overlapping in time, equal the run made alone. They
    overlapped if each had started before the other ended: each thread sets its `started`
    event before its run and `done` after it, and records whether the other had ended when
    it started and whether the other had started when it ended."""
    import threading
    sc = a_run_of_about(pendulum_file, 0.3)
    alone = sc.run()
    start = threading.Barrier(2)
    started, done = [threading.Event(), threading.Event()], [threading.Event(), threading.Event()]
    got, other_done_at_start, other_started_at_end = [None, None], [None, None], [None, None]

    def work(i):
        start.wait()
        started[i].set()
        other_done_at_start[i] = done[1 - i].is_set()
        got[i] = sc.run()
        other_started_at_end[i] = started[1 - i].is_set()
        done[i].set()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert other_done_at_start == [False, False]  # neither started after the other ended
    assert other_started_at_end == [True, True]   # neither ended before the other started
    for r in got:
        assert r.report == alone.report
        for c in alone.timeseries:
            np.testing.assert_array_equal(r.timeseries[c], alone.timeseries[c])


# ---- a scenario's controller, as its controller entry builds it --------------------------

def test_scenario_controller_steps_like_the_run_it_comes_from():
    # The pd entry's controller of config/pendulum/pd_step.yaml, stepped on the run's own
    # recorded measurements [theta, omega] and reference (constant: rate 0), gives the run's
    # recorded torque at every sample, to the last bit; the first by hand: kp r + u_ff.
    sc = rtmanip.load(CONFIG / "pendulum/pd_step.yaml", set={"duration_s": 0.5})
    ts = sc.run().timeseries
    c = sc.controller()
    assert (c.type, c.h, c.measurement_size, c.inputs) == ("pd", 0.001, 2, 1)
    u = np.array([c.step(np.array([q, w]), np.array([r, 0.0]))[0]
                  for q, w, r in zip(ts["theta_rad"], ts["omega_rad_per_s"], ts["theta_ref_rad"])])
    assert u[0] == 40.0 * 0.8 + 3.5186
    assert np.array_equal(u, ts["torque_Nm"])
    assert c.faults == []


def test_scenario_controller_holds_its_command_on_a_nan_and_says_so():
    c = rtmanip.load(CONFIG / "pendulum/pd_step.yaml").controller()
    u0 = c.step(np.array([0.1, 0.0]), np.array([0.8]))
    assert c.step(np.array([math.nan, 0.0]), np.array([0.8])).tolist() == u0.tolist()
    assert c.faults == ["non_finite_input"]
    c.reset()
    assert c.step(np.array([0.1, 0.0]), np.array([0.8])).tolist() == u0.tolist()
    assert c.faults == []


def test_scenario_controller_refuses_wrong_sizes_and_the_analog_law():
    c = rtmanip.load(CONFIG / "pendulum/pd_step.yaml").controller()
    with pytest.raises(ValueError, match="measurement"):
        c.step(np.array([0.1]), np.array([0.8]))
    with pytest.raises(ValueError, match="reference value"):
        c.step(np.array([0.1, 0.0]), np.zeros(5))
    with pytest.raises(rtmanip.ScenarioError, match="implementation"):
        rtmanip.load(CONFIG / "armature_arm/table1_err5_payload0.yaml").controller()


def test_feedback_linearization_controller_of_a_sampled_scenario():
    # The seed 001 sampled law: y = [q, q', q'', i] (12), r = [q_d, q_d', q_d'', q_d'''].
    c = rtmanip.load(CONFIG / "armature_arm/sampled_1ms_exact.yaml").controller()
    assert (c.measurement_size, c.inputs) == (12, 3)
    model = rtmanip.load(CONFIG / "armature_arm/sampled_1ms_exact.yaml").model()
    y = model.output(0.0, model.x0)
    u = c.step(y, np.concatenate([y[:3], np.zeros(9)]))
    # At rest on the reference with the exact model the law is the holding voltage R i.
    assert np.allclose(u, 1.6 * model.x0[6:9], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("file", ["pendulum/pd_step.yaml", "flexible_link/position_pid.yaml",
                                  "serial_arm/panda_square_impedance.yaml"])
def test_simulate_with_a_scenario_controller_is_the_run(file):
    # The scenario's own model and controller in simulate() give `rtmanip run`'s time series
    # to the last bit: the measurement (joint state for pd, the modified PID's for the
    # flexible link) is taken of the model's state as the runner takes it, and a task-space
    # law's Cartesian path is evaluated at the sample time as the runner evaluates it.
    sc = rtmanip.load(CONFIG / file, set={"duration_s": 0.5})
    ts = sc.run().timeseries
    model, c = sc.model(), sc.controller()
    cols = list(ts)
    nx, nu = len(model.x0), c.inputs
    n = len(ts["t_s"]) - 1
    ref = np.array([ts[cols[1 + nx + j]][0] for j in range(nu)])  # constant references
    out = rtmanip.simulate(model, c, ref, h=c.h, n=n)
    np.testing.assert_array_equal(out["t"], ts["t_s"])
    for i in range(nx):
        np.testing.assert_array_equal(out["x"][:, i], ts[cols[1 + i]], err_msg=cols[1 + i])
    for j in range(nu):
        np.testing.assert_array_equal(out["u"][:, j], ts[cols[1 + nx + nu + j]], err_msg=cols[1 + nx + nu + j])
    np.testing.assert_array_equal(out["faults"], ts["faults"].astype(np.uint32))
    assert out["x"][-1, 0] != out["x"][0, 0]  # it moved


def test_minimum_time_plan_controller_keeps_its_predictor_and_is_the_run():
    # Seed 003's receding-horizon rule predicts with a copy of the scenario's plant. The
    # controller handed out by Scenario.controller() outlives the scenario's job and must
    # keep that predictor: stepped by simulate() it gives `rtmanip run`'s series to the bit.
    sc = rtmanip.load(CONFIG / "near_min_time/case_a.yaml",
                      set={"duration_s": 0.3, "controller.selection": "minimum_time_plan"})
    ts = sc.run().timeseries
    model, c = sc.model(), sc.controller()
    del sc
    n = len(ts["t_s"]) - 1
    out = rtmanip.simulate(model, c, np.array([0.0, 0.0, np.pi / 2]), h=c.h, n=n, substeps=10)
    for i, col in enumerate(["q1_rad", "q2_rad", "q3_rad", "qd1_rad_per_s", "qd2_rad_per_s", "qd3_rad_per_s"]):
        np.testing.assert_array_equal(out["x"][:, i], ts[col], err_msg=col)
    for j in range(3):
        np.testing.assert_array_equal(out["u"][:, j], ts[f"U{j + 1}_Nm"])
    assert np.array_equal(np.asarray(ts["plan_samples"][:3]), [13.0, 12.0, 11.0])  # the plan shortens


def test_simulate_with_a_scenario_controller_refuses_another_plant_and_bad_references():
    c = rtmanip.load(CONFIG / "pendulum/pd_step.yaml").controller()
    arm = rtmanip.load(CONFIG / "armature_arm/sampled_1ms_exact.yaml").model()
    with pytest.raises(ValueError, match="built for a plant of 2 states and 1 inputs"):
        rtmanip.simulate(arm, c, [0.8], h=0.001, n=10)
    pendulum = rtmanip.load(CONFIG / "pendulum/pd_step.yaml").model()
    with pytest.raises(ValueError, match="reference"):
        rtmanip.simulate(pendulum, c, np.zeros((3, 1)), h=0.001, n=10)
    with pytest.raises(ValueError, match="reference"):
        rtmanip.simulate(pendulum, c, np.zeros(5), h=0.001, n=10)
    # A NaN in the reference holds the last command and says so in faults.
    ref = np.full((11, 1), 0.8)
    ref[5, 0] = math.nan
    out = rtmanip.simulate(pendulum, c, ref, h=0.001, n=10)
    assert out["u"][5, 0] == out["u"][4, 0]
    assert out["faults"][5] != 0 and out["faults"][4] == 0
