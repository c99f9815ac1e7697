"""rtmanip.sweep: the same DataFrame serially, on C++ threads, on worker processes and on a
Dask LocalCluster; the rows of `rtmanip sweep`; a failed sample is a row with its error,
and so is a sample whose worker process dies; grid values must be finite."""
from __future__ import annotations

import math
import os
import sys

import pandas as pd
import pytest

import rtmanip
from rtmanip import _sweep
from conftest import require_module

# The sample that makes the worker process running it exit (os._exit, as a crash would end
# it): model.mass at this value. Any other sample runs as rtmanip.sweep runs it.
KILLER_MASS = 0.75
_RUN_PAYLOAD = _sweep.run_payload  # the module's own, before a test replaces it


def _run_payload_or_exit(payload, sample):
    if dict(sample).get("model.mass") == _sweep.value_text(KILLER_MASS):
        os._exit(17)
    return _RUN_PAYLOAD(payload, sample)


def _run_chunk_or_exit(payload, samples):
    return [_run_payload_or_exit(payload, s) for s in samples]


def _masses(n):
    """n distinct valid masses, the killer's at index 2."""
    m = [0.5 + 0.05 * i for i in range(n)]
    m = [x if abs(x - KILLER_MASS) > 1e-9 else x + 0.01 for x in m]
    m[2] = KILLER_MASS
    return [{"model.mass": x} for x in m]


@pytest.fixture
def scenario(pendulum_file):
    return rtmanip.load(pendulum_file)


def samples():
    g = rtmanip.grid({"controller.kp": (20.0, 80.0, 3), "controller.kd": [2.0, 4.0]})
    return g


def test_grid_and_random_are_the_clis_samples(cli, pendulum_file, scenario):
    code, _, err = cli("sweep", str(pendulum_file), "--grid", "controller.kp=20:80:3", "--grid",
                       "controller.kd=2:4:2", "--jobs", "2", "--out", "g.csv")
    assert code == 0, err
    g = pd.read_csv(cli.cwd / "g.csv")
    pd.testing.assert_frame_equal(samples(), g[["controller.kp", "controller.kd"]].astype(float), check_exact=True)
    mine = rtmanip.sweep(scenario, samples(), progress=False)
    cols = [c for c in g.columns if c != "error"]
    pd.testing.assert_frame_equal(mine[cols].astype(float), g[cols].astype(float), check_exact=True)

    code, _, err = cli("sweep", str(pendulum_file), "--random", "model.mass=relative(0.1)", "--random",
                       "controller.kp=normal(40,4)", "--samples", "5", "--seed", "9", "--out", "r.csv")
    assert code == 0, err
    r = pd.read_csv(cli.cwd / "r.csv")
    mine = rtmanip.random({"model.mass": rtmanip.relative(0.1), "controller.kp": rtmanip.normal(40, 4)},
                          5, seed=9, scenario=scenario)
    pd.testing.assert_frame_equal(mine, r[["model.mass", "controller.kp"]], check_exact=True)


def test_threads_processes_and_serial_agree(scenario):
    serial = rtmanip.sweep(scenario, samples(), jobs=1, progress=False)
    threads = rtmanip.sweep(scenario, samples(), jobs=2, progress=False)
    procs = rtmanip.sweep(scenario, samples().to_dict("records"), jobs=2, pool="processes", progress=False)
    pd.testing.assert_frame_equal(serial, threads, check_exact=True)
    pd.testing.assert_frame_equal(serial, procs, check_exact=True)
    assert serial["error"].isna().all()
    assert len(serial) == 6 and serial["ise"].nunique() == 6
    # each row is Scenario.run with the sample's overrides
    row = serial.iloc[4]
    one = scenario.with_overrides({"controller.kp": row["controller.kp"], "controller.kd": row["controller.kd"]})
    assert one.run(timeseries=False).metrics["ise"] == row["ise"]


def test_a_failed_sample_is_a_row_with_its_error(scenario):
    df = rtmanip.sweep(scenario, [{"model.mass": 1.0}, {"model.mass": -1.0}, {"model.mass": 0.5},
                                  {"model.mass": 1.0, "integrator": "cvode", "cvode.max_steps": 1}],
                       jobs=2, progress=False)
    assert list(df["error"].isna()) == [True, False, True, False]
    assert "p.yaml: model.mass: must be > 0, got -1" in df.loc[1, "error"]
    assert df.loc[3, "error"].startswith("solver failed: CVODE")
    assert df.loc[0, "ise"] > 0 and df.loc[2, "ise"] > 0
    assert pd.isna(df.loc[1, "ise"])


def test_a_diverging_sample_is_a_failed_row(scenario):
    # damping 1e5 diverges (test_errors.py, test_a_diverging_run_raises_diverged_error).
    df = rtmanip.sweep(scenario, [{"model.damping": 0.05}, {"model.damping": 1e5}],
                       jobs=1, progress=False)
    assert pd.isna(df.loc[0, "error"])
    assert df.loc[1, "error"].startswith("the run diverged at t = ")
    assert "probable cause: " in df.loc[1, "error"]
    assert pd.isna(df.loc[1, "ise"])


