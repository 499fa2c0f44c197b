"""Reconstruction from Python: Filter, render (scenes and callables), reference, resample
(against Pillow), and the CLI's render/resample agreeing with Python bit for bit."""

import subprocess
import warnings

import numpy as np
import pytest

import samplekit as sk

Image = pytest.importorskip("PIL.Image")  # Pillow is installed by scripts/test.sh

FILTERS = [f["name"] for f in sk.filters()]


def test_listings():
    assert set(FILTERS) == {"box", "triangle", "gaussian", "mitchell", "catmull-rom", "lanczos", "sinc"}
    assert {s["name"] for s in sk.scenes()} == {"zoneplate", "checkerboard", "siemens", "disk", "edge", "cornell"}


@pytest.mark.parametrize("name", FILTERS)
def test_filter_integral_matches_quadrature(name):
    f = sk.Filter(name)
    r = f.radius
    # composite midpoint rule on a fine grid (independent of the core's Gauss-Legendre)
    x = np.linspace(-r, r, 400_001)
    mid = 0.5 * (x[1:] + x[:-1])
    q = float(np.sum(f.evaluate_1d(mid)) * (x[1] - x[0]))
    assert abs(q - f.integral_1d) < 1e-6 * max(1, abs(q))
    assert f.integral == pytest.approx(f.integral_1d ** 2, rel=1e-15)
    assert np.allclose(f.evaluate([0.1, 0.3], 0.2), f.evaluate_1d([0.1, 0.3]) * f.evaluate_1d(0.2))


@pytest.mark.parametrize("name", FILTERS)
def test_filter_sampling_unbiased(name):
    f = sk.Filter(name)
    u = np.random.default_rng(1).random((200_000, 2))
    off, w = f.sample(u)
    assert off.shape == (200_000, 2) and w.shape == (200_000,)
    assert np.all(np.abs(off) <= f.radius)
    se = w.std() / np.sqrt(len(w))
    assert abs(w.mean() - f.integral) <= 5 * se + 1e-9


def test_filter_errors_and_warnings():
    with pytest.raises(ValueError, match="did you mean 'lanczos'"):
        sk.Filter("lanczoz")
    with pytest.raises(ValueError, match="radius = -1"):
        sk.Filter("box", radius=-1)
    with pytest.raises(ValueError, match="radius = NaN|radius = nan"):
        sk.Filter("gaussian", radius=float("nan"))
    with pytest.raises(ValueError, match="unknown option"):
        sk.Filter("box", sigma=1)
    with pytest.warns(UserWarning, match="outside the usual range"):
        sk.Filter("mitchell", b=1.5)
    with pytest.raises(ValueError, match="out of range"):
        sk.Filter("box").sample([[0.5, 1.0]])


def test_render_shapes_determinism_and_callable():
    img = sk.render("zoneplate", size=(40, 30), spp=8, seed=2)
    assert img.shape == (30, 40) and img.dtype == np.float32
    assert np.array_equal(img, sk.render("zoneplate", size=(40, 30), spp=8, seed=2))
    assert not np.array_equal(img, sk.render("zoneplate", size=(40, 30), spp=8, seed=3))
    # the same scene as a numpy callable gives the same image (phase k r^2, k = pi f / (min(w,h)/2))
    k = np.pi * 1.0 / 15.0
    f = lambda x, y: 0.5 + 0.5 * np.cos(k * ((x - 20) ** 2 + (y - 15) ** 2))  # noqa: E731
    assert np.allclose(sk.render(f, size=(40, 30), spp=8, seed=2), img, atol=1e-6)
    # multi-channel callables
    rgb = sk.render(lambda x, y: np.stack([x / 40, y / 30, np.ones_like(x)], axis=1), size=(8, 6), spp=4,
                    filter="box", sampler="stratified")
    assert rgb.shape == (6, 8, 3)
    assert np.allclose(rgb[:, :, 2], 1, atol=1e-6)
    # box filter, radius 1/2: the mean of x/40 over pixel i is (i + 1/2)/40 up to the sampling error
    assert np.allclose(rgb[0, :, 0], (np.arange(8) + 0.5) / 40, atol=0.02)


