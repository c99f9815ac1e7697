"""The arm drawn moving (rtmanip.animate, Result.animate, scripts/animate.py):
  - a GIF of a run has one frame per 1/fps of simulated time (times speed), from t = 0 to the
    run's end, and Pillow reads that many frames back;
  - the figure's tip is where the run's own task columns put the tool (the C++ task report's
    forward kinematics of the same joint angles), so the stick figure is the arm's;
  - in a frame, the tip's projected pixel carries the arm's ink (the figure is drawn where
    matplotlib's projection says), and the contact force arrow is drawn while pressing;
  - PNG frames and the script do the same; a model without a task frame is refused."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import rtmanip
from conftest import CONFIG, SOURCE, require_module
from rtmanip._animate import frame_rows


def arm_ink_near(rgb: np.ndarray, px: tuple[float, float], radius: int = 3) -> bool:
    """Whether a pixel within `radius` of px is the arm's blue (tab:blue, 31 119 180)."""
    c, r = int(round(px[0])), int(round(px[1]))
    patch = rgb[max(r - radius, 0): r + radius + 1, max(c - radius, 0): c + radius + 1].astype(int)
    return bool(((patch[..., 2] - patch[..., 0] > 80) & (patch[..., 2] > 120)).any())


def test_a_gif_has_its_frames_and_the_tip_where_the_run_put_the_tool(tmp_path):
    require_module("matplotlib")
    from PIL import Image

    sc = rtmanip.load(str(CONFIG / "serial_arm/panda_square_resolved_rate.yaml"),
                      set={"duration_s": 2.0})
    res = sc.run()
    info = res.animate(tmp_path / "square.gif", fps=5, speed=0.5)
    # 2 s at 0.5 simulated seconds per second and 5 frames a second: a frame each 0.1 s.
    assert info["frames"] == 21
    np.testing.assert_allclose(info["times_s"], np.arange(21) * 0.1, atol=1e-9)
    with Image.open(tmp_path / "square.gif") as im:
        assert im.n_frames == 21
        rows = frame_rows(res.timeseries["t_s"], 5, 0.5)
        want = np.column_stack([res.timeseries[f"task_{a}_m"][rows] for a in "xyz"])
        np.testing.assert_allclose(info["tip_xyz_m"], want, atol=1e-12)
        for k in (0, 10, 20):
            im.seek(k)
            rgb = np.asarray(im.convert("RGB"))
            assert arm_ink_near(rgb, info["tip_px"][k]), k
        # Somewhere far from the arm there is none: the check can fail.
        assert not arm_ink_near(np.asarray(im.convert("RGB")), (2.0, 2.0))
    assert info["points"][0] == "base" and info["points"][-1] == "tip"
    assert len(info["points"]) == 7 + 2


def test_png_frames_and_the_contact_force_arrow(tmp_path):
    require_module("matplotlib")
    from PIL import Image

    sc = rtmanip.load(str(CONFIG / "serial_arm/panda_press_force.yaml"), set={"duration_s": 3.0})
    res = sc.run(timeseries=True)
    info = rtmanip.animate(sc, res.to_pandas(), tmp_path / "press.png", fps=2)
    assert info["frames"] == 7 and len(info["path"]) == 7
    pressing = np.asarray(Image.open(info["path"][-1]).convert("RGB")).astype(int)
    # The arrow is tab:red (214 39 40): drawn at 3 s, pressing on the table.
    red = (pressing[..., 0] > 170) & (pressing[..., 1] < 90) & (pressing[..., 2] < 90)
    assert red.sum() > 20
    first = np.asarray(Image.open(info["path"][0]).convert("RGB")).astype(int)
    assert ((first[..., 0] > 170) & (first[..., 1] < 90) & (first[..., 2] < 90)).sum() == 0


def test_the_script_and_a_model_without_a_task_frame(tmp_path):
    require_module("matplotlib")
    from PIL import Image

    res = rtmanip.load(str(CONFIG / "serial_arm/panda_square_resolved_rate.yaml"),
                       set={"duration_s": 0.5}).run()
    csv = tmp_path / "run.csv"
    cols = list(res.timeseries)
    np.savetxt(csv, np.column_stack([res.timeseries[c] for c in cols]), delimiter=",",
               header=",".join(cols), comments="", fmt="%.17g")
    p = subprocess.run([sys.executable, str(SOURCE / "scripts/animate.py"), str(csv), "--scenario",
                        str(CONFIG / "serial_arm/panda_square_resolved_rate.yaml"),
                        "--set", "duration_s=0.5", "-o", str(tmp_path / "s.gif"), "--fps", "10"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    with Image.open(tmp_path / "s.gif") as im:
        assert im.n_frames == 6
    pendulum = rtmanip.load(str(CONFIG / "pendulum/pd_step.yaml"))
    with pytest.raises(rtmanip.ScenarioError, match="needs an arm with a task frame"):
        pendulum.run().animate(tmp_path / "p.gif")
