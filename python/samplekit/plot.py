"""Plotting helpers for arrays from samplekit (matplotlib, an optional dependency:
``pip install samplekit[plot]``).

Each helper draws on ``ax`` (a new figure's axes when None) and returns the axes, so they
compose with the rest of a matplotlib figure:

- :func:`scatter` — a 2D projection of a point set on the unit square;
- :func:`periodogram` — a periodogram from :func:`samplekit.metrics.spectrum`, log-scaled,
  zero frequency at the centre;
- :func:`radial_spectrum` — its radially averaged power, and the anisotropy in dB on a twin axis;
- :func:`convergence` — RMSE against n on log-log axes from
  :func:`samplekit.metrics.convergence` results, the fitted slope in each legend entry.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from . import metrics

__all__ = ["scatter", "periodogram", "radial_spectrum", "convergence"]


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("samplekit.plot needs matplotlib: pip install matplotlib (or samplekit[plot])") from e
    return plt


def _axes(ax: Any):
    if ax is not None:
        return ax
    _, ax = _pyplot().subplots()
    return ax


def scatter(x: Any, *, dims: Sequence[int] = (0, 1), ax: Any = None, title: str | None = None,
            **kwargs: Any):
    """Points projected on two coordinates, on the unit square with equal aspect.

    Parameters
    ----------
    x : array_like
        ``(n, d)`` points.
    dims : (int, int)
        The coordinates.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    title : str, optional
    **kwargs
        Passed to ``ax.scatter`` (default: small black dots).

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    ValueError
        An empty array or a coordinate out of range.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import samplekit
    >>> ax = scatter(samplekit.generate("sobol", 256, 2, seed=1))
    >>> tuple(map(float, ax.get_xlim()))
    (0.0, 1.0)
    """
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] == 0:
        raise ValueError(f"x must be a non-empty (n, d) array, got shape {a.shape}")
    if len(dims) != 2 or not all(isinstance(k, (int, np.integer)) and 0 <= k < a.shape[1] for k in dims):
        raise ValueError(f"dims = {list(dims)!r} is out of range: two coordinate indices in 0..{a.shape[1] - 1}")
    ax = _axes(ax)
    style = {"s": max(1.0, 4000.0 / a.shape[0]), "c": "black", "linewidths": 0}
    style.update(kwargs)
    ax.scatter(a[:, dims[0]], a[:, dims[1]], **style)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x{dims[0]}")
    ax.set_ylabel(f"x{dims[1]}")
    if title:
        ax.set_title(title)
    return ax


def _periodogram_array(p: Any) -> np.ndarray:
    a = np.asarray(p, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] < 2:
        raise ValueError(f"a periodogram must be a square 2D array (from metrics.spectrum), got shape {a.shape}")
    return a


def periodogram(p: Any, *, ax: Any = None, log: bool = True, title: str | None = None, **kwargs: Any):
    """A periodogram as an image, frequencies on the axes, with a colour bar.

    Parameters
    ----------
    p : array_like
        ``(size, size)`` indexed [fy + size/2, fx + size/2], as
        :func:`samplekit.metrics.spectrum` returns it.
    ax : matplotlib.axes.Axes, optional
    log : bool
        Show log10 of the power (1 = white noise shows as 0).
    title : str, optional
    **kwargs
        Passed to ``ax.imshow``.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> ax = periodogram(np.ones((16, 16)))
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('fx', 'fy')
    """
    a = _periodogram_array(p)
    h = a.shape[0] // 2
    ax = _axes(ax)
    shown = np.log10(np.maximum(a, 1e-12)) if log else a
    style = {"cmap": "gray", "origin": "lower", "extent": (-h - 0.5, h - 0.5, -h - 0.5, h - 0.5)}
    if log:
        style.update(vmin=-2.0, vmax=1.0)
    style.update(kwargs)
    image = ax.imshow(shown, **style)
    ax.set_xlabel("fx")
    ax.set_ylabel("fy")
    ax.set_title(title or ("log10 periodogram" if log else "periodogram"))
    ax.figure.colorbar(image, ax=ax, shrink=0.8)
    return ax


def radial_spectrum(p: Any, *, ax: Any = None, anisotropy: bool = True, label: str | None = None,
                    title: str | None = None):
    """The radially averaged power against |f| (zero frequency left out), a dashed line at 1
    (white noise), and optionally Ulichney's anisotropy in dB on a twin axis.

    Parameters
    ----------
    p : array_like
        A periodogram.
    ax : matplotlib.axes.Axes, optional
    anisotropy : bool
        Draw the anisotropy too.
    label, title : str, optional

    Returns
    -------
    matplotlib.axes.Axes
        The main axes.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> radial_spectrum(np.ones((16, 16))).get_xlabel()
    '|f|'
    """
    a = _periodogram_array(p)
    f, mean = metrics.radial_spectrum(a)
    ax = _axes(ax)
    ax.plot(f[1:], mean[1:], label=label or "radial mean power")
    ax.axhline(1.0, color="gray", linestyle="--", linewidth=0.8)
    ax.set_xlabel("|f|")
    ax.set_ylabel("power")
    if anisotropy:
        fa, an = metrics.anisotropy(a)
        twin = ax.twinx()
        twin.plot(fa[1:], an[1:], color="tab:red", linewidth=0.8, label="anisotropy (dB)")
        twin.set_ylabel("anisotropy (dB)", color="tab:red")
    if title:
        ax.set_title(title)
    return ax


def convergence(results: Mapping[str, Mapping[str, Any]] | Mapping[str, Any], *, ax: Any = None,
                title: str | None = None, reference_slopes: Sequence[float] = (-0.5, -1.0)):
    """RMSE against n on log-log axes, each curve's fitted slope in the legend, with reference
    slopes.

    Parameters
    ----------
    results : dict
        One result of :func:`samplekit.metrics.convergence` (with ``n``, ``rmse``, ``slope``) or a
        mapping label → such a result.
    ax : matplotlib.axes.Axes, optional
    title : str, optional
    reference_slopes : sequence of float
        Dotted lines n^s through the first curve's first point.

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    ValueError
        An empty mapping.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> r = {"n": np.array([16, 64]), "rmse": np.array([0.1, 0.05]), "slope": -0.5}
    >>> convergence({"random": r}).get_xscale()
    'log'
    """
    if "rmse" in results and "n" in results:
        results = {"": results}
    if not results:
        raise ValueError("results is empty: give a convergence result or a mapping label -> result")
    ax = _axes(ax)
    first = None
    for label, r in results.items():
        try:
            n = np.asarray(r["n"], dtype=np.float64)
            rmse = np.asarray(r["rmse"], dtype=np.float64)
        except (KeyError, TypeError) as e:
            raise ValueError(f"result {label!r} needs 'n' and 'rmse' arrays") from e
        if n.shape != rmse.shape or n.ndim != 1 or n.size == 0:
            raise ValueError(f"result {label!r}: 'n' and 'rmse' must be 1D arrays of one length")
        slope = r.get("slope")
        name = f"{label} ({slope:.2f})" if slope is not None and label else (label or f"slope {slope:.2f}")
        ax.loglog(n, rmse, marker="o", markersize=3, label=name)
        if first is None:
            first = (n[0], rmse[0], n[-1])
    n0, e0, n1 = first
    for s in reference_slopes:
        ax.loglog([n0, n1], [e0, e0 * (n1 / n0) ** s], color="gray", linestyle=":", linewidth=0.8)
    ax.set_xlabel("n")
    ax.set_ylabel("RMSE")
    ax.legend(fontsize="small")
    if title:
        ax.set_title(title)
    return ax
