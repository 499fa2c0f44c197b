"""`samplekit demo`: the report has one gallery entry per pattern, its PSNR table matches
`samplekit render --json`, and its theory rows put aliases where theory does."""

import json
import subprocess

import pytest

import samplekit as sk


def test_gallery_has_every_pattern(report):
    summary = json.loads((report / "summary.json").read_text())
    names = [p["name"] for p in sk.patterns()]
    assert [g["pattern"] for g in summary["gallery"]] == names
    html = (report / "index.html").read_text()
    for name in names:
        assert f'id="p-{name}"' in html
        for kind in ("scatter", "periodogram", "radial"):
            assert (report / "fig" / f"{name}-{kind}.png").stat().st_size > 1000
    # every image the page names exists
    import re
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert (report / src).exists(), src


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
