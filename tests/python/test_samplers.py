"""samplekit.render_samples, samplers(), blue_noise_texture: shapes, ranges, determinism
against the CLI, nets per pixel, errors."""

import subprocess
import warnings

import numpy as np
import pytest

import samplekit as sk

NAMES = [s["name"] for s in sk.samplers()]


def test_every_sampler_listed_with_its_kind():
    assert set(NAMES) == {"independent", "stratified", "lhs", "halton", "sobol", "padded-sobol", "zsobol", "pmj02bn"}
    kinds = {s["name"]: s["kind"] for s in sk.samplers()}
    assert kinds["halton"] == kinds["sobol"] == kinds["zsobol"] == "global"
    assert kinds["independent"] == "pixel"


@pytest.mark.parametrize("name", NAMES)
def test_shape_range_and_determinism(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = sk.render_samples(name, (13, 7), 8, 5, seed=4)
        b = sk.render_samples(name, resolution=(13, 7), spp=8, dims=5, seed=4)
    assert a.shape == (7, 13, 8, 5) and a.dtype == np.float32
    assert a.min() >= 0 and a.max() < 1
    assert np.array_equal(a, b)
    c = sk.render_samples(name, (13, 7), 8, 5, seed=5)
    assert not np.array_equal(a, c)


def test_power_of_two_spp_is_rounded_up_with_a_warning():
    with pytest.warns(UserWarning, match="rounded up to 8"):
        a = sk.render_samples("zsobol", (4, 4), 5, 2)
    assert a.shape == (4, 4, 8, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sk.render_samples("halton", (4, 4), 5, 2).shape == (4, 4, 5, 2)


def is_net(p):
    n = len(p)
    m = n.bit_length() - 1
    for a in range(m + 1):
        cx = np.floor(p[:, 0] * 2**a).astype(int)
        cy = np.floor(p[:, 1] * 2 ** (m - a)).astype(int)
        if len(set(zip(cx, cy))) != n:
            return False
    return True


@pytest.mark.parametrize("name", ["padded-sobol", "zsobol", "pmj02bn", "sobol"])
def test_pixel_samples_are_nets(name):
    a = sk.render_samples(name, (8, 8), 16, 6, seed=2)
    pairs = [0] if name == "sobol" else [0, 2, 4]
    for y in range(8):
        for x in range(8):
            for k in pairs:
                assert is_net(a[y, x, :, k:k + 2].astype(np.float64)), (name, x, y, k)


def test_halton_pixel_offsets_equal_scipys_halton_points():
    # resolution 8x9: scales 2^3 and 3^2, stride 72; the 4 samples of pixel (x, y) are the
    # global indices h < 288 with floor(8·Φ2(h)) = x, floor(9·Φ3(h)) = y, at offsets
    # frac(8·Φ2(h)), frac(9·Φ3(h)): compare with scipy's unscrambled Halton points
    from scipy.stats import qmc as sq
    a = sk.render_samples("halton", (8, 9), 4, 2, scramble="none")
    h = sq.Halton(2, scramble=False).random(288)
    # (Φ3 values k/3^m are not binary fractions: 9·Φ3 can land a rounding below an integer)
    px, py = np.floor(h[:, 0] * 8 + 1e-9).astype(int), np.floor(h[:, 1] * 9 + 1e-9).astype(int)
    for y in range(9):
        for x in range(8):
            sel = (px == x) & (py == y)
            assert sel.sum() == 4
            ref = np.stack([h[sel, 0] * 8 - x, h[sel, 1] * 9 - y], -1)
            ours = a[y, x].astype(np.float64)
            # the same 4 points (as sets: ordered by x offset)
            assert np.allclose(ours[np.argsort(ours[:, 0])], ref[np.argsort(ref[:, 0])], atol=2e-7), (x, y)


def test_cli_writes_the_same_samples(cli, tmp_path):
    out = tmp_path / "s.npy"
    subprocess.run([cli, "samples", "zsobol", "--resolution", "16x8", "--spp", "4", "--dims", "6", "--seed", "3",
                    "-o", str(out)], check=True)
    assert np.array_equal(np.load(out), sk.render_samples("zsobol", (16, 8), 4, 6, seed=3))
    png = tmp_path / "s.png"
    subprocess.run([cli, "samples", "halton", "--plot", str(png), "--pixel", "3,2"], check=True)
    assert png.stat().st_size > 1000
    r = subprocess.run([cli, "samples", "sobol", "--resolution", "70000x4"], capture_output=True, text=True)
    assert r.returncode == 2 and "width = 70000" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = subprocess.run([cli, "samples", "sobol", "--pixel", "64,0"], capture_output=True, text=True)
    assert r.returncode == 2 and "pixel" in r.stderr


def test_bad_input():
    with pytest.raises(ValueError, match="did you mean 'zsobol'"):
        sk.render_samples("zsobl", (4, 4), 4, 2)
    with pytest.raises(ValueError, match="width = 0"):
        sk.render_samples("sobol", (0, 4), 4, 2)
    with pytest.raises(ValueError, match="height = 70000"):
        sk.render_samples("sobol", (4, 70000), 4, 2)
    with pytest.raises(ValueError, match="spp = 0"):
        sk.render_samples("sobol", (4, 4), 0, 2)
    with pytest.raises(TypeError, match="resolution"):
        sk.render_samples("sobol", 4, 4, 2)
    with pytest.raises(ValueError, match="memory limit"):
        sk.render_samples("independent", (1024, 1024), 64, 8, memory_limit=1000)
    with pytest.raises(ValueError, match="scramble"):
        sk.render_samples("halton", (4, 4), 4, 2, scramble="lms")
    with pytest.raises(ValueError, match="pmj02bn"):
        sk.render_samples("pmj02bn", (1, 1), 2**17, 2)


def test_blue_noise_texture():
    t = sk.blue_noise_texture(32, seed=1)
    assert t.shape == (32, 32)
    assert np.array_equal(np.sort((t * 1024).astype(int).ravel()), np.arange(1024))
    # little power near the origin, unlike white noise (~π/64 of the power below Nyquist/4)
    f = np.abs(np.fft.fft2(t - t.mean())) ** 2
    k = np.fft.fftfreq(32) * 32
    r = np.hypot(k[:, None], k[None, :])
    assert f[(r > 0) & (r < 4)].sum() / f.sum() < 0.01
    with pytest.raises(ValueError, match="size"):
        sk.blue_noise_texture(3)
