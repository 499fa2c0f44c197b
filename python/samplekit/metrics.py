"""Measuring sample patterns: discrepancies, distances, spectra, t-values, integration error.

Every function takes an ``(n, d)`` array of points in ``[0, 1]^d`` (float64; other dtypes are
converted), runs in the Rust core with the GIL released and can be stopped with Ctrl-C.

Conventions: :func:`discrepancy` returns the discrepancy itself (the root of the L2 formula;
``squared=True`` for its square). ``samplekit.qmc.discrepancy`` keeps scipy's mixed convention
instead (squared for CD/WD/MD, root for L2-star).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from . import _samplekit
from . import _bool, _count, _real, _seed, _uint

__all__ = ["names", "info", "evaluate", "Measurement", "StarDiscrepancy", "star_discrepancy", "discrepancy", "min_distance",
           "normalized_min_distance", "nearest_neighbor_distance", "mst_mean_edge", "spectrum",
           "spectrum_1d", "radial_spectrum", "anisotropy", "pcf", "t_value", "sobol_matrices",
           "convergence", "integrands", "integrand", "integral", "DISCREPANCIES"]

#: names accepted by :func:`discrepancy`
DISCREPANCIES = ("l2star", "cd", "wd", "md", "sd", "periodic")


def _points(x: Any, name: str = "x") -> np.ndarray:
    a = np.ascontiguousarray(_real(name, x))
    if a.ndim != 2:
        raise ValueError(f"{name} must be a 2D array of shape (n, d), got shape {a.shape}")
    return a


def names() -> list[str]:
    """The names of every metric of the registry (the CLI's ``samplekit metrics`` lists the
    same), in registry order."""
    return [m["name"] for m in _samplekit.metrics()]


def info(name: str) -> dict:
    """Metric ``name``: its summary, cost, whether it averages realisations, and its options
    (name, type, default, range, help). The listed defaults are the ones every call uses."""
    for m in _samplekit.metrics():
        if m["name"] == name:
            return m
    raise ValueError(f"unknown metric '{name}': known are {', '.join(names())}")


@dataclass(frozen=True)
class Measurement:
    """A metric's result from :func:`evaluate`: ``value`` is its headline scalar (what a study
    records), ``fields`` its named results (scalars, flags, arrays) and ``text`` one line."""

    metric: str
    value: float
    fields: dict
    text: str

    def __getitem__(self, key: str) -> Any:
        return self.fields[key]


def evaluate(name: str, x: Any, *, workers: int = -1, **options: Any) -> Measurement:
    """Metric ``name`` of the registry on points ``x`` (``(n, d)``, or ``(realisations, n, d)``
    for the metrics that average realisations), with the registry's options as keywords
    (:func:`info` lists them): the same computation and fields as ``samplekit analyze --json``.

    >>> m = evaluate("mindist", np.array([[0.1, 0.1], [0.4, 0.5]]))
    >>> round(m["distance"], 12), m["toroidal"]
    (0.5, False)
    """
    a = _real("x", x)
    sets = [_points(r) for r in a] if a.ndim == 3 else [_points(a)]
    value, fields, text = _samplekit.evaluate_metric(str(name), sets, dict(options), _workers(workers))
    return Measurement(str(name), value, fields, text)


@dataclass(frozen=True)
class StarDiscrepancy:
    """What a star-discrepancy computation established: ``lower <= D* <= upper``, equal when
    ``exact``. ``box`` is the corner t of the anchored box ``[0, t)`` (``[0, t]`` when
    ``closed``) that attains ``lower``; ``method`` names the algorithm."""

    lower: float
    upper: float
    exact: bool
    box: tuple
    closed: bool
    method: str

    def __float__(self) -> float:
        if not self.exact:
            raise ValueError(f"the star discrepancy is only bracketed: {self.lower} <= D* <= {self.upper} "
                             f"({self.method}); use .lower / .upper")
        return self.lower


def star_discrepancy(x: Any, *, method: str | None = None, epsilon: float | None = None,
                     iterations: int | None = None, restarts: int | None = None,
                     seed: Any = None) -> StarDiscrepancy:
    """Star discrepancy D*: exact (1D closed form, 2D sweep in O(n²), grid enumeration in
    O(n^d) for d ≥ 3) when ``method="exact"`` or when ``"auto"`` finds it affordable; otherwise
    a bracket: ``"bounds"`` (a grid of cells with volume gap ≤ ``epsilon``, lower bound raised by
    threshold accepting) or ``"ta"`` (threshold accepting only: a lower bound). Options left
    at None take the registry's defaults (``info("star")``: method auto, epsilon 0.01,
    iterations 0 = about a second of work, restarts 8, seed 0)."""
    opts: dict = {}
    for key, v in (("method", method), ("epsilon", epsilon), ("iterations", iterations),
                   ("restarts", restarts)):
        if v is not None:
            opts[key] = v
    if seed is not None:
        s = _seed(seed)
        opts["seed"] = s - 2**64 if s >= 2**63 else s  # the core reads the seed's 64 bits
    f = evaluate("star", x, **opts).fields
    return StarDiscrepancy(f["lower"], f["upper"], f["exact"], tuple(f["box"]), f["closed"], f["method"])


def _workers(workers: Any) -> int:
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)):
        raise TypeError(f"workers must be an integer, got {type(workers).__name__}")
    workers = int(workers)
    if workers == 0 or workers < -1 or workers > _samplekit.MAX_THREADS:
        raise ValueError(f"Invalid number of workers: {workers}, must be -1 or in 1..={_samplekit.MAX_THREADS}")
    return workers


def discrepancy(x: Any, method: str = "l2star", *, squared: bool | None = None,
                algorithm: str | None = None, workers: int = -1) -> float:
    """An L2 discrepancy: ``l2star`` (Warnock; Heinrich's O(n log^(d-1) n) algorithm is chosen
    for large n, or ask with ``algorithm="heinrich"``), ``cd`` centered, ``wd`` wrap-around,
    ``md`` mixture, ``sd`` symmetric, ``periodic``. Returns D (``squared=True``: D²). scipy's
    names (``CD``, ``L2-star``, ...) are accepted too. ``workers=-1`` uses every core."""
    if not isinstance(method, str):
        raise TypeError(f"method must be a str, got {type(method).__name__}")
    name = method.lower().replace("-", "").replace("_", "")
    if name not in DISCREPANCIES:
        raise ValueError(f"unknown discrepancy '{method}': known are {', '.join(DISCREPANCIES)}")
    opts = {k: v for k, v in (("algorithm", algorithm), ("squared", squared)) if v is not None}
    return evaluate(name, _points(x), workers=workers, **opts).value


def min_distance(x: Any, *, toroidal: bool = False) -> float:
    """The smallest positive distance between two points (Euclidean, or on the unit torus).
    Duplicate points are left out, with a warning, as in scipy's ``geometric_discrepancy``."""
    m = evaluate("mindist", x, toroidal=_bool("toroidal", toroidal))
    if m["duplicates"]:
        warnings.warn("Sample contains duplicate points.", stacklevel=2)
    return m["distance"]


