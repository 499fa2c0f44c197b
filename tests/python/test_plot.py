"""samplekit.plot draws what it is given: the artists hold the arrays passed in."""

import numpy as np
import pytest

import samplekit as sk

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from samplekit import plot  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_scatter_draws_the_points():
    x = sk.generate("sobol", 256, 3, seed=1)
    ax = plot.scatter(x, dims=(0, 2), title="sobol")
    np.testing.assert_array_equal(ax.collections[0].get_offsets(), x[:, [0, 2]])
    assert ax.get_xlim() == (0, 1) and ax.get_title() == "sobol"
    with pytest.raises(ValueError, match="dims"):
        plot.scatter(x, dims=(0, 3))
    with pytest.raises(ValueError, match="shape"):
        plot.scatter(np.zeros(5))


def test_periodogram_and_radial_spectrum(tmp_path):
    x = sk.generate("random", 512, 2, seed=2)
    p = sk.metrics.spectrum(x, 32)
    fig, (a, b) = plt.subplots(1, 2)
    plot.periodogram(p, ax=a)
    np.testing.assert_allclose(a.images[0].get_array(), np.log10(p))
    plot.radial_spectrum(p, ax=b)
    f, mean = sk.metrics.radial_spectrum(p)
    xdata, ydata = b.lines[0].get_data()
    np.testing.assert_array_equal(xdata, f[1:])
    np.testing.assert_array_equal(ydata, mean[1:])
    fig.savefig(tmp_path / "spectrum.png")
    assert (tmp_path / "spectrum.png").stat().st_size > 5000
    with pytest.raises(ValueError, match="square 2D array"):
        plot.periodogram(np.zeros((4, 5)))


def test_convergence_legend_holds_the_slopes():
    runs = {name: sk.metrics.convergence(name, "product", 2, log2_n=(4, 9), seeds=8, seed=0)
            for name in ("sobol", "random")}
    ax = plot.convergence(runs)
    curves = ax.lines[:2]
    for line, (name, r) in zip(curves, runs.items()):
        np.testing.assert_array_equal(line.get_data()[1], r["rmse"])
        assert line.get_label() == f"{name} ({r['slope']:.2f})"
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    single = plot.convergence(runs["sobol"])
    assert single.lines[0].get_label().startswith("slope -")
    with pytest.raises(ValueError, match="'n' and 'rmse'"):
        plot.convergence({"bad": {"n": [1, 2]}})
