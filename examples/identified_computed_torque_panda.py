"""The Panda identified, then controlled with what was identified (docs/identification.md,
"The Panda study"). The "true" arm is config/serial_arm/panda.urdf with every link's mass,
centre of mass and tensor scaled by a factor drawn in [0.7, 1.3] and viscous and Coulomb
friction added on every joint; computed torque knows only the URDF as published.

1. The excitation of config/serial_arm/panda_identification.yaml (20 s) is tracked on the
   true arm by computed torque on the published model (controller.model), and the
   run's q and tau are measured as that scenario's identify: block says (a 19-bit
   encoder's step and 2e-6 rad of noise on q, 0.1 N m on tau, q' not recorded).
2. `rtmanip identify --consistent` on that record, the published model the prior, gives
   the identified arm as a URDF (identified.urdf).
3. Computed torque (K_p = 400, K_d = 40) tracks the scenario's validation trajectory (10 s,
   another Fourier series, not used for fitting) on the true arm three times: with the
   published model, the identified one, and the truth itself.

Writes docs/img/panda_identified_tracking.png and prints the tables of the page.

    python examples/identified_computed_torque_panda.py [--out PNG] [--work DIR] [--seed S]
"""
from __future__ import annotations

import argparse
import json
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import yaml

import rtmanip

ROOT = Path(__file__).resolve().parents[1]
PUBLISHED = ROOT / "config/serial_arm/panda.urdf"
SCENARIO = ROOT / "config/serial_arm/panda_identification.yaml"
JOINTS = [f"panda_joint{j}" for j in range(1, 8)]


def true_panda(path: Path, seed: int) -> None:
    """The published Panda with its inertias off by up to 30 % and friction added."""
    rng = np.random.default_rng(seed)
    tree = ET.parse(PUBLISHED)
    for link in tree.getroot().iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        mass.set("value", repr(float(mass.get("value")) * rng.uniform(0.7, 1.3)))
        origin = inertial.find("origin")
        xyz = np.array(origin.get("xyz").split(), float) * rng.uniform(0.7, 1.3, 3)
        origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
        tensor = inertial.find("inertia")
        scale = rng.uniform(0.7, 1.3)  # the whole tensor: it stays a tensor of a body
        for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            tensor.set(k, repr(float(tensor.get(k)) * scale))
    for joint in tree.getroot().iter("joint"):
        if joint.get("type") == "fixed":
            continue
        dynamics = joint.find("dynamics")
        if dynamics is None:
            dynamics = ET.SubElement(joint, "dynamics")
        dynamics.set("damping", repr(rng.uniform(0.1, 0.6)))  # N m s/rad
        dynamics.set("friction", repr(rng.uniform(0.1, 0.6)))  # N m
    tree.write(path)


def measured(run: rtmanip.Result, noise: dict, seed: int, path: Path) -> None:
    """The run's t, q and tau as the identify: block measures them, as a CSV."""
    rng = np.random.default_rng(seed)
    ts = run.timeseries
    cols = {"t_s": ts["t_s"]}
    step = noise["position_step_rad"]
    for j in JOINTS:
        q = ts[f"{j}_rad"] + rng.normal(0.0, noise["position_rad"], ts["t_s"].size)
        cols[f"{j}_rad"] = np.round(q / step) * step
    for j in JOINTS:
        cols[f"{j}_tau_Nm"] = ts[f"{j}_tau_Nm"] + rng.normal(0.0, noise["torque_n_m"], ts["t_s"].size)
    import pandas as pd
    pd.DataFrame(cols).to_csv(path, index=False, float_format="%.17g")


