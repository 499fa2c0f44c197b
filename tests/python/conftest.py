import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "timing: asserts a bound in seconds (run alone by scripts/test.sh, after the parallel run)")


@pytest.fixture(scope="session")
def cli():
    """Path of the CLI binary (built by the test command, in its `quick` profile, before pytest
    runs; built here when missing)."""
    path = os.environ.get("SAMPLEKIT_CLI") or str(ROOT / "target" / "quick" / "samplekit")
    if not os.path.exists(path):
        subprocess.run(["cargo", "build", "--profile", "quick", "-p", "samplekit-cli"], cwd=ROOT, check=True)
    return path


@pytest.fixture(scope="session")
def c_lib():
    """Path of the C ABI's static library (built by the test command with the CLI; built here
    when missing)."""
    path = os.environ.get("SAMPLEKIT_C_LIB") or str(ROOT / "target" / "quick" / "libsamplekit_c.a")
    if not os.path.exists(path):
        subprocess.run(["cargo", "build", "--profile", "quick", "--lib"], cwd=ROOT, check=True)
    return path


@pytest.fixture(scope="session")
def report(cli, tmp_path_factory):
    """A `samplekit demo` report on built-in defaults (one per test session)."""
    out = tmp_path_factory.mktemp("report")
    r = subprocess.run([cli, "demo", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out
