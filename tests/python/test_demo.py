"""`samplekit demo`: the report has one gallery entry per pattern, its PSNR table matches
`samplekit render --json`, and its theory rows put aliases where theory does."""

import json
from html import unescape
import re
import subprocess

import pytest

import samplekit as sk


def _between(html, start, end):
    """The markup from the element with id `start` to the next with id `end` (or the end)."""
    a = html.index(f'id="{start}"')
    b = html.find(f'id="{end}"', a) if end else -1
    return html[a:b if b > 0 else len(html)]


def test_gallery_has_every_pattern_with_its_four_figures(report):
    summary = json.loads((report / "summary.json").read_text())
    names = [p["name"] for p in sk.patterns()]
    assert [g["pattern"] for g in summary["gallery"]] == names
    html = (report / "index.html").read_text()
    for k, name in enumerate(names):
        section = _between(html, f"p-{name}", f"p-{names[k + 1]}" if k + 1 < len(names) else "convergence")
        # scatter (zoomable), periodogram (a raster with a colour bar), radial power, anisotropy
        assert section.count('<svg class="plot') == 4 and section.count("data-zoom=") == 1
        assert f'href="fig/{name}-periodogram.png"' in section and 'class="colourbar"' in section
        png = (report / "fig" / f"{name}-periodogram.png").read_bytes()
        # one pixel per frequency, shown at 4x
        assert int.from_bytes(png[16:20], "big") == int.from_bytes(png[20:24], "big") == 64
        assert 'width="256" height="256"' in section
    # every image the page names exists
    for src in re.findall(r'<(?:img class="px" src|image href)="([^"]+)"', html):
        assert (report / src).exists(), src
    # Poisson at its own n, near the others', with the radius and the note saying so
    poisson = next(g for g in summary["gallery"] if g["pattern"] == "poisson")
    assert 0.9 * 1024 <= poisson["n"] < 1024
    assert f"gives n = {poisson['n']}" in html


def test_every_theory_case_has_its_figures_and_explanation(report):
    summary = json.loads((report / "summary.json").read_text())
    html = (report / "index.html").read_text()
    one_d, two_d = summary["theory"], summary["theory_2d"]
    assert len(one_d) == 9 and len(two_d) == 4
    for k, row in enumerate(one_d):
        case = _between(html, f"theory-{k}", f"theory-{k + 1}" if k + 1 < len(one_d) else None)
        case = case[:case.index("</div></div>")]
        # the signal with its samples and reconstruction, and the spectra, each titled with the case
        assert case.count('<svg class="plot') == 2
        name = f"{row['signal']} {row['frequency']:g} Hz at R = {row['rate']} Hz"
        assert case.count(f'class="title"') == 2 and case.count(name) >= 3
        assert "Theory: " in case and "Measured" in case
    for k, row in enumerate(two_d):
        case = _between(html, f"theory-2d-{k}", f"theory-2d-{k + 1}" if k + 1 < len(two_d) else None)
        case = case[:case.index("</div></div>")]
        # reconstruction, |error| and the samples' spectrum: rasters, two with colour bars
        assert case.count('<svg class="plot raster') == 3 and case.count('class="colourbar"') == 2
    # the jittered case above Nyquist: no alias predicted, the noise level predicted and measured
    jitter = unescape(_between(html, "theory-2", "theory-3"))
    predicted, measured = map(float, re.search(r"≈ ([0-9.]+) per frequency below R/2. Measured: ([0-9.]+);", jitter).groups())
    # |S|² per frequency is about exponential: over ~64 independent frequencies the RMS has a
    # relative spread of 1/(2√64) ≈ 6%; 25% is four of those
    assert measured == pytest.approx(predicted, rel=0.25)


def test_convergence_plots_have_reference_slopes_and_hover_values(report):
    html = (report / "index.html").read_text()
    section = _between(html, "convergence", "renders")
    assert section.count('<svg class="plot') == 2
    for slope in ("−1/2", "−1", "−3/2"):
        assert section.count(f">slope {slope}<") == 4  # legend and line label, in each plot
    # a hover point per (pattern, n): 10 patterns, n = 2^4 ... 2^12, two integrands
    assert len(re.findall(r"<circle [^>]*><title>", section)) == 2 * 10 * 9


def test_psnr_table_matches_render_json(report, cli):
    summary = json.loads((report / "summary.json").read_text())
    for sampler, filt in [("zsobol", "mitchell"), ("stratified", "box"), ("halton", "lanczos")]:
        r = subprocess.run([cli, "render", "--sampler", sampler, "--filter", filt, "--spp", "16", "--size", "256x256",
                            "--reference", "--json", "-o", str(report / "check.png")],
                           capture_output=True, text=True, check=True)
        assert summary["render_psnr"][sampler][filt] == pytest.approx(json.loads(r.stdout)["reference"]["psnr"], abs=1e-9)
    assert set(summary["render_psnr"]) == {s["name"] for s in sk.samplers()}


def test_theory_rows_alias_where_theory_says(report):
    summary = json.loads((report / "summary.json").read_text())
    for row in summary["theory"]:
        if row["signal"] == "sine" and not row["jitter"]:
            f, rate = row["frequency"], row["rate"]
            assert row["dominant_frequency"] == abs(f - rate * round(f / rate))


def test_theory_2d_rows_match_the_lab(report):
    summary = json.loads((report / "summary.json").read_text())
    rows = summary["theory_2d"]
    assert {(r["filter"], r["jitter"]) for r in rows} >= {("sinc", False), ("lanczos", True)}
    for row in rows:
        lab = sk.theory("zoneplate", row["frequency"], row["rate"], filter=row["filter"], jitter=row["jitter"], seed=0)
        assert row["rmse"] == lab["rmse"] and row["phantom_correlation"] == lab["phantom_correlation"]
        # regular sampling reproduces the phantom rings; jitter does not
        assert (row["phantom_correlation"] > 0.9) == (not row["jitter"])