def tracking(run: rtmanip.Result) -> np.ndarray:
    """Per joint tracking error q_ref - q over the run (rad), rows in time."""
    ts = run.timeseries
    return np.column_stack([ts[f"{j}_ref_rad"] - ts[f"{j}_rad"] for j in JOINTS])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs/img/panda_identified_tracking.png"))
    ap.add_argument("--work", default=None, help="directory for the URDFs and the record (default: a temporary one)")
    ap.add_argument("--seed", type=int, default=2019)
    a = ap.parse_args()
    work = Path(a.work or tempfile.mkdtemp(prefix="panda_study_"))
    work.mkdir(parents=True, exist_ok=True)
    doc = yaml.safe_load(SCENARIO.read_text())
    truth = work / "true_panda.urdf"
    true_panda(truth, a.seed)

    # 1. The excitation on the true arm, tracked with the published model, measured.
    excitation = rtmanip.load(SCENARIO, set={"model.urdf": str(truth), "controller.model.urdf": str(PUBLISHED)})
    record = work / "excitation_record.csv"
    measured(excitation.run(), doc["identify"]["noise"], a.seed + 1, record)

    # 2. Identified, the published model the prior; the same record against the truth
    #    gives the true base parameters (its model column: K pi of the true arm).
    identified = rtmanip.identify(SCENARIO, data=record, held=True, consistent=True)
    against_truth = rtmanip.identify(SCENARIO, data=record, held=True, set={"model.urdf": str(truth)})
    assert np.array_equal(identified["estimate"].to_numpy(), against_truth["estimate"].to_numpy())
    urdf = identified.attrs["consistent"]["urdf"]
    if urdf is None:
        raise SystemExit("no identified URDF: " + identified.attrs["consistent"]["urdf_note"])
    identified_urdf = work / "identified.urdf"
    identified_urdf.write_text(urdf)
    # The armature, which URDF has no element for (the file's comment gives it too).
    armature = [p["consistent"] for p in identified.attrs["consistent"]["standard_parameters"]
                if p["name"].startswith("armature")]
    assert len(armature) == 7
    true_base = against_truth["model"].to_numpy()
    sigma = identified["std_dev"].to_numpy()
    print(f"record: {identified.attrs['samples']} samples, {identified.attrs['samples_used']} rows fitted, "
          f"condition {identified.attrs['condition']:.4g}")
    print("base parameters against the truth (62), in the estimate's standard deviations:")
    print(f"{'':>22} {'rms':>10} {'median':>10} {'within 3':>9}")
    for label, values in (("published URDF", identified["model"].to_numpy()),
                          ("estimate", identified["estimate"].to_numpy()),
                          ("consistent", identified["consistent"].to_numpy())):
        z = np.abs(values - true_base) / sigma
        print(f"{label:>22} {np.sqrt(np.mean(z ** 2)):10.4g} {np.median(z):10.4g} {np.mean(z <= 3):9.0%}")

    # 3. Computed torque along the validation trajectory on the true arm.
    validation = {"model.urdf": str(truth), "duration_s": float(doc["identify"]["validation"]["duration_s"]),
                  "reference": json.dumps(doc["identify"]["validation"]["reference"]),
                  "name": "panda_validation"}
    models = {"published URDF": {"controller.model.urdf": str(PUBLISHED)},
              "identified": {"controller.model.urdf": str(identified_urdf), "controller.model.armature": armature},
              "identified, armature left out": {"controller.model.urdf": str(identified_urdf)},
              "truth": {"controller.model.urdf": str(truth)}}
    errors, runs = {}, {}
    for label, model in models.items():
        runs[label] = rtmanip.load(SCENARIO, set={**validation, **model}).run()
        errors[label] = tracking(runs[label])
    print("validation run (10 s): computed torque's tracking error on the true arm, mrad")
    print(f"{'max':>30} " + " ".join(f"{'joint ' + str(j + 1):>8}" for j in range(7)) + f" {'rms all':>8}")
    for label, e in errors.items():
        print(f"{label:>30} " + " ".join(f"{1e3 * v:8.3f}" for v in np.abs(e).max(axis=0))
              + f" {1e3 * np.sqrt(np.mean(e ** 2)):8.3f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    t = runs["truth"].timeseries["t_s"]
    for (label, e), style in zip(errors.items(), ["-", "-", "--", ":"]):
        axes[0].semilogy(t, 1e3 * np.linalg.norm(e, axis=1) + 1e-9, style, label=label)
    axes[0].set_ylim(bottom=1e-3)
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("|q_ref - q| (mrad)")
    axes[0].set_title("computed torque on the true arm, validation trajectory")
    axes[0].legend()
    axes[0].grid(True, alpha=0.3, which="both")
    width = 0.2
    x = np.arange(7)
    for k, (label, e) in enumerate(errors.items()):
        axes[1].bar(x + (k - 1.5) * width, 1e3 * np.abs(e).max(axis=0), width, label=label)
    axes[1].set_yscale("log")
    axes[1].set_xticks(x, [str(j + 1) for j in range(7)])
    axes[1].set_xlabel("joint")
    axes[1].set_ylabel("max |q_ref - q| (mrad)")
    axes[1].set_title("largest error per joint")
    axes[1].grid(True, alpha=0.3, axis="y", which="both")
    fig.suptitle("Panda with inertias off by up to 30 % and joint friction: the published model against the identified one")
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out} (work files in {work})")


if __name__ == "__main__":
    main()