def normalized_min_distance(x: Any, *, toroidal: bool = False) -> float:
    """Minimum distance over δ_max = 2 (Δ_d / (n V_d))^(1/d), the spacing of the densest
    packing (2D: the hexagonal lattice, δ_max = √(2/(√3 n))); d ≤ 8."""
    m = evaluate("mindist", x, toroidal=_bool("toroidal", toroidal))
    if m["normalized"] is None:  # no packing density for this d: the core's error
        _samplekit.max_min_distance(*np.shape(x))
    if m["duplicates"]:
        warnings.warn("Sample contains duplicate points.", stacklevel=2)
    return m["normalized"]


def nearest_neighbor_distance(x: Any, *, toroidal: bool = False) -> float:
    """The mean over points of the distance to the nearest other point."""
    return evaluate("nnd", x, toroidal=_bool("toroidal", toroidal)).value


def mst_mean_edge(x: Any) -> float:
    """The mean edge length of the Euclidean minimum spanning tree (scipy's
    ``geometric_discrepancy(method="mst")``), O(n²)."""
    return evaluate("mst", x).value


def spectrum(x: Any, size: int = 256, *, axes: Sequence[int] = (0, 1), method: str = "exact",
             tolerance: float = 1e-9) -> np.ndarray:
    """The periodogram P(f) = |Σ_j exp(-2πi f·x_j)|² / n on integer frequencies
    f ∈ [-size/2, size/2)² of coordinates ``axes``, as a ``(size, size)`` array indexed
    ``[fy + size/2, fx + size/2]`` (P = n at the centre, 1 = white noise). A 3D array
    ``(realisations, n, d)`` gives the mean periodogram over realisations.

    ``method="exact"`` sums every term (O(n·size²)); ``"nufft"`` uses a Gaussian-gridding
    non-uniform FFT whose sums S(f) are within ``tolerance``·n of the exact ones, so
    |P − P_exact| ≤ 2·tolerance·√(n·P_exact) + tolerance²·n (O(n + size² log size))."""
    a = _real("x", x)
    if a.ndim == 3:
        if a.shape[0] == 0:
            raise ValueError("at least one realisation is needed")
        return np.mean([spectrum(r, size, axes=axes, method=method, tolerance=tolerance) for r in a], axis=0)
    a = _points(a)
    if len(axes) != 2:
        raise ValueError(f"axes must be two coordinate indices, got {axes!r}")
    if method not in ("exact", "nufft"):
        raise ValueError(f"method = {method!r} is not known: exact or nufft")
    tol = None if method == "exact" else float(tolerance)
    return _samplekit.periodogram(a, (_uint("axes", axes[0]), _uint("axes", axes[1])), _uint("size", size), tol)