def test_render_modes_converge_to_the_exact_reference():
    size = (32, 24)
    ref, kind = sk.reference("zoneplate", size, filter="gaussian", return_kind=True)
    assert kind == "exact"
    errs = {}
    for mode in ("splat", "importance"):
        errs[mode] = [sk.compare(sk.render("zoneplate", size=size, spp=spp, filter="gaussian", mode=mode,
                                           sampler="independent", seed=1), ref)["mse"] for spp in (16, 1024)]
    for mode, (a, b) in errs.items():
        assert a / b > 20, (mode, a, b)  # 1/spp: 64 expected


def test_reference_sampled_for_a_callable_and_for_the_star():
    img, kind = sk.reference("siemens", (24, 24), spp=64, return_kind=True)
    assert kind == "sampled" and img.shape == (24, 24)
    img2, kind2 = sk.reference(lambda x, y: np.full_like(x, 0.25), (10, 8), spp=16, return_kind=True)
    assert kind2 == "sampled" and np.allclose(img2, 0.25)


def test_render_errors():
    with pytest.raises(ValueError, match="unknown scene 'zoneplat'"):
        sk.render("zoneplat", size=(8, 8))
    with pytest.raises(ValueError, match="unknown sampler"):
        sk.render(size=(8, 8), sampler="sobel")
    with pytest.raises(ValueError, match="width = 0"):
        sk.render(size=(0, 8))
    with pytest.raises(ValueError, match="filter mode"):
        sk.render(size=(8, 8), mode="gather")
    with pytest.raises(ValueError, match="memory limit"):
        sk.render(lambda x, y: x, size=(512, 512), spp=64, memory_limit=1 << 20)
    with pytest.raises(ValueError, match="expected"):
        sk.render(lambda x, y: x[:3], size=(8, 8), spp=1)
    with pytest.raises(TypeError):
        sk.render(3, size=(8, 8))
    with pytest.warns(UserWarning, match="rounded up"):
        sk.render(size=(8, 8), spp=3, sampler="sobol")


def srgb_encode(x):
    x = np.clip(x, 0, 1)
    return np.round(255 * np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)).astype(np.uint8)


def photo_like(h, w, channels, seed):
    """A smooth random field with sharp edges and fine texture (a stand-in for photographs:
    1/f-like spectrum, objects with edges)."""
    rng = np.random.default_rng(seed)
    out = []
    fy = np.fft.fftfreq(h)[:, None]
    fx = np.fft.rfftfreq(w)[None, :]
    amp = 1 / np.maximum(np.hypot(fx, fy), 1 / max(h, w)) ** 1.2
    for _ in range(channels):
        spec = amp * (rng.normal(size=amp.shape) + 1j * rng.normal(size=amp.shape))
        v = np.fft.irfft2(spec, s=(h, w))
        v = (v - v.min()) / (v.max() - v.min())
        yy, xx = np.mgrid[0:h, 0:w]
        v = np.where((xx - w * 0.4) ** 2 + (yy - h * 0.5) ** 2 < (0.2 * min(h, w)) ** 2, 0.9 * v + 0.1, 0.8 * v)
        out.append(v)
    return srgb_encode(np.stack(out, axis=2))


def synthetic(h, w, channels, seed):
    rng = np.random.default_rng(seed)
    zp = sk.render("zoneplate", size=(w, h), spp=4, scene_options={"frequency": 0.7})
    checks = sk.render("checkerboard", size=(w, h), spp=4, filter="box", scene_options={"frequency": 0.05})
    chans = [zp, checks, rng.random((h, w)).astype(np.float32) * 0.2 + 0.4 * checks]
    return srgb_encode(np.stack(chans[:channels], axis=2))