def test_a_key_the_scenario_does_not_read_is_bad_input(scenario):
    with pytest.raises(rtmanip.ScenarioError) as e:
        rtmanip.sweep(scenario, [{"controller.kq": 1.0}], progress=False)
    assert e.value.key == "controller.kq"
    assert "unknown key" in str(e.value)


def test_a_dask_local_cluster_gives_the_serial_frame(scenario):
    distributed = require_module("distributed")
    failing = samples().to_dict("records") + [{"model.mass": -2.0}]
    serial = rtmanip.sweep(scenario, failing, jobs=1, progress=False)
    many = rtmanip.grid({"controller.kp": (20.0, 80.0, 20), "controller.kd": [2.0, 4.0]})  # tasks of 3 samples
    many_serial = rtmanip.sweep(scenario, many, jobs=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        on_dask = rtmanip.sweep(scenario, failing, client=client, progress=False)
        again = rtmanip.sweep(scenario, many, client=client, progress=False)  # the same client again
        workers = client.run(lambda: __import__("os").getpid())
    assert len(set(workers.values())) == 2
    pd.testing.assert_frame_equal(serial, on_dask, check_exact=True)
    pd.testing.assert_frame_equal(many_serial, again, check_exact=True)
    assert on_dask["error"].notna().tolist() == [False] * 6 + [True]


def test_a_process_pool_worker_that_dies_loses_only_its_sample(scenario, monkeypatch):
    # The pool's workers run _run_payload_or_exit (imported by reference from this module),
    # which ends its process on the killer sample. The sweep still returns one row per
    # sample: the killer's an error saying its worker died, every other the serial run's.
    samples = _masses(7)
    serial = rtmanip.sweep(scenario, samples, jobs=1, progress=False)
    monkeypatch.setattr(_sweep, "run_payload", _run_payload_or_exit)
    procs = rtmanip.sweep(scenario, samples, jobs=2, pool="processes", progress=False)
    assert len(procs) == len(samples)
    assert procs["error"].notna().tolist() == [i == 2 for i in range(len(samples))]
    assert procs.loc[2, "error"].startswith("worker process died running this sample (BrokenProcessPool")
    assert pd.isna(procs.loc[2, "ise"])
    keep = procs["error"].isna()
    # The error row's NaN makes integer metric columns float: the values must be equal.
    pd.testing.assert_frame_equal(procs[keep], serial[keep], check_exact=True, check_dtype=False)


def test_a_dask_worker_that_dies_loses_only_its_sample(scenario, monkeypatch):
    # 40 samples on 2 workers: tasks of 3 samples. The task holding the killer sample ends
    # its worker (the nanny starts another); with allowed-failures 0 the scheduler gives it
    # up at once (KilledWorker), as it does a task that was queued on that worker. Their
    # samples run again one by one: the killer's ends a worker again and is an error row,
    # the others give the serial run's rows. Queued tasks are held at the scheduler
    # (worker-saturation 1): a worker holds only the task it runs.
    distributed = require_module("distributed")
    dask = require_module("dask")
    cloudpickle = require_module("cloudpickle")
    samples = _masses(40)
    serial = rtmanip.sweep(scenario, samples, jobs=1, progress=False)
    monkeypatch.setattr(_sweep, "run_payload", _run_payload_or_exit)
    monkeypatch.setattr(_sweep, "run_chunk", _run_chunk_or_exit)
    module = sys.modules[__name__]
    cloudpickle.register_pickle_by_value(module)  # the workers need not import this file
    try:
        with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                              "distributed.scheduler.worker-saturation": 1.0}), \
             distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address=None) as cluster, distributed.Client(cluster) as client:
            on_dask = rtmanip.sweep(scenario, samples, client=client, progress=False)
    finally:
        cloudpickle.unregister_pickle_by_value(module)
    assert len(on_dask) == len(samples)
    assert on_dask["error"].notna().tolist() == [i == 2 for i in range(len(samples))]
    assert on_dask.loc[2, "error"].startswith("KilledWorker: ")
    keep = on_dask["error"].isna()
    # The error row's NaN makes integer metric columns float: the values must be equal.
    pd.testing.assert_frame_equal(on_dask[keep], serial[keep], check_exact=True, check_dtype=False)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_grid_refuses_a_value_that_is_not_finite_naming_its_key(bad):
    text = _sweep.value_text(bad)
    for axes in ({"controller.kp": [20.0, bad]}, {"controller.kp": (bad, 80.0, 3)}, {"controller.kp": (20.0, bad, 3)}):
        with pytest.raises(rtmanip.ScenarioError) as e:
            rtmanip.grid({"controller.kd": [2.0], **axes})
        assert e.value.key == "controller.kp"
        assert str(e.value) == f"--grid: controller.kp: '{text}' is not a finite number"


def test_the_clis_grid_refuses_a_value_that_is_not_finite_naming_its_key(cli, pendulum_file):
    for spec, text in (("nan:80:3", "nan"), ("20:inf:3", "inf"), ("-inf:80:3", "-inf")):
        code, _, err = cli("sweep", str(pendulum_file), "--grid", f"controller.kp={spec}", "--out", "g.csv")
        assert code == 2, err
        assert err == f"rtmanip: error: --grid: controller.kp: '{text}' is not a finite number\n"
        assert not (cli.cwd / "g.csv").exists()
