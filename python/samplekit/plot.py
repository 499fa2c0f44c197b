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
    """Points ``x`` (n, d) projected on coordinates ``dims``, on the unit square with equal
    aspect. ``kwargs`` go to ``ax.scatter`` (default: small black dots)."""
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
    """The periodogram ``p`` (size, size), indexed [fy + size/2, fx + size/2] as
    :func:`samplekit.metrics.spectrum` returns it, with frequencies on the axes and, by
    default, log10 of the power (1 = white noise shows as 0). ``kwargs`` go to ``ax.imshow``."""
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
    """The radially averaged power of periodogram ``p`` against |f| (zero frequency left out),
    with a dashed line at 1 (white noise); with ``anisotropy``, Ulichney's anisotropy in dB
    on a twin axis. Returns the main axes."""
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
    """RMSE against n on log-log axes. ``results`` is one result of
    :func:`samplekit.metrics.convergence` (a dict with ``n``, ``rmse``, ``slope``) or a
    mapping label → such a result; each curve's legend holds its fitted slope. Dotted lines
    show n^s for each of ``reference_slopes``, through the first curve's first point."""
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