def spectrum_1d(x: Any, max_freq: int, *, direction: Sequence[int] | None = None, axis: int = 0) -> np.ndarray:
    """P(f) for f = 0..max_freq of the projection x ↦ v·x onto an integer direction v (default:
    the unit vector of ``axis``)."""
    a = _points(x)
    if direction is None:
        if not 0 <= axis < a.shape[1]:
            raise ValueError(f"axis = {axis} is out of range: 0..{a.shape[1] - 1}")
        direction = [int(k == axis) for k in range(a.shape[1])]
    direction = [_count("direction", v) for v in direction]
    if any(abs(v) >= 2**63 for v in direction):
        raise ValueError(f"direction = {direction} is out of range: 64-bit integers")
    return _samplekit.periodogram_1d(a, direction, _uint("max_freq", max_freq))


def _radial(p: Any) -> tuple:
    p = np.ascontiguousarray(p, dtype=np.float64)
    if p.ndim != 2:
        raise ValueError(f"a periodogram must be a 2D array, got shape {p.shape}")
    return _samplekit.radial(p)


def radial_spectrum(p: Any) -> tuple[np.ndarray, np.ndarray]:
    """(frequency, mean power) over rings round(|f|) = r of a periodogram from :func:`spectrum`."""
    f, mean, _, _ = _radial(p)
    return np.asarray(f), np.asarray(mean)


def anisotropy(p: Any) -> tuple[np.ndarray, np.ndarray]:
    """(frequency, anisotropy in dB) per ring: 10·log10(variance / mean²) (Ulichney 1987);
    about 0 dB for isotropic noise patterns, NaN for rings of fewer than two frequencies."""
    f, _, an, _ = _radial(p)
    return np.asarray(f), np.asarray(an)


def pcf(x: Any, r: Any, *, sigma: float | None = None) -> np.ndarray:
    """The pair correlation function g(r) on the unit torus (Gaussian kernel of width
    ``sigma``, default ¼ of the mean spacing n^(-1/d)); g ≡ 1 for independent points."""
    a = _points(x)
    radii = np.atleast_1d(np.asarray(r, dtype=np.float64)).ravel()
    return _samplekit.pcf(a, radii.tolist(), None if sigma is None else float(sigma))


def sobol_matrices(dims: Sequence[int], m: int) -> list[list[int]]:
    """Generator matrices (m×m over GF(2), rows as bit masks, row 0 the first digit) of the
    0-based Sobol' dimensions ``dims``."""
    return _samplekit.sobol_matrices([_uint("dims", j) for j in dims], _uint("m", m))


def t_value(x: Any = None, *, matrices: Sequence[Sequence[int]] | None = None, m: int | None = None,
            sobol_dims: Sequence[int] | None = None) -> int:
    """The t of a base-2 (t, m, s)-net: from 2^m points ``x``, from generator ``matrices`` (rows
    as bit masks, with ``m``), or from the Sobol' dimensions ``sobol_dims`` at ``m``."""
    given = sum(v is not None for v in (x, matrices, sobol_dims))
    if given != 1:
        raise TypeError("give exactly one of x, matrices or sobol_dims")
    if x is not None:
        return evaluate("tvalue", _points(x))["value"]
    if m is None:
        raise TypeError("m is required with matrices or sobol_dims")
    if sobol_dims is not None:
        matrices = sobol_matrices(sobol_dims, m)
    rows = [[_uint("matrices", r, 2**64 - 1) for r in mat] for mat in matrices]
    return _samplekit.t_value_of_matrices(rows, _uint("m", m))


def integrands() -> list[str]:
    """The test integrands with exact integrals."""
    return list(_samplekit.INTEGRANDS)


def integrand(name: str, x: Any) -> np.ndarray:
    """f(x) of integrand ``name`` at every row of ``x``."""
    return _samplekit.integrand_values(str(name), _points(x))


def integral(name: str, d: int) -> float:
    """The exact integral of integrand ``name`` over [0, 1]^d."""
    return _samplekit.integral(str(name), _uint("d", d))


def convergence(pattern: str, integrand: str = "product", d: int = 2, *, log2_n: Sequence[int] = (4, 12),
                seeds: int = 32, seed: Any = 0, **options: Any) -> dict:
    """RMSE of integrating ``integrand`` with ``pattern`` at n = 2^a..2^b over ``seeds``
    randomisations, and the fitted log-log slope: ``{"n", "rmse", "slope", "slope_se"}``."""
    if len(log2_n) != 2:
        raise ValueError(f"log2_n must be [a, b], got {log2_n!r}")
    a, b = (_count("log2_n", v) for v in log2_n)
    if not 0 <= a <= b <= 24:
        raise ValueError(f"log2_n = {list(log2_n)} is out of range: 0 <= a <= b <= 24")
    n, rmse, slope, se = _samplekit.convergence_study(str(pattern), str(integrand), _uint("d", d), a, b,
                                                      _uint("seeds", seeds),
                                                      _seed(seed), dict(options))
    return {"n": np.asarray(n), "rmse": np.asarray(rmse), "slope": slope,
            "slope_se": se if not math.isnan(se) else float("nan")}
