"""`samplekit demo`: the report has one gallery entry per pattern, its PSNR table matches
`samplekit render --json`, and its theory rows put aliases where theory does."""

import json
import subprocess

import pytest

import samplekit as sk


@pytest.fixture(scope="module")
def report(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    r = subprocess.run([cli, "demo", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out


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
