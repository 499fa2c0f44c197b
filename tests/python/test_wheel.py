"""The wheel as a user without Rust gets it: a fresh venv, `pip install` of the built wheel (its
only dependency, numpy, from the index), no cargo or rustc on PATH, and a smoke test of the
library and of the `samplekit` command the wheel installs."""

import glob
import os
import pathlib
import shutil
import subprocess
import sys
import textwrap

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _wheel(tmp_path) -> str:
    """The wheel the test command built (SAMPLEKIT_WHEEL), or one built here."""
    wheel = os.environ.get("SAMPLEKIT_WHEEL")
    if wheel:
        return wheel
    out = tmp_path / "wheel"
    subprocess.run([sys.executable, "-m", "maturin", "build", "--profile", "quick", "--out", str(out)],
                   cwd=ROOT, check=True)
    return glob.glob(str(out / "samplekit-*.whl"))[0]


SMOKE = textwrap.dedent("""
    import numpy as np
    import samplekit
    from samplekit import metrics

    # unscrambled Sobol': the first four points of dimensions 1-2
    x = samplekit.generate("sobol", 4, 2, scramble="none")
    assert x.tolist() == [[0.0, 0.0], [0.5, 0.5], [0.25, 0.75], [0.75, 0.25]], x
    # a metric with a closed form: D* of {(2i-1)/(2n)} is 1/(2n)
    r = metrics.star_discrepancy(np.array([[0.125], [0.375], [0.625], [0.875]]))
    assert abs(float(r) - 0.125) < 1e-15, r
    # a render and its exact reference
    img = samplekit.render("zoneplate", sampler="zsobol", spp=4, size=(32, 32), seed=1)
    ref = samplekit.reference("zoneplate", (32, 32))
    assert img.shape == (32, 32) and np.isfinite(img).all()
    assert samplekit.compare(img, ref)["psnr"] > 10
    print("smoke ok", samplekit.__version__)
""")


def test_the_wheel_installs_and_runs_without_rust(tmp_path):
    wheel = _wheel(tmp_path)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    bindir = venv / "bin"
    # PATH without any directory that holds cargo or rustc
    dirs = [d for d in os.environ.get("PATH", "").split(os.pathsep)
            if d and not (os.path.exists(os.path.join(d, "cargo")) or os.path.exists(os.path.join(d, "rustc")))]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("CARGO", "RUSTUP", "SAMPLEKIT_", "VIRTUAL_ENV", "PYTHON"))}
    env["PATH"] = os.pathsep.join([str(bindir), *dirs])
    assert shutil.which("cargo", path=env["PATH"]) is None and shutil.which("rustc", path=env["PATH"]) is None
    pip = subprocess.run([str(bindir / "python"), "-m", "pip", "install", "--quiet", wheel],
                         env=env, capture_output=True, text=True)
    assert pip.returncode == 0, pip.stderr
    run = lambda *args: subprocess.run(list(args), env=env, capture_output=True, text=True, cwd=tmp_path)
    smoke = run(str(bindir / "python"), "-c", SMOKE)
    assert smoke.returncode == 0, smoke.stderr
    assert smoke.stdout.startswith("smoke ok")
    # the command the wheel installs is the CLI
    exe = shutil.which("samplekit", path=env["PATH"])
    assert exe == str(bindir / "samplekit")
    version = run("samplekit", "--version")
    assert version.returncode == 0 and version.stdout.strip() == "samplekit " + smoke.stdout.split()[-1]
    gen = run("samplekit", "generate", "sobol", "-n", "4", "-d", "2", "--scramble", "none")
    assert gen.returncode == 0, gen.stderr
    assert gen.stdout.split() == ["0.0,0.0", "0.5,0.5", "0.25,0.75", "0.75,0.25"]
    rendered = run("samplekit", "render", "--size", "32x32", "--spp", "4", "-o", "r.png")
    assert rendered.returncode == 0, rendered.stderr
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # errors as the binary gives them: one line, exit 2
    bad = run("samplekit", "generate", "sobol", "-n", "4", "-d", "0")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "d = 0" in bad.stderr, bad.stderr