REPORT = """title = "Sobol' against Halton"
seed = 3

[gallery]
patterns = ["sobol", { name = "halton", scramble = "permute" }]
n = 256
metrics = ["star", "wd", "mindist"]

[convergence]
integrands = ["product"]
log2_n = [4, 9]
randomizations = 8

[renders]
samplers = [{ name = "halton", scramble = "owen" }]
filters = [{ name = "gaussian", sigma = 0.5 }]
size = [64, 48]
spp = 4

[theory]
cases = [{ signal = "sine", frequency = 40, rate = 64 }]
"""


def test_report_follows_its_config(cli, tmp_path):
    cfg = tmp_path / "r.toml"
    cfg.write_text(REPORT)
    out = tmp_path / "rep"
    subprocess.run([cli, "report", str(cfg), "-o", str(out)], check=True, capture_output=True)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["title"] == "Sobol' against Halton" and summary["seed"] == 3
    assert [g["pattern"] for g in summary["gallery"]] == ["sobol", "halton(scramble=permute)"]
    g = summary["gallery"][1]
    assert set(g) == {"pattern", "n", "star", "star_exact", "wd", "normalized_min_distance"}
    x = sk.generate("halton", 256, 2, seed=3, scramble="permute")
    assert g["star"] == pytest.approx(float(sk.metrics.star_discrepancy(x)), rel=1e-12)
    assert g["wd"] == pytest.approx(sk.metrics.discrepancy(x, "wd"), rel=1e-12)
    assert g["normalized_min_distance"] == pytest.approx(sk.metrics.normalized_min_distance(x, toroidal=True), rel=1e-12)
    slope = sk.metrics.convergence("sobol", "product", 2, log2_n=(4, 9), seeds=8, seed=3)["slope"]
    assert summary["convergence_slopes"]["product"]["sobol"] == pytest.approx(slope, rel=1e-12)
    r = subprocess.run([cli, "render", "--sampler", "halton", "--opt", "scramble=owen", "--filter", "gaussian",
                        "--filter-opt", "sigma=0.5", "--size", "64x48", "--spp", "4", "--seed", "3", "--reference",
                        "--json", "-o", str(tmp_path / "check.png")], capture_output=True, text=True, check=True)
    psnr = json.loads(r.stdout)["reference"]["psnr"]
    assert summary["render_psnr"]["halton(scramble=owen)"]["gaussian"] == pytest.approx(psnr, abs=1e-9)
    assert summary["theory"][0]["dominant_frequency"] == 24 and summary["theory_2d"] == []
    html = (out / "index.html").read_text()
    assert "Sobol&#x27; against Halton" in html or "Sobol' against Halton" in html
    assert 'id="convergence"' in html and 'id="gallery"' in html


@pytest.mark.parametrize("text,message", [
    ('titel = "x"\n', "r.toml:1: unknown field `titel`, expected one of `title`"),
    ('[gallery]\npatterns = ["sobol"]\nsize = 3\n', "r.toml:3: unknown field `size`"),
    ('seed = 1\n\n[gallery]\npatterns = [{ name = "sobol", scrambel = "owen" }]\n',
     "r.toml:4: unknown option of pattern 'sobol' 'scrambel' (did you mean 'scramble'?)"),
    ('[renders]\nsamplers = ["zsobol"]\nspp = 0\n', "r.toml:3: renders.spp = 0 is out of range: 1..=4096"),
    ('[gallery]\npatterns = ["soboll"]\n', "r.toml:2: unknown pattern 'soboll'"),
    ('[gallery]\npatterns = ["sobol", "sobol"]\n', "r.toml:2: pattern sobol is listed twice"),
    ('[convergence]\nintegrands = ["gauss"]\n', "r.toml:1: [convergence] needs patterns"),
    ('[theory]\ncases = [{ signal = "zoneplate", frequency = 8, rate = 2048 }]\n', "r.toml:2: rate = 2048 is out of range: 2..=1024"),
    ('seed = 1\n', "r.toml: nothing to report"),
])
def test_report_rejects_bad_config_with_its_line(cli, tmp_path, text, message):
    cfg = tmp_path / "r.toml"
    cfg.write_text(text)
    r = subprocess.run([cli, "report", str(cfg), "-o", str(tmp_path / "rep")], capture_output=True, text=True)
    assert r.returncode == 2 and not (tmp_path / "rep").exists()
    assert r.stderr.count("\n") == 1 and message in r.stderr, r.stderr


def test_the_blue_noise_texture_is_the_commands_at_four_times(report, cli, tmp_path):
    from PIL import Image
    import numpy as np
    html = (report / "index.html").read_text()
    section = _between(html, "bluenoise", "convergence")
    assert section.count('<img class="px"') == 3 and section.count('width="256" height="256"') == 3
    subprocess.run([cli, "bluenoise", "--size", "64", "-o", str(tmp_path / "bn.npy")], check=True)
    texture = np.load(tmp_path / "bn.npy")
    shown = np.asarray(Image.open(report / "fig" / "bluenoise.png").convert("L")) / 255.0
    assert np.abs(shown - texture).max() <= 0.5 / 255 + 1e-12  # 8-bit rounding only
    dots = np.asarray(Image.open(report / "fig" / "bluenoise-10.png").convert("L")) == 0
    assert (dots == (texture < 0.1)).all() and dots.mean() == pytest.approx(0.1, abs=1 / 4096)
    tiled = np.asarray(Image.open(report / "fig" / "bluenoise-10-tiled.png").convert("L")) == 0
    assert (tiled == np.tile(dots, (2, 2))).all()
