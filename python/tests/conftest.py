"""Shared by the pytest suite. Under ctest (python_pytest) RTMANIP_CLI names the build
tree's rtmanip, RTMANIP_SOURCE_DIR the repository and RTMANIP_PYTEST_UNDER_CTEST is 1:
there every test must run, and one that lacks what it needs (the CLI, dask.distributed)
fails saying what is missing. Run by hand (e.g. after `pip install ./python`, with no CLI),
the tests that compare with the command line are skipped, saying so; a missing
dask.distributed (`pip install ./python[test]`) fails there too."""
from __future__ import annotations

import importlib
import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("RTMANIP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CONFIG = SOURCE / "config"
CLI = os.environ.get("RTMANIP_CLI")
UNDER_CTEST = os.environ.get("RTMANIP_PYTEST_UNDER_CTEST") == "1"


def require_module(name: str):
    """The module, or a failure naming it (never a skip: the suite's own dependency)."""
    try:
        return importlib.import_module(name)
    except ImportError as e:
        pytest.fail(f"{name} is not importable ({e}): install the test dependencies "
                    f"(pip install './python[test]'; scripts/deps.sh puts them in .venv)", pytrace=False)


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


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under ctest no test is skipped: a skip, whatever raised it, is reported as a failure."""
    outcome = yield
    report = outcome.get_result()
    if UNDER_CTEST and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped under ctest, where every test must run: {reason}"


@pytest.fixture
def cli(tmp_path) -> Cli:
    if not CLI:
        if UNDER_CTEST:
            pytest.fail("RTMANIP_CLI is not set under ctest: python/CMakeLists.txt must pass the CLI's path",
                        pytrace=False)
        pytest.skip("RTMANIP_CLI is not set: this test compares with the rtmanip command line and is skipped "
                    "(set RTMANIP_CLI=<build>/apps/rtmanip to run it; ctest's python_pytest always does)")
    if not os.access(CLI, os.X_OK):
        pytest.fail(f"RTMANIP_CLI={CLI} is not an executable", pytrace=False)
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
