"""samplekit: sampling and reconstruction for image synthesis.

``generate(pattern, n, d, seed=..., **options)`` returns an ``(n, d)`` float64 array of any
pattern listed by ``patterns()``; ``samplekit.qmc`` has drop-in replacements for the engines of
``scipy.stats.qmc``. The points come from the Rust core; the GIL is released while generating.
"""

from __future__ import annotations

import secrets as _secrets
import warnings as _warnings
from typing import Any as _Any

import numpy as _np

from . import _samplekit

__version__ = _samplekit.__version__
__all__ = ["generate", "patterns", "metrics", "render_samples", "samplers", "blue_noise_texture",
           "Filter", "render", "reference", "compare", "resample", "filters", "scenes", "theory", "study",
           "DEFAULT_MEMORY_LIMIT"]

DEFAULT_MEMORY_LIMIT: int = _samplekit.DEFAULT_MEMORY_LIMIT


def _seed(seed: _Any) -> int:
    """A 64-bit core seed from None (fresh entropy), an int, or a numpy Generator."""
    if seed is None:
        return _secrets.randbits(64)
    if isinstance(seed, _np.random.Generator):
        return int(seed.integers(0, 2**64, dtype=_np.uint64))
    if isinstance(seed, (bool, _np.bool_)) or not isinstance(seed, (int, _np.integer)):
        raise TypeError(f"seed must be None, an int in [0, 2**64) or a numpy.random.Generator, got {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed < 2**64:
        raise ValueError(f"seed = {seed} is out of range: 0..2**64-1")
    return seed


def _bool(name: str, value: _Any) -> bool:
    """A flag: only bool or numpy.bool_ (``bool("no")`` is True, so strings and numbers are
    refused rather than coerced)."""
    if not isinstance(value, (bool, _np.bool_)):
        raise TypeError(f"{name} must be a bool, got {type(value).__name__} {value!r}")
    return bool(value)


def _real(name: str, x: _Any) -> _np.ndarray:
    """``x`` as a float64 array; complex input is refused (numpy would drop the imaginary part
    with only a warning), as are non-numeric arrays."""
    a = _np.asarray(x)
    if _np.iscomplexobj(a):
        raise TypeError(f"{name} must be real, got a complex array ({a.dtype})")
    if a.dtype.kind not in "biuf":
        try:
            a = a.astype(_np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be an array of numbers, got dtype {a.dtype}") from None
    return _np.asarray(a, dtype=_np.float64)


def _count(name: str, value: _Any) -> int:
    if isinstance(value, (bool, _np.bool_)) or not isinstance(value, (int, _np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    return int(value)


def _uint(name: str, value: _Any, hi: int = 2**32 - 1) -> int:
    """An integer in 0..=hi (the core checks the finer range), or ValueError naming it: never
    the OverflowError a negative or huge int gives at the binding."""
    value = _count(name, value)
    if not 0 <= value <= hi:
        raise ValueError(f"{name} = {value} is out of range: 0..={hi}")
    return value


def generate(pattern: str, n: int | None, d: int, *, seed: _Any = None, start: int = 0,
             memory_limit: int | None = None, **options: _Any) -> _np.ndarray:
    """Generate ``n`` points of ``pattern`` in ``[0, 1)^d``.

    Parameters
    ----------
    pattern : str
        A name from :func:`patterns` (``sobol``, ``halton``, ``lattice``, ``poisson``, ...).
    n : int or None
        The number of points. For ``poisson``, None gives the whole maximal set (a count is the
        most wanted: a smaller maximal set returns fewer rows).
    d : int
        The dimension (each pattern lists its largest).
    seed : None, int in [0, 2**64) or numpy.random.Generator
        The randomization's seed; None draws fresh entropy. The same seed gives the same bits from
        Python, Rust and the CLI, on any number of threads.
    start : int
        The index of the first point (sequences only).
    memory_limit : int, optional
        The most bytes the output may take (default ``DEFAULT_MEMORY_LIMIT``, half of the memory
        this process may use).
    **options
        The pattern's options, listed by :func:`patterns`: ``scramble`` (none, shift, lms, permute,
        owen, owen-exact, by pattern; Sobol' defaults to owen, Halton to permute), ``bits``,
        ``strata``, ``radius``, ...

    Returns
    -------
    numpy.ndarray
        An ``(n, d)`` float64 array.

    Raises
    ------
    ValueError
        An unknown pattern or option (with the closest name), a value out of its listed range, a
        count the pattern cannot make.
    TypeError
        A value of the wrong type (a float count, a string flag).
    MemoryError
        The output exceeds ``memory_limit`` or the system refuses the allocation.

    Warns
    -----
    UserWarning
        Sobol' with an ``n`` that is not a power of two (its balance properties need one).

    Examples
    --------
    >>> x = generate("sobol", 4, 2, scramble="none")
    >>> x.tolist()
    [[0.0, 0.0], [0.5, 0.5], [0.25, 0.75], [0.75, 0.25]]
    >>> generate("halton", 1000, 5, seed=7).shape
    (1000, 5)
    >>> generate("sobol", 4, 30000)
    Traceback (most recent call last):
    ...
    ValueError: d = 30000 is out of range: 1..=21201 for sobol (Joe-Kuo tables); shuffle=true pads any d

    References
    ----------
    .. [1] S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better two-dimensional
       projections", SIAM J. Sci. Comput. 30 (2008).
    .. [2] M. Pharr, W. Jakob and G. Humphreys, *Physically Based Rendering*, 4th ed., ch. 8.
    """
    if not isinstance(pattern, str):
        raise TypeError(f"pattern must be a str, got {type(pattern).__name__}")
    if n is None:
        if pattern != "poisson":
            raise TypeError("n must be an integer (None is only allowed for poisson)")
        n = 2**64 - 1
    n = _count("n", n)
    d = _count("d", d)
    start = _count("start", start)
    limit = DEFAULT_MEMORY_LIMIT if memory_limit is None else _count("memory_limit", memory_limit)
    if limit < 0:
        raise ValueError(f"memory_limit = {limit} is out of range: at least 0 bytes")
    out = _samplekit.generate(pattern, n, d, _seed(seed), start, dict(options), limit)
    if pattern == "sobol" and n > 0 and (n & (n - 1)) != 0:
        _warnings.warn("The balance properties of Sobol' points require n to be a power of 2.", stacklevel=2)
    return out


def patterns() -> list[dict]:
    """Every pattern that :func:`generate` knows.

    Returns
    -------
    list of dict
        Per pattern: ``name``, ``summary``, ``kind`` (sequence or set), ``max_dim``, ``counts``
        and ``options`` (each with ``name``, ``type``, ``default``, ``range``, ``help``).

    Examples
    --------
    >>> names = [p["name"] for p in patterns()]
    >>> "sobol" in names and "poisson" in names
    True
    >>> [o["name"] for o in patterns()[names.index("sobol")]["options"]][:2]
    ['scramble', 'bits']
    """
    return _samplekit.patterns()



def _resolution(resolution: _Any) -> tuple[int, int]:
    try:
        w, h = resolution
    except (TypeError, ValueError):
        raise TypeError(f"resolution must be (width, height), got {resolution!r}") from None
    w, h = _count("width", w), _count("height", h)
    for name, v in (("width", w), ("height", h)):
        if not 1 <= v <= 65536:
            raise ValueError(f"{name} = {v} is out of range: 1..=65536 pixels")
    return w, h


def _spp(sampler: str, spp: _Any, stacklevel: int) -> int:
    """A checked spp (1..=2**24); warns when the sampler rounds it up to a power of two
    (``stacklevel`` counted from here: 3 is the caller of a public function calling this)."""
    spp = _count("spp", spp)
    if not 1 <= spp <= 2**24:
        raise ValueError(f"spp = {spp} is out of range: 1..=16777216")
    eff = _samplekit.effective_spp(sampler, spp)
    if eff != spp:
        _warnings.warn(f"sampler '{sampler}' needs a power-of-two spp: {spp} rounded up to {eff}",
                      stacklevel=stacklevel)
    return spp


def render_samples(sampler: str, resolution: _Any = (64, 64), spp: int = 16, dims: int = 4, *, seed: _Any = 0,
                   memory_limit: int | None = None, **options: _Any) -> _np.ndarray:
    """Every sample of every pixel of a renderer-facing sampler.

    Parameters
    ----------
    sampler : str
        A name from :func:`samplers` (``zsobol``, ``pmj02bn``, ``halton``, ...).
    resolution : (int, int)
        The image's width and height, 1..=65536 each.
    spp : int
        Samples per pixel, 1..=2**24. Samplers that need a power of two round it up, with a
        warning.
    dims : int
        Dimensions per sample: 0-1 are the film position inside the pixel (``get_pixel_2d``), the
        rest successive ``get_2d`` calls (a trailing ``get_1d`` for odd ``dims``).
    seed : None, int or numpy.random.Generator
        The seed.
    memory_limit : int, optional
        The most bytes the output may take.
    **options
        The sampler's options (:func:`samplers`).

    Returns
    -------
    numpy.ndarray
        A float32 array ``(height, width, spp, dims)`` of values in [0, 1).

    Raises
    ------
    ValueError
        An unknown sampler or option, a size or spp out of range.
    MemoryError
        The output exceeds ``memory_limit``.

    Examples
    --------
    >>> s = render_samples("zsobol", resolution=(8, 4), spp=16, dims=4, seed=0)
    >>> s.shape, s.dtype.name
    ((4, 8, 16, 4), 'float32')
    >>> bool(((s >= 0) & (s < 1)).all())
    True

    References
    ----------
    .. [1] A. G. M. Ahmed and P. Wonka, "Screen-space blue-noise diffusion of Monte Carlo sampling
       error via hierarchical ordering of pixels", ACM TOG 39(6) (2020).
    """
    if not isinstance(sampler, str):
        raise TypeError(f"sampler must be a str, got {type(sampler).__name__}")
    w, h = _resolution(resolution)
    spp, dims = _spp(sampler, spp, stacklevel=3), _count("dims", dims)
    if not 1 <= dims <= 2**20:
        raise ValueError(f"dims = {dims} is out of range: 1..=1048576")
    limit = DEFAULT_MEMORY_LIMIT if memory_limit is None else _count("memory_limit", memory_limit)
    return _samplekit.render_samples(sampler, w, h, spp, dims, _seed(seed), dict(options), limit)


def samplers() -> list[dict]:
    """Every sampler that :func:`render_samples` and :func:`render` know.

    Returns
    -------
    list of dict
        Per sampler: ``name``, ``summary``, ``kind`` (pixel or global), ``power_of_two`` and
        ``options``.

    Examples
    --------
    >>> sorted(s["name"] for s in samplers())[:3]
    ['halton', 'independent', 'lhs']
    """
    return _samplekit.samplers()


def blue_noise_texture(size: int = 64, seed: _Any = 0) -> _np.ndarray:
    """A tileable void-and-cluster blue-noise dither texture.

    Parameters
    ----------
    size : int
        The side, 4..=256.
    seed : None, int or numpy.random.Generator
        The seed of the initial pattern.

    Returns
    -------
    numpy.ndarray
        A ``(size, size)`` float64 array of thresholds (rank + 1/2) / size², each once.

    Raises
    ------
    ValueError
        A size outside 4..=256.

    Examples
    --------
    >>> t = blue_noise_texture(16, seed=0)
    >>> t.shape, sorted(t.ravel())[:2] == [0.5 / 256, 1.5 / 256]
    ((16, 16), True)

    References
    ----------
    .. [1] R. Ulichney, "The void-and-cluster method for dither array generation", Proc. SPIE
       1913 (1993).
    """
    return _samplekit.blue_noise_texture(_uint("size", size), _seed(seed))

from . import metrics  # noqa: E402  (needs _seed above)
from ._reconstruction import Filter, compare, filters, reference, render, resample, scenes, theory  # noqa: E402
from .studies import study  # noqa: E402  (pandas, and Dask for a cluster, are imported when it runs)

del annotations


def __dir__() -> list[str]:
    # what the docs list: the functions and classes of __all__, the public submodules
    # (qmc and plot are imported on first use; studies is `python -m samplekit.studies`) and
    # the version
    return sorted([*__all__, "qmc", "plot", "studies", "__version__"])
