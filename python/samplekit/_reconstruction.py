"""Reconstruction: filters, the film (renders of test scenes or any ``f(x, y)``), references,
image comparison and resampling. Everything runs in the Rust core with the GIL released;
a Python callable scene is called once with every sample position."""

from __future__ import annotations

import warnings
from typing import Any, Callable

import numpy as np

from . import _samplekit

__all__ = ["Filter", "render", "reference", "compare", "resample", "filters", "scenes", "theory"]


class Filter:
    """A reconstruction filter, separable: f(x, y) = f1(x) f1(y), offsets in pixels.

    Parameters
    ----------
    name : str
        box, triangle, gaussian, mitchell, catmull-rom, lanczos or sinc (:func:`filters`).
    **params
        ``radius``, ``sigma`` (gaussian), ``b`` and ``c`` (mitchell), ``tau`` (lanczos), with the
        ranges :func:`filters` lists.

    Attributes
    ----------
    name, radius, integral, integral_1d, params
        ``integral`` is exact (closed form, or Gauss–Legendre once at construction).

    Raises
    ------
    ValueError
        An unknown filter or parameter, a value out of range.

    Warns
    -----
    UserWarning
        Mitchell parameters outside [0, 1] (accepted, but unusual).

    Examples
    --------
    >>> f = Filter("triangle")
    >>> f.radius, f.integral
    (1.0, 1.0)
    >>> f.evaluate([0.0, 0.5], 0.0).tolist()
    [1.0, 0.5]
    >>> offsets, weights = f.sample([[0.3, 0.9]])
    >>> bool(np.all(np.abs(offsets) < 1)), weights.round(12).tolist()  # f/pdf = the integral
    (True, [1.0])

    References
    ----------
    .. [1] D. P. Mitchell and A. N. Netravali, "Reconstruction filters in computer graphics",
       SIGGRAPH 1988.
    """

    def __init__(self, name: str = "mitchell", **params: Any):
        if not isinstance(name, str):
            raise TypeError(f"filter name must be a str, got {type(name).__name__}")
        self._f = _samplekit.Filter(name, dict(params))
        for w in self._f.warnings:
            warnings.warn(w, stacklevel=2)

    name = property(lambda self: self._f.name, doc="the filter's name")
    radius = property(lambda self: self._f.radius, doc="radius in pixels (both axes)")
    integral = property(lambda self: self._f.integral, doc="the integral of f over its support")
    integral_1d = property(lambda self: self._f.integral_1d, doc="the integral of the 1D factor")
    params = property(lambda self: self._f.params, doc="the parameters in use")

    def evaluate(self, x: Any, y: Any) -> np.ndarray:
        """f(x, y) = f1(x) f1(y) at offsets from the pixel centre, broadcasting ``x`` and ``y``.

        Parameters
        ----------
        x, y : array_like
            Offsets in pixels.

        Returns
        -------
        numpy.ndarray

        Examples
        --------
        >>> Filter("box").evaluate([0.0, 0.49, 0.5], 0.0).tolist()  # half-open at the radius
        [1.0, 1.0, 0.0]
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        return self._f.evaluate(np.ascontiguousarray(x), np.ascontiguousarray(y))

    def evaluate_1d(self, x: Any) -> np.ndarray:
        """The separable factor f1(x).

        Parameters
        ----------
        x : array_like
            Offsets in pixels.

        Returns
        -------
        numpy.ndarray

        Examples
        --------
        >>> Filter("triangle", radius=2).evaluate_1d([0.0, 1.0]).tolist()
        [2.0, 1.0]
        """
        return self._f.evaluate_1d(np.ascontiguousarray(x, dtype=np.float64))

    def sample(self, u: Any) -> tuple[np.ndarray, np.ndarray]:
        """Importance samples of the filter: offsets drawn with density ∝ |f| and their weights f/pdf.

        Parameters
        ----------
        u : array_like
            ``(n, 2)`` uniform values in [0, 1).

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            Offsets ``(n, 2)`` and weights ``(n,)`` (negative on negative lobes); the mean weight
            estimates :attr:`integral`.

        Raises
        ------
        ValueError
            ``u`` not of shape (n, 2).

        Examples
        --------
        >>> f = Filter("mitchell")
        >>> _, w = f.sample(np.random.default_rng(1).random((100000, 2)))
        >>> bool(abs(w.mean() - f.integral) < 0.01)
        True
        """
        u = np.ascontiguousarray(u, dtype=np.float64)
        if u.ndim == 1:
            u = u.reshape(1, -1)
        if u.ndim != 2 or u.shape[1] != 2:
            raise ValueError(f"u must have shape (n, 2), got {u.shape}")
        return self._f.sample(u)

    def __repr__(self) -> str:
        p = ", ".join(f"{k}={v:g}" for k, v in self.params.items())
        return f"Filter({self.name!r}, {p})"


def _filter(filter: Any) -> Filter:
    if isinstance(filter, Filter):
        return filter
    if isinstance(filter, str):
        return Filter(filter)
    raise TypeError(f"filter must be a name or a samplekit.Filter, got {type(filter).__name__}")


def _size(size: Any) -> tuple[int, int]:
    from . import _resolution
    return _resolution(size)


def _film(size, spp, sampler, sampler_options, seed, filter, mode, memory_limit):
    from . import DEFAULT_MEMORY_LIMIT, _count, _seed, _spp
    if not isinstance(sampler, str):
        raise TypeError(f"sampler must be a str, got {type(sampler).__name__}")
    if not isinstance(mode, str):
        raise TypeError(f"mode must be 'splat' or 'importance', got {type(mode).__name__}")
    w, h = _size(size)
    spp = _spp(sampler, spp, stacklevel=4)
    limit = DEFAULT_MEMORY_LIMIT if memory_limit is None else _count("memory_limit", memory_limit)
    return _samplekit.Film(w, h, spp, sampler, dict(sampler_options or {}), _seed(seed), _filter(filter)._f, mode, limit)


def _callable_render(film, f: Callable, h: int, w: int) -> np.ndarray:
    pos, weights = film.positions()
    values = np.asarray(f(pos[:, 0], pos[:, 1]), dtype=np.float64)
    n = pos.shape[0]
    if values.shape == (n,):
        values = values.reshape(n, 1)
    if values.ndim != 2 or values.shape[0] != n:
        raise ValueError(f"the scene returned shape {values.shape}; expected ({n},) or ({n}, channels)")
    if not np.all(np.isfinite(values)):
        raise ValueError("the scene returned NaN or infinite values")
    img = film.develop(pos, weights, np.ascontiguousarray(values))
    return img[:, :, 0] if img.shape[2] == 1 else img


def render(scene: str | Callable = "zoneplate", *, sampler: str = "zsobol", spp: int = 16, filter: Any = "mitchell",
           size: Any = (512, 512), mode: str = "splat", seed: Any = 0, scene_options: dict | None = None,
           sampler_options: dict | None = None, memory_limit: int | None = None) -> np.ndarray:
    """Render a scene on the film: a sampler's samples weighted by a reconstruction filter.

    Parameters
    ----------
    scene : str or callable
        A name from :func:`scenes`, ``"cornell"`` (the path-traced Cornell box: linear RGB,
        ``(h, w, 3)``; every dimension of the sampler from 2 on feeds light transport), or
        ``f(x, y)`` on float64 arrays of pixel coordinates (the image covers [0, w] × [0, h],
        pixel centres at half-integers), returning ``(n,)`` or ``(n, channels)`` values.
    sampler : str
        A sampler of ``samplekit.samplers()``.
    spp : int
        Samples per pixel (rounded up to a power of two, with a warning, where the sampler needs one).
    filter : str or Filter
        The reconstruction filter.
    size : (int, int)
        Width and height.
    mode : {"splat", "importance"}
        ``splat``: each sample reaches every pixel within the filter's radius (Σ f L / Σ f);
        ``importance``: the film position is drawn from the filter, one pixel per sample, weight
        f/pdf (pbrt-v4).
    seed : int
        The sampler's seed; the same seed gives the same bits as the CLI.
    scene_options, sampler_options : dict, optional
        Options of the scene and of the sampler.
    memory_limit : int, optional
        The most bytes the image (and a callable's sample arrays) may take.

    Returns
    -------
    numpy.ndarray
        float32 ``(h, w)`` (or ``(h, w, channels)``), linear values.

    Raises
    ------
    ValueError
        An unknown scene, sampler or filter, a bad option or size, a callable returning NaN.

    Examples
    --------
    >>> img = render("zoneplate", sampler="zsobol", spp=16, size=(64, 64), seed=1)
    >>> img.shape, img.dtype.name
    ((64, 64), 'float32')
    >>> bool(compare(img, reference("zoneplate", (64, 64)))["psnr"] > 20)
    True
    >>> render(lambda x, y: 0.25 + 0 * x, size=(4, 2), spp=4).tolist()  # any f(x, y); Σ f L / Σ f
    [[0.25, 0.25, 0.25, 0.25], [0.25, 0.25, 0.25, 0.25]]

    References
    ----------
    .. [1] M. Pharr, W. Jakob and G. Humphreys, *Physically Based Rendering*, 4th ed., §5.4 and ch. 8.
    """
    film = _film(size, spp, sampler, sampler_options, seed, filter, mode, memory_limit)
    w, h = _size(size)
    if callable(scene):
        return _callable_render(film, scene, h, w)
    if not isinstance(scene, str):
        raise TypeError(f"scene must be a name or a callable f(x, y), got {type(scene).__name__}")
    return film.render(scene, dict(scene_options or {}))


def reference(scene: str | Callable = "zoneplate", size: Any = (512, 512), *, filter: Any = "mitchell",
              spp: int = 1024, scene_options: dict | None = None, memory_limit: int | None = None,
              return_kind: bool = False):
    """The converged image of a scene with a filter.

    Exact where the scene has a closed form (the zone plate and the checkerboard with any filter,
    the edge with the box filter); otherwise a splat render with jittered strata at ``spp``.

    Parameters
    ----------
    scene : str or callable
        As for :func:`render`.
    size : (int, int)
        Width and height.
    filter : str or Filter
        The reconstruction filter.
    spp : int
        Samples per pixel of a sampled reference.
    scene_options : dict, optional
        The scene's options.
    memory_limit : int, optional
        The most bytes the image may take.
    return_kind : bool
        Also return ``"exact"`` or ``"sampled"``.

    Returns
    -------
    numpy.ndarray or (numpy.ndarray, str)

    Examples
    --------
    >>> img, kind = reference("checkerboard", (16, 16), filter="box", return_kind=True)
    >>> kind, img.shape
    ('exact', (16, 16))
    """
    from . import DEFAULT_MEMORY_LIMIT, _count, _uint
    w, h = _size(size)
    limit = DEFAULT_MEMORY_LIMIT if memory_limit is None else _count("memory_limit", memory_limit)
    spp = _uint("spp", spp)
    if isinstance(scene, str) and scene == "cornell":
        # the shipped reference: 64x64, box filter, 2 x 16384 spp (RMS standard error 1.5e-4)
        f = _filter(filter)
        if (w, h) != (64, 64) or f.name != "box" or f.radius != 0.5:
            raise ValueError(f"the reference of scene 'cornell' is 64x64 with the box filter of radius 0.5; "
                             f"got size {w}x{h} and {f!r}")
        img = _samplekit.cornell_reference()
        return (img, "sampled") if return_kind else img
    if callable(scene):
        film = _film(size, spp, "stratified", None, 0x7265_6665_7265_6E63, filter, "splat", limit)
        img, kind = _callable_render(film, scene, h, w), "sampled"
    else:
        if not isinstance(scene, str):
            raise TypeError(f"scene must be a name or a callable f(x, y), got {type(scene).__name__}")
        img, kind, _ = _samplekit.reference(scene, dict(scene_options or {}), w, h, _filter(filter)._f,
                                            spp, limit)
    return (img, kind) if return_kind else img


def compare(image: Any, reference: Any) -> dict:
    """The mean squared error and PSNR of an image against a reference (values of peak 1).

    Parameters
    ----------
    image, reference : array_like
        Arrays of the same shape, finite.

    Returns
    -------
    dict
        ``{"mse": float, "psnr": float}`` (PSNR in dB; inf when equal).

    Raises
    ------
    ValueError
        Different shapes, NaN or infinite values.

    Examples
    --------
    >>> compare(np.zeros((2, 2)), np.full((2, 2), 0.1))["psnr"]
    20.0
    """
    from . import _real
    a, b = _real("image", image), _real("reference", reference)
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} and {b.shape}")
    for name, v in (("image", a), ("reference", b)):
        if not np.isfinite(v).all():
            raise ValueError(f"{name} has {np.count_nonzero(~np.isfinite(v))} NaN or infinite values")
    mse = float(np.mean((a - b) ** 2))
    return {"mse": mse, "psnr": float("inf") if mse == 0 else float(-10.0 * np.log10(mse))}


def resample(img: Any, size: Any = None, *, scale: float | None = None, filter: Any = "lanczos",
             space: str = "linear", edge: str = "clamp", alpha: bool = True,
             memory_limit: int | None = None) -> np.ndarray:
    """Resize an image with a separable reconstruction filter, widened by the scale when
    downsampling.

    Parameters
    ----------
    img : array_like
        ``(h, w)`` or ``(h, w, c)``: uint8 or uint16 (sRGB codes) or float (filtered as is).
    size : (int, int), optional
        The output's width and height.
    scale : float, optional
        Or a scale factor (give one of size and scale).
    filter : str or Filter
        The filter (default Lanczos-3).
    space : {"linear", "srgb"}
        For integer images: ``linear`` decodes sRGB, filters light and encodes; ``srgb`` filters
        the stored codes (what most tools do).
    edge : {"clamp", "wrap", "black", "renormalize"}
        Beyond the border; ``renormalize`` drops outside taps (Pillow's rule: with
        ``space="srgb"`` the result matches ``PIL.Image.resize`` within 1/255).
    alpha : bool
        The last channel of 2- and 4-channel images is alpha; colour is premultiplied while
        filtering.
    memory_limit : int, optional
        The most bytes the output and the intermediate may take.

    Returns
    -------
    numpy.ndarray
        The same dtype as ``img``.

    Raises
    ------
    ValueError
        A bad size, scale, space or edge.
    TypeError
        An unsupported dtype.
    MemoryError
        The output exceeds ``memory_limit``.

    Examples
    --------
    >>> ramp = np.array([[0.0, 0.25, 0.5, 0.75]] * 2, dtype=np.float32)
    >>> resample(ramp, (2, 1), filter="box").tolist()
    [[0.125, 0.625]]
    """
    from . import DEFAULT_MEMORY_LIMIT, _bool, _count
    arr = np.asarray(img)
    if np.iscomplexobj(arr):
        raise TypeError(f"img must be real, got a complex array ({arr.dtype})")
    if arr.ndim not in (2, 3):
        raise ValueError(f"img must have shape (h, w) or (h, w, c), got {arr.shape}")
    if arr.dtype.kind == "b" or arr.dtype.kind not in "uif" or arr.dtype.kind == "i":
        raise TypeError(f"img must be uint8, uint16 or float, got {arr.dtype}")
    flat = arr.ndim == 2
    if flat:
        arr = arr[:, :, None]
    h0, w0 = arr.shape[:2]
    if size is not None and scale is not None:
        raise ValueError("give size or scale, not both")
    if size is None:
        if scale is None:
            raise ValueError("give the output size (w, h) or a scale")
        if not isinstance(scale, (int, float, np.floating, np.integer)) or not np.isfinite(scale) or scale <= 0:
            raise ValueError(f"scale = {scale} is out of range: a positive number")
        size = (max(1, round(w0 * scale)), max(1, round(h0 * scale)))
    w, h = _size(size)
    if arr.dtype == np.uint8 or arr.dtype == np.uint16:
        src = np.ascontiguousarray(arr)
    elif arr.dtype.kind == "f":
        src = np.ascontiguousarray(arr, dtype=np.float32)
    else:
        raise TypeError(f"img must be uint8, uint16 or float, got {arr.dtype}")
    if not isinstance(space, str) or not isinstance(edge, str):
        raise TypeError("space and edge must be strings")
    limit = DEFAULT_MEMORY_LIMIT if memory_limit is None else _count("memory_limit", memory_limit)
    out = _samplekit.resample(src, w, h, _filter(filter)._f, space, edge, _bool("alpha", alpha), limit)
    if arr.dtype.kind == "f" and arr.dtype != np.float32:
        out = out.astype(arr.dtype)
    return out[:, :, 0] if flat else out


def filters() -> list[dict]:
    """Every reconstruction filter.

    Returns
    -------
    list of dict
        Per filter: ``name``, ``summary`` and ``options`` (``name``, ``type``, ``default``,
        ``range``, ``help``).

    Examples
    --------
    >>> [f["name"] for f in filters()][:3]
    ['box', 'triangle', 'gaussian']
    """
    return _samplekit.filters()


def scenes() -> list[dict]:
    """Every built-in test scene of :func:`render`: the image functions, then ``cornell`` (the
    path-traced Cornell box, RGB).

    Returns
    -------
    list of dict
        Per scene: ``name``, ``summary`` and ``options``.

    Examples
    --------
    >>> "zoneplate" in [s["name"] for s in scenes()]
    True
    """
    return _samplekit.scenes()


def theory(signal: str = "sine", frequency: float = 40.0, rate: int = 64, *, filter: Any = "sinc",
           jitter: bool = False, seed: Any = 0) -> dict:
    """The sampling-theory lab (pbrt's chapter 8.1): a signal sampled by a shah comb, its spectrum,
    aliasing and reconstruction.

    In 1D: a periodic signal on [0, 1) s (``sine``, ``chirp`` up to ``frequency`` Hz,
    ``square``) sampled at ``rate`` Hz (``jitter``: each sample uniform in its interval),
    reconstructed with ``filter`` (``sinc`` on regular samples: the ideal periodic sinc).
    ``signal="zoneplate"`` runs the 2D lab: cos(2π F |x − c|²) on the unit square sampled on the
    ``rate`` × ``rate`` lattice (rate ≤ 1024).

    Parameters
    ----------
    signal : {"sine", "chirp", "square", "zoneplate"}
    frequency : float
        The signal's frequency in Hz (the chirp's highest; the zone plate's F).
    rate : int
        Samples per unit.
    filter : str or Filter
        The reconstruction filter (``sinc``, or any of ``samplekit.filters()``).
    jitter : bool
        Jittered instead of regular samples: aliasing becomes noise.
    seed : int
        The jitter's seed.

    Returns
    -------
    dict
        1D: the numbers (``dominant_frequency`` of the reconstruction, ``expected_alias`` =
        |f − R round(f/R)|, ``rmse``, ``rmse_bandlimited``, ``alias_power_fraction``) and the
        curves (``t``, ``original``, ``reconstructed``, ``bandlimited``, ``sample_t``,
        ``sample_v``, ``spectrum_freq``, ``spectrum``: |S(ν)| of the samples on [−2R, 2R], with
        the replicas at multiples of R).
        2D: ``nyquist_radius`` R/(4F) (the half-width of the alias-free square), ``rmse`` and its
        split ``rmse_alias_free`` / ``rmse_aliased`` (None when a region is empty),
        ``phantom_centres`` c + R k / (2F) (k ≠ 0, inside the square) with their
        ``phantom_phases``, ``phantom_correlation`` (of the reconstruction with the first phantom
        zone plate: near 1 when the alias is coherent, near 0 with ``jitter``), and images:
        ``samples`` (R, R), ``positions`` (R·R, 2), ``original`` and ``reconstructed`` (M, M) on
        the points i/M, ``spectrum`` and ``sample_spectrum`` (2R, 2R) over [−R, R)².

    Raises
    ------
    ValueError
        An unknown signal or filter, a rate or frequency out of range.

    Examples
    --------
    >>> r = theory("sine", 40, 64, filter="sinc")
    >>> r["expected_alias"], round(float(r["dominant_frequency"]))  # 40 Hz at 64 Hz reads as 24 Hz
    (24.0, 24)

    References
    ----------
    .. [1] M. Pharr, W. Jakob and G. Humphreys, *Physically Based Rendering*, 4th ed., §8.1.
    """
    from . import _bool, _count, _seed
    if not isinstance(signal, str):
        raise TypeError(f"signal must be a str, got {type(signal).__name__}")
    if isinstance(frequency, bool) or not isinstance(frequency, (int, float, np.integer, np.floating)):
        raise TypeError(f"frequency must be a number, got {type(frequency).__name__}")
    rate = _count("rate", rate)
    if not 2 <= rate <= 65536:
        raise ValueError(f"rate = {rate} is out of range: 2..=65536 samples per second")
    return _samplekit.theory(signal, float(frequency), rate, _filter(filter)._f, _bool("jitter", jitter), _seed(seed))
