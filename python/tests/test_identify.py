"""Identification from Python (rtmanip.identify, docs/identification.md): on a record of the
Panda tracking an excitation that `rtmanip excite` designed (a small budget here), the
DataFrame holds the command line's `rtmanip identify --json` numbers for the same CSV, one
row per base parameter, and the estimate is the scenario model's base parameters within the
first-order bound the C++ test states (2 kappa (6.2e-6 + 1.6e-6) of the reported condition
kappa: the filter's loss and the central differences' error at the series' 0.5 Hz); with
consistent=True the physically consistent parameters and the identified URDF are the
command line's --consistent ones; a CSV without a joint's column raises ScenarioError
naming it. Without data, the
shipped panda_identification.yaml's simulated record gives the command line's numbers too
(the same seed draws the same noise), with each parameter's error against the truth; a
scenario with neither raises ScenarioError. A noise study (torque noise x record length)
on a Dask LocalCluster gives the serial sweep's rows, and its numbers follow the
statistics: ordinary least squares is linear in the torques, so the same draws at twice
the noise give twice the error and twice the standard deviations (to the bias the filter
leaves, below 1 %); the first 10 s of the 20 s excitation is one whole period of it, so
half the record gives standard deviations sqrt(2) times larger (within 15 %: on the 166
rows per joint of 10 s the residual's sigma_j scatters by 5.5 % and its correlation time,
over 3 lags, by sqrt(4 L / 3 n) = 16 %, half that in the deviations)."""
from __future__ import annotations

import json

import numpy as np
import pytest

import rtmanip
from conftest import CONFIG, require_module


def write_csv(path, columns: dict) -> None:
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def test_identify_gives_the_command_lines_numbers(cli, tmp_path):
    scenario = str(CONFIG / "serial_arm/panda_excitation.yaml")
    code, _, err = cli("excite", scenario, "--out", str(tmp_path / "ex"),
                       "--set", "excitation.max_evaluations=40", "--set", "excitation.starts=5")
    assert code == 0, err
    designed = tmp_path / "ex" / "panda_excitation_excitation.yaml"
    res = rtmanip.load(str(designed), set={"duration_s": 10.0}).run()  # one period
    record = tmp_path / "record.csv"
    write_csv(record, res.timeseries)

    df = rtmanip.identify(scenario, record, held=True)
    code, out, err = cli("identify", scenario, "--data", str(record), "--held", "--json")
    assert code == 0, err
    j = json.loads(out)
    assert list(df.index) == [p["name"] for p in j["parameters"]]
    assert len(df) == j["base_parameters"] == 62
    for col in ("model", "estimate", "std_dev"):
        np.testing.assert_allclose(df[col].to_numpy(), [p[col] for p in j["parameters"]],
                                   rtol=1e-14, atol=0)
    assert df.attrs["samples"] == 10001 and df.attrs["torque_held"] is True
    assert df.attrs["condition"] == pytest.approx(j["condition"], rel=1e-14)

    err = np.linalg.norm(df["estimate"] - df["model"]) / np.linalg.norm(df["model"])
    assert err < 2.0 * df.attrs["condition"] * (6.2e-6 + 1.6e-6)

    # consistent=True: the command line's --consistent numbers, 91 standard parameters behind.
    dc = rtmanip.identify(scenario, record, held=True, consistent=True)
    code, out, err = cli("identify", scenario, "--data", str(record), "--held", "--consistent",
                         "--json")
    assert code == 0, err
    j = json.loads(out)
    np.testing.assert_allclose(dc["consistent"].to_numpy(),
                               [p["consistent"] for p in j["parameters"]], rtol=1e-14, atol=0)
    c = dc.attrs["consistent"]
    assert len(c["standard_parameters"]) == 91
    assert min(c["least_eigenvalue"]) >= -1e-12
    # The identified URDF's text, the command line's (which --out writes as identified.urdf).
    assert c["urdf_note"] == "" and c["urdf"] == j["consistent"]["urdf"]
    assert c["urdf"].startswith("<?xml") and "<robot name=" in c["urdf"]


def test_a_record_without_a_joints_column_is_refused(tmp_path):
    scenario = str(CONFIG / "serial_arm/panda_excitation.yaml")
    cols = {"t_s": np.arange(100) * 1e-3}
    for j in range(1, 8):
        cols[f"panda_joint{j}_rad"] = np.zeros(100)
    for j in range(1, 7):  # joint 7's torque is missing
        cols[f"panda_joint{j}_tau_Nm"] = np.zeros(100)
    write_csv(tmp_path / "r.csv", cols)
    with pytest.raises(rtmanip.ScenarioError, match="r.csv:1: panda_joint7_tau_Nm: no such column"):
        rtmanip.identify(scenario, tmp_path / "r.csv")


def test_identify_without_a_record_simulates_the_scenario(cli):
    scenario = str(CONFIG / "serial_arm/panda_identification.yaml")
    code, out, err = cli("identify", scenario, "--json")
    assert code == 0, err
    want = json.loads(out)
    df = rtmanip.identify(scenario)
    assert len(df) == 62
    assert df.attrs["data"] == "simulated"
    assert df.attrs["model"] == want["model"]
    assert df["estimate"].tolist() == [p["estimate"] for p in want["parameters"]]
    assert np.array_equal(df["error"].to_numpy(), (df["estimate"] - df["model"]).to_numpy())
    v = df.attrs["validation"]
    assert v["torque_rms"] == want["validation"]["torque_rms"] and v["data"] == "simulated"
    with pytest.raises(rtmanip.ScenarioError, match="has no identify: block"):
        rtmanip.identify(str(CONFIG / "serial_arm/panda_excitation.yaml"))


def test_a_noise_study_on_dask():
    distributed = require_module("distributed")
    pd = require_module("pandas")
    sc = rtmanip.load(str(CONFIG / "serial_arm/panda_identification.yaml"),
                      set={"identify.noise.position_rad": 0.0, "identify.noise.position_step_rad": 0.0})
    samples = rtmanip.grid({"identify.noise.torque_n_m": [0.5, 1.0], "duration_s": [10.0, 20.0]})
    serial = rtmanip.sweep(sc, samples, command="identify", weighted=False, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        on_dask = rtmanip.sweep(sc, samples, command="identify", client=client, weighted=False,
                                progress=False)
    pd.testing.assert_frame_equal(serial.drop(columns="seconds"), on_dask.drop(columns="seconds"),
                                  check_exact=True)
    assert serial["error"].isna().all()
    row = {(r["identify.noise.torque_n_m"], r["duration_s"]): r for _, r in serial.iterrows()}
    for T in (10.0, 20.0):
        assert row[1.0, T]["error_norm"] == pytest.approx(2 * row[0.5, T]["error_norm"], rel=0.01)
        assert row[1.0, T]["std_dev_norm"] == pytest.approx(2 * row[0.5, T]["std_dev_norm"], rel=0.01)
    for s in (0.5, 1.0):
        ratio = row[s, 10.0]["std_dev_norm"] / row[s, 20.0]["std_dev_norm"]
        assert ratio == pytest.approx(np.sqrt(2.0), rel=0.15)
        assert row[s, 20.0]["within_3_sigma"] >= 0.95
    assert {f"validation_rms.{j}" for j in range(7)} <= set(serial.columns)
