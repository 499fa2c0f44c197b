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
    """A reconstruction filter: ``Filter("mitchell", b=1/3, c=1/3, radius=2)``.

    Names and parameters are listed by :func:`filters`. ``evaluate(x, y)`` and
    ``evaluate_1d(x)`` work elementwise on arrays; ``integral`` is exact (closed form, or
    quadrature once at construction); ``sample(u)`` maps ``u`` of shape (n, 2) in [0, 1) to
    offsets drawn from ``|f|`` and weights ``f / pdf`` (negative on negative lobes), whose mean
    estimates ``integral``."""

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
        """f(x, y) = f1(x) f1(y), broadcasting ``x`` and ``y``."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        return self._f.evaluate(np.ascontiguousarray(x), np.ascontiguousarray(y))

    def evaluate_1d(self, x: Any) -> np.ndarray:
        """The separable factor f1(x)."""
        return self._f.evaluate_1d(np.ascontiguousarray(x, dtype=np.float64))

    def sample(self, u: Any) -> tuple[np.ndarray, np.ndarray]:
        """Importance samples: ``(offsets (n, 2), weights (n,))`` for ``u`` of shape (n, 2)."""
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
    """Render ``scene`` on the film: float32 ``(h, w)`` (or ``(h, w, channels)`` for a callable
    returning ``(n, channels)``), linear values.

    ``scene`` is a built-in name (:func:`scenes`) or a callable ``f(x, y)`` on float64 arrays of
    pixel coordinates (the image covers [0, w] x [0, h], pixel centres at half-integers). ``mode``
    is ``splat`` (each sample reaches every pixel in the filter radius) or ``importance`` (filter
    importance sampling, one pixel per sample). The same seed gives the same bits as the CLI."""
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
    """The converged image of ``scene`` with ``filter``: exact where the scene has a closed form
    (zoneplate and checkerboard with any filter, edge with the box filter), otherwise a splat
    render with the jittered ``stratified`` sampler at ``spp``. With ``return_kind`` also
    returns ``"exact"`` or ``"sampled"``."""
    from . import DEFAULT_MEMORY_LIMIT, _count, _uint
    w, h = _size(size)
    limit = DEFAULT_MEMORY_LIMIT if memory_limit is None else _count("memory_limit", memory_limit)
    spp = _uint("spp", spp)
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
    """``{"mse": ..., "psnr": ...}`` of ``image`` against ``reference`` (values of peak 1)."""
    from . import _real
    a, b = _real("image", image), _real("reference", reference)
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} and {b.shape}")
    for name, v in (("image", a), ("reference", b)):
        if not np.isfinite(v).all():
            raise ValueError(f"{name} has {np.count_nonzero(~np.isfinite(v))} NaN or infinite values")
    mse = float(np.mean((a - b) ** 2))
    return {"mse": mse, "psnr": float("inf") if mse == 0 else -10.0 * np.log10(mse)}


def resample(img: Any, size: Any = None, *, scale: float | None = None, filter: Any = "lanczos",
             space: str = "linear", edge: str = "clamp", alpha: bool = True,
             memory_limit: int | None = None) -> np.ndarray:
    """Resize an image array ``(h, w)`` or ``(h, w, c)`` to ``size = (w, h)`` (or by ``scale``)
    with a separable filter, widened by the scale when downsampling; the same dtype back.

    uint8 and uint16 arrays are sRGB codes: ``space="linear"`` decodes them, filters in linear
    light and encodes again; ``space="srgb"`` filters the stored values (what most tools do).
    float arrays are filtered as they are. ``edge`` is clamp, wrap, black or renormalize (taps
    outside dropped and the rest renormalized: Pillow's rule, with which ``space="srgb"``
    matches ``PIL.Image.resize``). With ``alpha``, the
    last channel of 2- and 4-channel images is alpha and colour is premultiplied while filtering."""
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
    """Every filter: name, summary, options (name, type, default, range, help)."""
    return _samplekit.filters()


def scenes() -> list[dict]:
    """Every test scene: name, summary, options."""
    return _samplekit.scenes()


def theory(signal: str = "sine", frequency: float = 40.0, rate: int = 64, *, filter: Any = "sinc",
           jitter: bool = False, seed: Any = 0) -> dict:
    """The sampling-theory lab: a periodic signal on [0, 1) s (``sine``, ``chirp`` up to
    ``frequency`` Hz, ``square``) sampled at ``rate`` Hz (``jitter``: each sample uniform in
    its interval), reconstructed with ``filter`` (``sinc`` on regular samples: the ideal
    periodic sinc). Returns the numbers (``dominant_frequency`` of the reconstruction,
    ``expected_alias`` = |f - R round(f/R)|, ``rmse``, ``rmse_bandlimited``,
    ``alias_power_fraction``) and the curves (``t``, ``original``, ``reconstructed``,
    ``bandlimited``, ``sample_t``, ``sample_v``, ``spectrum_freq``, ``spectrum``: |S(nu)| of
    the samples on [-2R, 2R], showing the replicas at multiples of R).

    ``signal="zoneplate"`` runs the 2D lab: cos(2 pi F |x - c|^2) on the unit square
    sampled on the ``rate`` x ``rate`` lattice (rate <= 1024). It returns ``nyquist_radius``
    R/(4F) (the half-width of the alias-free square), ``rmse`` and its split
    ``rmse_alias_free`` / ``rmse_aliased`` (None when a region is empty),
    ``phantom_centres`` c + R k / (2F) (k != 0, inside the square) with their
    ``phantom_phases``, ``phantom_correlation`` (of the reconstruction with the first
    phantom zone plate: near 1 when the alias is coherent, near 0 with ``jitter``), and
    images: ``samples`` (R, R), ``positions`` (R*R, 2), ``original`` and ``reconstructed``
    (M, M) on the points i/M, ``spectrum`` and ``sample_spectrum`` (2R, 2R) over the
    frequencies [-R, R)^2."""
    from . import _bool, _count, _seed
    if not isinstance(signal, str):
        raise TypeError(f"signal must be a str, got {type(signal).__name__}")
    if isinstance(frequency, bool) or not isinstance(frequency, (int, float, np.integer, np.floating)):
        raise TypeError(f"frequency must be a number, got {type(frequency).__name__}")
    rate = _count("rate", rate)
    if not 2 <= rate <= 65536:
        raise ValueError(f"rate = {rate} is out of range: 2..=65536 samples per second")
    return _samplekit.theory(signal, float(frequency), rate, _filter(filter)._f, _bool("jitter", jitter), _seed(seed))