@pytest.mark.parametrize("make", [photo_like, synthetic])
@pytest.mark.parametrize("shape,size", [((300, 400), (133, 100)), ((256, 256), (64, 64)), ((48, 64), (160, 120)),
                                        ((2160, 3840), (1920, 1080))])
@pytest.mark.parametrize("channels", [1, 3])
def test_lanczos_srgb_matches_pillow(make, shape, size, channels):
    img = make(*shape, channels, seed=7)
    pil = Image.fromarray(img[:, :, 0] if channels == 1 else img)
    theirs = np.asarray(pil.resize(size, Image.LANCZOS)).reshape(size[1], size[0], channels)
    ours = sk.resample(img, size, filter="lanczos", space="srgb", edge="renormalize")
    assert ours.shape == theirs.shape and ours.dtype == np.uint8
    close = np.abs(ours.astype(int) - theirs.astype(int)) <= 1
    assert close.mean() >= 0.99, close.mean()


def test_resample_properties():
    flat = np.full((40, 30, 3), 0.3, np.float32)
    for f in FILTERS:
        assert np.allclose(sk.resample(flat, (13, 17), filter=f), 0.3, atol=1e-6)
    img = np.random.default_rng(0).random((20, 30)).astype(np.float32)
    assert np.allclose(sk.resample(img, (30, 20), filter="lanczos"), img, atol=1e-5)
    assert sk.resample(img, scale=0.5).shape == (10, 15)
    assert sk.resample(img.astype(np.float64), scale=2).dtype == np.float64
    # 8-bit constant stays exactly constant in both spaces
    c8 = np.full((9, 9, 3), 77, np.uint8)
    for space in ("linear", "srgb"):
        assert np.all(sk.resample(c8, (4, 5), space=space) == 77)
    c16 = np.full((9, 9), 40000, np.uint16)
    assert np.all(sk.resample(c16, (4, 5)) == 40000)
    # linear light vs stored values: a black/white stripe pattern averages to mid-grey light,
    # which is code 188 in sRGB, not 128
    stripes = np.zeros((8, 8), np.uint8)
    stripes[:, ::2] = 255
    assert abs(int(sk.resample(stripes, (1, 1), filter="box")[0, 0]) - 188) <= 1
    assert abs(int(sk.resample(stripes, (1, 1), filter="box", space="srgb")[0, 0]) - 128) <= 1


def test_alpha_is_premultiplied():
    # a transparent red pixel next to an opaque blue one: no red may bleed into the result
    img = np.zeros((1, 2, 4), np.float32)
    img[0, 0] = [1, 0, 0, 0]
    img[0, 1] = [0, 0, 1, 1]
    out = sk.resample(img, (1, 1), filter="box")
    assert out[0, 0, 0] == pytest.approx(0, abs=1e-7)
    assert out[0, 0, 2] == pytest.approx(1)
    assert out[0, 0, 3] == pytest.approx(0.5)
    straight = sk.resample(img, (1, 1), filter="box", alpha=False)
    assert straight[0, 0, 0] == pytest.approx(0.5)


def test_resample_errors():
    img = np.zeros((4, 4), np.uint8)
    with pytest.raises(ValueError, match="size .w, h. or a scale"):
        sk.resample(img)
    with pytest.raises(ValueError, match="scale"):
        sk.resample(img, scale=-1)
    with pytest.raises(TypeError, match="uint8, uint16 or float"):
        sk.resample(img.astype(np.int32), (2, 2))
    with pytest.raises(ValueError, match="unknown edge mode"):
        sk.resample(img, (2, 2), edge="mirror")
    with pytest.raises(ValueError, match="unknown space"):
        sk.resample(img, (2, 2), space="lab")
    with pytest.raises(ValueError, match="width = 0"):
        sk.resample(img, (0, 2))
    with pytest.raises(ValueError, match="memory limit of 1073741824"):
        sk.resample(img, (60000, 60000), memory_limit=2**30)


