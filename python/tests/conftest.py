"""Shared by the pytest suite. Under ctest (python_pytest) RTMANIP_CLI names the build
tree's rtmanip and RTMANIP_SOURCE_DIR the repository; tests that compare with the command
line are skipped, saying so, where there is no CLI (e.g. after `pip install ./python`)."""
from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("RTMANIP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CONFIG = SOURCE / "config"
CLI = os.environ.get("RTMANIP_CLI")


class Cli:
    def __init__(self, exe: str, cwd: Path):
        self.exe, self.cwd = exe, cwd

    def __call__(self, *args: str):
        # The CLI links its own sanitizer runtime: the one preloaded into Python stays out.
        env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
        p = subprocess.run([self.exe, *args], cwd=self.cwd, capture_output=True, text=True, timeout=300, env=env)
        return p.returncode, p.stdout, p.stderr

    def run_json(self, *args: str) -> dict:
        code, out, err = self("run", *args, "--json", "--out", str(self.cwd / "out"))
        assert code == 0, err
        return json.loads(out)


@pytest.fixture
def cli(tmp_path) -> Cli:
    if not CLI:
        pytest.skip("RTMANIP_CLI is not set: no command line to compare with")
    return Cli(CLI, tmp_path)


PENDULUM = """\
name: py_pendulum
sample_time_s: 0.001
duration_s: 0.3
integrator: rk4
model: {type: pendulum, mass: 1.0, length: 0.5, damping: 0.05}
reference: {type: step, from: [0.0], to: [0.8], at_s: 0.05}
controller: {type: pid, kp: 40.0, ki: 5.0, kd: 3.0, u_max: 6.0}
"""


@pytest.fixture
def pendulum_file(tmp_path) -> Path:
    p = tmp_path / "p.yaml"
    p.write_text(PENDULUM)
    return p