def test_cli_render_is_the_python_render(cli, tmp_path):
    out = tmp_path / "r.png"
    exr = tmp_path / "r.exr"
    r = subprocess.run([cli, "render", "--size", "40x24", "--spp", "8", "--seed", "5", "--filter", "lanczos",
                        "-o", str(out), "--exr", str(exr), "--json", "--reference"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import json
    summary = json.loads(r.stdout)
    assert summary["reference"]["kind"] == "exact" and summary["spp"] == 8 and summary["samples"] > 40 * 24 * 8
    py = sk.render("zoneplate", size=(40, 24), spp=8, seed=5, filter="lanczos")
    png = np.asarray(Image.open(out))
    assert np.array_equal(png, srgb_encode(py))
    ref = sk.reference("zoneplate", (40, 24), filter="lanczos")
    assert summary["reference"]["mse"] == pytest.approx(sk.compare(py, ref)["mse"], rel=1e-6)
    # EXR round trip through the CLI's reader: scale 1 with the box filter is the identity
    back = tmp_path / "back.png"
    subprocess.run([cli, "resample", str(exr), "-o", str(back), "--scale", "1", "--filter", "box"], check=True)
    assert np.array_equal(np.asarray(Image.open(back)), png)


def test_cli_resample_is_the_python_resample(cli, tmp_path):
    img = photo_like(90, 120, 3, seed=3)
    src = tmp_path / "in.png"
    Image.fromarray(img).save(src)
    for space in ("--linear", "--srgb"):
        dst = tmp_path / f"out{space}.png"
        subprocess.run([cli, "resample", str(src), "-o", str(dst), "--size", "50x37", space], check=True)
        ours = sk.resample(img, (50, 37), space=space[2:])
        assert np.array_equal(np.asarray(Image.open(dst)), ours)
    d16 = tmp_path / "o16.png"
    subprocess.run([cli, "resample", str(src), "-o", str(d16), "--scale", "0.5", "--bits", "16"], check=True)
    a16 = np.asarray(Image.open(d16))
    assert a16.shape[:2] == (45, 60)


def test_cli_errors_leave_no_file(cli, tmp_path):
    cases = [
        (["render", "--scene", "nope"], "unknown scene 'nope'"),
        (["render", "--filter", "mitchel"], "did you mean 'mitchell'"),
        (["render", "--filter-opt", "radius=nan"], "radius = NaN"),
        (["render", "--size", "0x4"], "width = 0"),
        (["render", "--filter-mode", "gather"], "unknown filter mode"),
        (["render", "--size", "60000x60000", "--memory-limit", "1M"], "memory limit"),
        (["resample", str(tmp_path / "missing.png"), "-o", str(tmp_path / "x.png"), "--scale", "2"], "cannot read"),
        (["resample", str(tmp_path / "bad.png"), "-o", str(tmp_path / "x.png"), "--scale", "2"], "cannot read"),
        (["resample", str(tmp_path / "bad.png"), "-o", str(tmp_path / "x.jpg"), "--scale", "2"], "unknown image extension"),
    ]
    (tmp_path / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    for args, msg in cases:
        r = subprocess.run([cli, *args, *([] if args[0] != "render" else ["-o", str(tmp_path / "x.png")])],
                           capture_output=True, text=True, cwd=tmp_path)
        assert r.returncode == 2, (args, r.stderr)
        assert msg in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.png"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = subprocess.run([cli, "render", "--size", "8x8", "--filter-opt", "b=2", "-o", str(tmp_path / "w.png")],
                           capture_output=True, text=True)
    assert r.returncode == 0 and "warning" in r.stderr


@pytest.mark.parametrize("f,rate", [(40, 64), (10, 64), (50, 64), (70, 64), (100, 64), (7, 10), (13, 16), (90, 128)])
def test_theory_aliases_where_theory_puts_them(f, rate):
    r = sk.theory("sine", f, rate, filter="sinc")
    alias = abs(f - rate * round(f / rate))
    assert r["expected_alias"] == alias and r["dominant_frequency"] == alias
    assert r["aliased"] == (f > rate / 2)
    if f < rate / 2:
        assert r["rmse"] < 1e-9  # the ideal filter gives the signal back
    else:
        assert r["rmse_bandlimited"] == pytest.approx(np.sqrt(0.5))  # only the alias remains


def test_theory_jitter_spreads_the_alias():
    regular = sk.theory("sine", 40, 64, filter="lanczos")
    jittered = sk.theory("sine", 40, 64, filter="lanczos", jitter=True, seed=3)
    assert regular["alias_power_fraction"] > 0.9 > 0.5 > jittered["alias_power_fraction"]
    assert sk.theory("square", 5, 64, filter="tent")["dominant_frequency"] == 5
    with pytest.raises(ValueError, match="unknown signal"):
        sk.theory("triangle-wave")
    with pytest.raises(ValueError, match="rate = 1"):
        sk.theory(rate=1)
    with pytest.raises(ValueError, match="frequency = -1"):
        sk.theory(frequency=-1)


def test_cli_theory_json_matches_python(cli, tmp_path):
    import json
    r = subprocess.run([cli, "theory", "--json"], capture_output=True, text=True, check=True)
    j = json.loads(r.stdout)
    assert j["dominant_frequency"] == 24.0 and j["frequency"] == 40.0 and j["rate"] == 64
    py = sk.theory()
    assert j["rmse"] == py["rmse"] and j["rmse_bandlimited"] == py["rmse_bandlimited"]
    png = tmp_path / "lab.png"
    subprocess.run([cli, "theory", "--frequency", "10", "--filter", "mitchell", "--jitter", "--plot", str(png)],
                   check=True, capture_output=True)
    assert Image.open(png).size[0] > 100 and (tmp_path / "lab-spectrum.png").exists()
    # the same two charts as the report's, as SVG: titled with the case, both axes labelled
    svg = tmp_path / "lab.svg"
    subprocess.run([cli, "theory", "--frequency", "40", "--plot", str(svg)], check=True, capture_output=True)
    for path, title in [(svg, "sine 40 Hz at R = 64 Hz, sinc: reconstructs to 24 Hz"),
                        (tmp_path / "lab-spectrum.svg", "spectra: sine 40 Hz at R = 64 Hz, sinc")]:
        text = path.read_text()
        assert text.startswith('<svg xmlns="http://www.w3.org/2000/svg"') and f">{title}</text>" in text
        assert ">t (s)</text>" in text or ">frequency (Hz)</text>" in text
    r = subprocess.run([cli, "theory", "--signal", "zoneplate", "--plot", str(tmp_path / "zp.svg")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "its plot must end in .png" in r.stderr and not (tmp_path / "zp.svg").exists()


def test_theory_zone_plate_phantoms_where_theory_puts_them():
    F, R = 64, 64
    r = sk.theory("zoneplate", F, R, filter="sinc")
    assert r["nyquist_radius"] == R / (4 * F) and r["aliased"]
    # Phantom centres c + R k / (2F), k != 0, inside the unit square: here c + k/2 with |k|_inf <= 1.
    expected = {(0.5 + kx / 2, 0.5 + ky / 2) for kx in (-1, 0, 1) for ky in (-1, 0, 1) if (kx, ky) != (0, 0)}
    got = {tuple(c) for c in r["phantom_centres"].tolist()}
    assert got == expected
    # The samples are the zone plate at the lattice, and equal every phantom (with its phase) there.
    j = np.arange(R) / R
    x, y = np.meshgrid(j, j)  # row = y
    zp = np.cos(2 * np.pi * F * ((x - 0.5) ** 2 + (y - 0.5) ** 2))
    np.testing.assert_allclose(r["samples"], zp, atol=1e-12)
    for (cx, cy), phi in zip(r["phantom_centres"], r["phantom_phases"]):
        np.testing.assert_allclose(np.cos(2 * np.pi * F * ((x - cx) ** 2 + (y - cy) ** 2) + phi), zp, atol=1e-6)
    m = r["original"].shape[0]
    g = np.arange(m) / m
    gx, gy = np.meshgrid(g, g)
    np.testing.assert_allclose(r["original"], np.cos(2 * np.pi * F * ((gx - 0.5) ** 2 + (gy - 0.5) ** 2)), atol=1e-12)
    # Coherent alias on the lattice; jitter turns it into noise.
    assert r["phantom_correlation"] > 0.95 and r["rmse_alias_free"] < 0.3 < 0.5 < r["rmse_aliased"]
    jit = sk.theory("zoneplate", F, R, filter="lanczos", jitter=True, seed=1)
    assert abs(jit["phantom_correlation"]) < 0.3
    # Below Nyquist everywhere (local frequency 2F|x - c| <= F sqrt 2 < R/2): the ideal filter nearly gives it back.
    low = sk.theory("zoneplate", 12, 64, filter="sinc")
    assert not low["aliased"] and low["rmse_aliased"] is None and low["rmse"] < 0.05
    with pytest.raises(ValueError, match="rate = 2048"):
        sk.theory("zoneplate", 10, 2048)


def test_cli_theory_zone_plate_matches_python(cli, tmp_path):
    import json
    png = tmp_path / "zp.png"
    r = subprocess.run([cli, "theory", "--signal", "zoneplate", "--frequency", "64", "--rate", "64", "--json",
                        "--plot", str(png)], capture_output=True, text=True, check=True)
    j = json.loads(r.stdout)
    py = sk.theory("zoneplate", 64, 64)
    for key in ("rmse", "rmse_alias_free", "rmse_aliased", "phantom_correlation", "nyquist_radius"):
        assert j[key] == py[key], key
    assert [list(c) for c in py["phantom_centres"].tolist()] == j["phantom_centres"]
    assert Image.open(png).size[0] > 300 and (tmp_path / "zp-spectrum.png").exists()


def test_the_cornell_box_is_the_same_from_the_cli_and_python(cli, tmp_path):
    """`samplekit render --scene cornell --json --reference` reports the RMSE of the image
    Python's `render("cornell")` gives (the same bits: the same RMSE), and its PNG is that
    image encoded."""
    import json
    import subprocess
    r = subprocess.run([cli, "render", "--scene", "cornell", "--sampler", "pmj02bn", "--spp", "16", "--size", "64x64",
                        "--filter", "box", "--seed", "3", "--reference", "--json", "-o", str(tmp_path / "c.png")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    img = sk.render("cornell", sampler="pmj02bn", spp=16, size=(64, 64), filter="box", seed=3)
    ref = sk.reference("cornell", (64, 64), filter="box")
    assert img.shape == (64, 64, 3) and ref.shape == (64, 64, 3)
    assert out["paths"] == 64 * 64 * 16 and out["scene"] == "cornell"
    rmse = float(np.sqrt(((img.astype(np.float64) - ref) ** 2).mean()))
    assert abs(out["rmse"] - rmse) < 1e-9 * rmse
    png = np.asarray(Image.open(tmp_path / "c.png"))
    assert png.shape == (64, 64, 3)
    # the light, seen directly, saturates; the red wall is red
    assert (png[9, 30:34] == 255).all() and png[32, 4, 0] > 2 * png[32, 4, 1]
    with pytest.raises(ValueError, match="scene 'cornell' has no options"):
        sk.render("cornell", size=(8, 8), scene_options={"frequency": 1})
