"""Drop-in replacements for the engines of ``scipy.stats.qmc``, backed by the Rust core.

``Sobol``, ``Halton``, ``LatinHypercube`` and ``PoissonDisk`` subclass
``scipy.stats.qmc.QMCEngine`` and take the same keywords (``d``, ``scramble``, ``bits``,
``strength``, ``radius``, ``hypersphere``, ``ncandidates``, ``l_bounds``, ``u_bounds``,
``optimization``, ``rng`` and the legacy ``seed``), have the same methods (``random``,
``random_base2``, ``integers``, ``reset``, ``fast_forward``, ``fill_space``) and raise the same
errors and warnings, so ``qmc.discrepancy``, ``qmc.scale`` and ``scipy.integrate.qmc_quad``
accept them. Differences, all deliberate:

* unscrambled ``Sobol`` and ``Halton`` return scipy's points in scipy's order (Gray-code order
  for Sobol'); scrambled ones are different random draws of the same randomizations
  (``scramble=True`` is LMS + digital shift for Sobol', random digit permutations for Halton).
  ``scramble`` also takes a samplekit kind name ("owen", "owen-exact", "shift", ...);
* ``PoissonDisk.fill_space()`` returns a *maximal* set (no point of the domain is farther
  than ``radius`` from a sample); ``random(n)`` returns the first ``n`` points of it;
  ``d`` is limited to 1..6;
* ``Halton`` supports up to 10,000 dimensions (the prime table).

``discrepancy``, ``update_discrepancy`` and ``geometric_discrepancy`` have scipy's signatures,
conventions (CD/WD/MD squared, L2-star its root), checks and messages, computed by the core
(vectorised, compensated sums; ``workers`` threads). ``geometric_discrepancy`` with a metric
other than ``"euclidean"`` is passed on to scipy.

Engines for the other samplekit patterns (``Kronecker``, ``PMJ02``, ``Hammersley``, ``CMJ``,
``Stratified``, ``Lattice``) follow the same protocol. scipy is needed by this module only.
"""

from __future__ import annotations

import numbers
import os
import warnings
from typing import Any

import numpy as np

try:
    from scipy.stats import qmc as _scipy_qmc
    from scipy.stats.qmc import QMCEngine, scale
    from scipy.stats.qmc import geometric_discrepancy as _scipy_geometric_discrepancy
except ImportError as exc:  # pragma: no cover - exercised only without scipy
    raise ImportError("samplekit.qmc needs scipy (pip install 'samplekit[qmc]')") from exc

try:  # scipy >= 1.15: accept both `rng=` and the legacy `seed=` exactly as scipy does
    from scipy._lib._util import _transition_to_rng
except ImportError:  # pragma: no cover
    def _transition_to_rng(*_a, **_k):
        return lambda f: f

from . import _samplekit
from . import _bool
from . import metrics as _metrics

__all__ = ["QMCEngine", "Sobol", "Halton", "LatinHypercube", "PoissonDisk", "Kronecker", "PMJ02",
           "Hammersley", "CMJ", "Stratified", "Lattice", "discrepancy", "update_discrepancy",
           "geometric_discrepancy", "scale"]

_LIMIT = _samplekit.DEFAULT_MEMORY_LIMIT

_L2 = {"CD": "cd", "WD": "wd", "MD": "md", "L2-star": "l2star"}


def _ensure_in_unit_hypercube(sample: Any) -> np.ndarray:
    sample = np.asarray(sample, dtype=np.float64, order="C")
    if not sample.ndim == 2:
        raise ValueError("Sample is not a 2D array")
    if (sample.max() > 1.) or (sample.min() < 0.):
        raise ValueError("Sample is not in unit hypercube")
    return sample


def _validate_workers(workers: Any = 1) -> int:
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)):
        raise TypeError(f"workers must be an integer, got {type(workers).__name__}")
    workers = int(workers)
    if workers == -1:
        workers = os.cpu_count()
        if workers is None:  # pragma: no cover
            raise NotImplementedError("Cannot determine the number of cpus using os.cpu_count(), "
                                      "cannot use -1 for the number of workers")
    elif workers <= 0:  # scipy's message
        raise ValueError(f"Invalid number of workers: {workers}, must be -1 or > 0")
    elif workers > _samplekit.MAX_THREADS:
        raise ValueError(f"Invalid number of workers: {workers}, must be -1 or in 1..={_samplekit.MAX_THREADS}")
    return workers


def discrepancy(sample: Any, *, iterative: bool = False, method: str = "CD", workers: int = 1) -> float:
    """``scipy.stats.qmc.discrepancy``: an L2 discrepancy with scipy's conventions.

    Parameters
    ----------
    sample : array_like
        ``(n, d)`` points in [0, 1]^d.
    iterative : bool
        Divide by n + 1 (the starting value for :func:`update_discrepancy`).
    method : {"CD", "WD", "MD", "L2-star"}
        CD, WD and MD are returned squared, L2-star as its root (scipy's mixed convention;
        ``samplekit.metrics.discrepancy`` returns every one as D).
    workers : int
        Threads: -1 for every core.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Points outside the unit hypercube, an unknown method (scipy's messages).

    Examples
    --------
    >>> round(discrepancy(np.array([[0.25]]), method="L2-star") ** 2, 15)
    0.145833333333333

    References
    ----------
    .. [1] F. J. Hickernell, "A generalized discrepancy and quadrature error bound", Math. Comp. 67
       (1998).
    """
    sample = _ensure_in_unit_hypercube(sample)
    # -1 (every core) runs on the core's shared thread pool
    workers = -1 if workers == -1 else _validate_workers(workers)
    if method not in _L2:
        raise ValueError(f"{method!r} is not a valid method. It must be one of {set(_L2)!r}")
    kind = _L2[method]
    return _samplekit.l2_discrepancy(sample, kind, "auto", kind != "l2star", _bool("iterative", iterative), workers)


def update_discrepancy(x_new: Any, sample: Any, initial_disc: float) -> float:
    """``scipy.stats.qmc.update_discrepancy``: the centered discrepancy after adding one point, in
    O(n d).

    Parameters
    ----------
    x_new : array_like
        The new point, ``(d,)``.
    sample : array_like
        The ``(n, d)`` points before it.
    initial_disc : float
        ``discrepancy(sample, iterative=True)``.

    Returns
    -------
    float

    Examples
    --------
    >>> s = np.array([[0.2, 0.3], [0.7, 0.6]])
    >>> d0 = discrepancy(s, iterative=True)
    >>> x = np.array([0.45, 0.9])
    >>> bool(abs(update_discrepancy(x, s, d0) - discrepancy(np.vstack([s, x]))) < 1e-15)
    True
    """
    sample = np.asarray(sample, dtype=np.float64, order="C")
    x_new = np.asarray(x_new, dtype=np.float64, order="C")
    if not sample.ndim == 2:
        raise ValueError('Sample is not a 2D array')
    if (sample.max() > 1.) or (sample.min() < 0.):
        raise ValueError('Sample is not in unit hypercube')
    if not x_new.ndim == 1:
        raise ValueError('x_new is not a 1D array')
    if not (np.all(x_new >= 0) and np.all(x_new <= 1)):
        raise ValueError('x_new is not in unit hypercube')
    if x_new.shape[0] != sample.shape[1]:
        raise ValueError("x_new and sample must be broadcastable")
    return _samplekit.update_centered(x_new.tolist(), sample, float(initial_disc))


def geometric_discrepancy(sample: Any, method: str = "mindist", metric: str = "euclidean") -> float:
    """``scipy.stats.qmc.geometric_discrepancy``: the minimum distance or the mean edge of the
    minimum spanning tree.

    Parameters
    ----------
    sample : array_like
        ``(n, d)`` points, n ≥ 2.
    method : {"mindist", "mst"}
    metric : str
        ``euclidean`` is computed by the core (an O(n) grid search for mindist); other metrics
        by scipy.

    Returns
    -------
    float

    Examples
    --------
    >>> geometric_discrepancy(np.array([[0.0, 0.0], [0.0, 0.5], [0.5, 0.5]]), method="mst")
    0.5
    """
    if metric != "euclidean":
        return _scipy_geometric_discrepancy(sample, method=method, metric=metric)
    sample = _ensure_in_unit_hypercube(sample)
    if sample.shape[0] < 2:
        raise ValueError("Sample must contain at least two points")
    if method not in ("mindist", "mst"):
        raise ValueError(f"{method!r} is not a valid method. It must be one of {{'mindist', 'mst'}}")
    m = _metrics.evaluate("mindist", sample)
    if m["duplicates"]:
        warnings.warn("Sample contains duplicate points.", stacklevel=2)
    if method == "mindist":
        return m["distance"]
    return _metrics.evaluate("mst", sample).value


def _draw_seed(rng) -> int:
    """A 64-bit core seed drawn from the engine's Generator (or legacy RandomState)."""
    draw = rng.integers if hasattr(rng, "integers") else rng.randint
    return int(draw(0, 2**64, dtype=np.uint64))


def _check_n(n: Any) -> int:
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, numbers.Integral):
        raise TypeError(f"n must be an integer, got {type(n).__name__}")
    n = int(n)
    if n < 0:
        raise ValueError(f"n = {n} is out of range: at least 0")
    return n


class _CoreEngine(QMCEngine):
    """An engine whose points come from ``samplekit.generate``.

    Sequences continue where the last call stopped (``start = num_generated``); sets draw a
    fresh independent set of ``n`` points on each call, as scipy's LatinHypercube does.
    """

    _pattern: str = ""
    _sequence: bool = True

    def _setup(self, **options: Any) -> None:
        self._options = {k: v for k, v in options.items() if v is not None}
        self._seed = _draw_seed(self.rng)

    def _core(self, n: int, start: int, seed: int) -> np.ndarray:
        if self.d == 0:
            return np.empty((n, 0))
        return _samplekit.generate(self._pattern, n, self.d, seed, start, self._options, _LIMIT)

    def _random(self, n: int = 1, *, workers: int = 1) -> np.ndarray:
        n = _check_n(n)
        if self._sequence:
            return self._core(n, self.num_generated, self._seed)
        return self._core(n, 0, _draw_seed(self.rng))

    def reset(self):
        super().reset()
        self._seed = _draw_seed(self.rng)
        return self

    def fast_forward(self, n: int):
        n = _check_n(n)
        if self._sequence:
            self.num_generated += n
        else:
            self.random(n)
        return self


class Sobol(_CoreEngine):
    """The Sobol' sequence with Joe–Kuo 6.21201 direction numbers: ``scipy.stats.qmc.Sobol``'s
    drop-in.

    Parameters
    ----------
    d : int
        Dimension, 1..=21201.
    scramble : bool or str
        True: LMS + digital shift, as scipy; or a samplekit kind (``owen``, ``owen-exact``,
        ``shift``, ``none``).
    bits : int, optional
        32 or 64.
    rng, seed : optional
        scipy's ``rng`` (or the legacy ``seed``).
    optimization : optional
        As scipy.

    Examples
    --------
    >>> Sobol(2, scramble=False).random(4).tolist()  # scipy's points, in scipy's Gray-code order
    [[0.0, 0.0], [0.5, 0.5], [0.75, 0.25], [0.25, 0.75]]
    >>> Sobol(3, rng=1).random_base2(10).shape
    (1024, 3)

    References
    ----------
    .. [1] S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better two-dimensional
       projections", SIAM J. Sci. Comput. 30 (2008).
    """

    MAXDIM: int = _samplekit.SOBOL_MAX_DIM
    _pattern = "sobol"

    @_transition_to_rng("seed", replace_doc=False)
    def __init__(self, d, *, scramble=True, bits=None, rng=None, optimization=None):
        self._init_quad = {"d": d, "scramble": True, "bits": bits, "optimization": optimization}
        super()._initialize(d=d, optimization=optimization, rng=rng)
        if d > self.MAXDIM:
            raise ValueError(f"Maximum supported dimensionality is {self.MAXDIM}.")
        self.bits = 30 if bits is None else bits
        if not isinstance(self.bits, numbers.Integral) or isinstance(self.bits, bool):
            raise TypeError(f"bits must be an integer, got {type(self.bits).__name__}")
        if self.bits > 64:
            raise ValueError("Maximum supported 'bits' is 64")
        if self.bits < 1:
            raise ValueError(f"bits = {self.bits} is out of range: 1..=64")
        self.scramble = scramble
        if isinstance(scramble, str):
            kind = scramble
        else:
            kind = "lms" if scramble else "none"
        self.maxn = 2**self.bits
        self._setup(scramble=kind, bits=int(self.bits), order="gray")

    def _random(self, n=1, *, workers=1):
        n = _check_n(n)
        if n == 0:
            return np.empty((0, self.d))
        total_n = self.num_generated + n
        if total_n > self.maxn:
            msg = (
                f"At most 2**{self.bits}={self.maxn} distinct points can be "
                f"generated. {self.num_generated} points have been previously "
                f"generated, then: n={self.num_generated}+{n}={total_n}. "
            )
            if self.bits != 64:
                msg += "Consider increasing `bits`."
            raise ValueError(msg)
        if self.num_generated == 0 and (n & (n - 1)) != 0:
            warnings.warn("The balance properties of Sobol' points require n to be a power of 2.", stacklevel=3)
        return self._core(n, self.num_generated, self._seed)

    def random_base2(self, m):
        """The next 2^m points; the total drawn must stay a power of two.

        Parameters
        ----------
        m : int

        Returns
        -------
        numpy.ndarray
            ``(2**m, d)``.

        Raises
        ------
        ValueError
            When the total would not be a power of two (scipy's message).
        """
        n = 2**m
        total_n = self.num_generated + n
        if not (total_n & (total_n - 1) == 0):
            raise ValueError("The balance properties of Sobol' points require "
                             f"n to be a power of 2. {self.num_generated} points "
                             "have been previously generated, then: "
                             f"n={self.num_generated}+2**{m}={total_n}. "
                             "If you still want to do this, the function "
                             "'Sobol.random()' can be used.")
        return self.random(n)


class Halton(_CoreEngine):
    """The Halton sequence: ``scipy.stats.qmc.Halton``'s drop-in, up to 10,000 dimensions.

    Parameters
    ----------
    d : int
    scramble : bool or str
        True: random digit permutations; or ``owen`` (Kensler's chained permutations), ``none``.
    rng, seed, optimization : optional
        As scipy.

    Examples
    --------
    >>> Halton(2, scramble=False).random(3).tolist()
    [[0.0, 0.0], [0.5, 0.3333333333333333], [0.25, 0.6666666666666666]]
    """

    _pattern = "halton"

    @_transition_to_rng("seed", replace_doc=False)
    def __init__(self, d, *, scramble=True, optimization=None, rng=None):
        self._init_quad = {"d": d, "scramble": True, "optimization": optimization}
        super()._initialize(d=d, optimization=optimization, rng=rng)
        if d > _samplekit.PRIME_COUNT:
            raise ValueError(f"d = {d} is out of range: 1..={_samplekit.PRIME_COUNT} for halton (the prime table)")
        self.scramble = scramble
        kind = scramble if isinstance(scramble, str) else ("permute" if scramble else "none")
        self._setup(scramble=kind)

    def _core(self, n: int, start: int, seed: int) -> np.ndarray:
        if self._options.get("scramble") != "none" or self.d == 0:
            return super()._core(n, start, seed)
        # unscrambled: scipy's float recurrence, bit for bit (the core's radical inverse rounds
        # the exact value once, an ulp away in about a third of the values)
        return _samplekit.halton_digit_sums(n, self.d, start, _LIMIT)


class LatinHypercube(_CoreEngine):
    """Latin hypercube sampling: ``scipy.stats.qmc.LatinHypercube``'s drop-in.

    Parameters
    ----------
    d : int
    scramble : bool
        False centres each point in its cell.
    strength : {1, 2}
        2: an orthogonal-array LHS (n = p² for a prime p).
    rng, seed, optimization : optional
        As scipy.

    Examples
    --------
    >>> x = LatinHypercube(2, scramble=False, rng=1).random(4)
    >>> sorted(x[:, 0].tolist())
    [0.125, 0.375, 0.625, 0.875]
    """

    _pattern = "lhs"
    _sequence = False

    @_transition_to_rng("seed", replace_doc=False)
    def __init__(self, d, *, scramble=True, strength=1, optimization=None, rng=None):
        self._init_quad = {"d": d, "scramble": True, "strength": strength, "optimization": optimization}
        super()._initialize(d=d, rng=rng, optimization=optimization)
        if strength not in (1, 2):
            raise ValueError(f"{strength!r} is not a valid strength. It must be one of {set((1, 2))!r}")
        self.scramble = scramble
        self.strength = strength
        self._setup(centered=not scramble, strength=int(strength))

    def _random(self, n=1, *, workers=1):
        n = _check_n(n)
        if self.strength == 2:
            p = int(np.sqrt(n))
            from scipy.stats._qmc import primes_from_2_to
            primes = primes_from_2_to(p + 1)
            if p not in primes or n != p * p:
                raise ValueError("n is not the square of a prime number. Close"
                                 f" values are {primes[-2:]**2}")
            if self.d > p + 1:
                raise ValueError("n is too small for d. Must be n > (d-1)**2")
        return self._core(n, 0, _draw_seed(self.rng))


class PoissonDisk(QMCEngine):
    """Maximal Poisson disk sampling: ``scipy.stats.qmc.PoissonDisk``'s drop-in (d in 1..=6).

    Unlike scipy's, :meth:`fill_space` returns a maximal set: no point of the domain is farther
    than ``radius`` from a sample, and no two samples are closer than ``radius``.

    Parameters
    ----------
    d : int
    radius : float
    hypersphere : {"volume", "surface"}
    ncandidates : int
    rng, seed, optimization, l_bounds, u_bounds : optional
        As scipy.

    Examples
    --------
    >>> e = PoissonDisk(2, radius=0.1, rng=1)
    >>> x = e.fill_space()
    >>> d = np.sqrt(((x[:, None] - x[None]) ** 2).sum(-1)) + 2 * np.eye(len(x))
    >>> bool(d.min() >= 0.1)
    True

    References
    ----------
    .. [1] R. Bridson, "Fast Poisson disk sampling in arbitrary dimensions", SIGGRAPH sketches
       2007.
    .. [2] M. S. Ebeida et al., "A simple algorithm for maximal Poisson-disk sampling in high
       dimensions", Computer Graphics Forum 31 (2012).
    """

    @_transition_to_rng("seed", replace_doc=False)
    def __init__(self, d, *, radius=0.05, hypersphere="volume", ncandidates=30, optimization=None,
                 rng=None, l_bounds=None, u_bounds=None):
        self._init_quad = {"d": d, "radius": radius, "hypersphere": hypersphere,
                           "ncandidates": ncandidates, "optimization": optimization}
        super()._initialize(d=d, optimization=optimization, rng=rng)
        if hypersphere not in ("volume", "surface"):
            raise ValueError(f"{hypersphere!r} is not a valid hypersphere sampling"
                             f" method. It must be one of {set(('volume', 'surface'))!r}")
        self.hypersphere = hypersphere
        if not isinstance(radius, numbers.Real) or isinstance(radius, bool):
            raise TypeError(f"radius must be a number, got {type(radius).__name__}")
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"radius = {radius} is out of range: a finite number > 0")
        self.radius = float(radius)
        self.radius_squared = self.radius**2
        self.ncandidates = ncandidates
        if u_bounds is None:
            u_bounds = np.ones(d)
        if l_bounds is None:
            l_bounds = np.zeros(d)
        from scipy.stats._qmc import _validate_bounds
        self.l_bounds, self.u_bounds = _validate_bounds(l_bounds=l_bounds, u_bounds=u_bounds, d=int(d))
        if d > 6:
            raise ValueError(f"d = {d} is out of range: 1..=6 for PoissonDisk")
        self._seed = _draw_seed(self.rng)
        self._pool = None
        self._pos = 0

    def _maximal(self) -> np.ndarray:
        if self._pool is None:
            if self.d == 0:
                self._pool = np.empty((0, 0))
            else:
                self._pool = _samplekit.poisson(
                    self.radius, [float(x) for x in self.l_bounds], [float(x) for x in self.u_bounds],
                    self._seed, False, int(self.ncandidates), self.hypersphere == "surface", True, None, _LIMIT)
        return self._pool

    def _random(self, n=1, *, workers=1):
        if self.d == 0:  # as scipy: n empty rows
            return np.empty((_check_n(n), 0))
        pool = self._maximal()
        n = min(_check_n(n), len(pool) - self._pos)
        out = pool[self._pos:self._pos + n].copy()
        self._pos += n
        return out

    def random(self, n=1, *, workers=1):
        sample = self._random(n, workers=workers)
        if self.optimization_method is not None:
            sample = self.optimization_method(sample)
        self.num_generated += len(sample)
        return sample

    def fill_space(self) -> np.ndarray:
        """The rest of the maximal Poisson disk set (all of it on a fresh engine).

        Returns
        -------
        numpy.ndarray
            ``(k, d)``.
        """
        return self.random(len(self._maximal()) - self._pos)

    def reset(self):
        super().reset()
        self._seed = _draw_seed(self.rng)
        self._pool = None
        self._pos = 0
        return self


def _engine(name: str, pattern: str, sequence: bool, doc: str, **fixed: Any) -> type:
    def __init__(self, d, *, optimization=None, rng=None, seed=None, **options):
        if seed is not None:
            if rng is not None:
                raise TypeError("pass either rng or the legacy seed, not both")
            rng = seed
        self._init_quad = {"d": d, "optimization": optimization, **options}
        QMCEngine._initialize(self, d=d, optimization=optimization, rng=rng)
        self._setup(**fixed, **options)

    return type(name, (_CoreEngine,), {"__init__": __init__, "_pattern": pattern, "_sequence": sequence,
                                       "__doc__": doc, "__module__": __name__, "__qualname__": name})


def _doc(summary: str, pattern: str, example: str, reference: str) -> str:
    return f"""{summary}

    Parameters
    ----------
    d : int
    rng, seed, optimization : optional
        As scipy's engines.
    **options
        The options of ``samplekit.generate("{pattern}", ...)`` (``samplekit.patterns()``).

    Examples
    --------
    {example}

    References
    ----------
    .. [1] {reference}
    """


Kronecker = _engine("Kronecker", "kronecker", True, _doc(
    "The Kronecker (R_d) sequence, a Cranley–Patterson shift per engine.", "kronecker",
    ">>> Kronecker(2, rng=1).random(8).shape\n    (8, 2)",
    "M. Roberts, \"The unreasonable effectiveness of quasirandom sequences\" (2018)."))
PMJ02 = _engine("PMJ02", "pmj02", True, _doc(
    "The progressive multi-jittered (0,2) sequence: every power-of-two prefix is a (0, m, 2)-net.", "pmj02",
    ">>> from samplekit import metrics\n    >>> metrics.t_value(PMJ02(2, rng=1).random(256))\n    0",
    "P. Christensen, A. Kensler and C. Kilpatrick, \"Progressive multi-jittered sample sequences\", EGSR 2018."))
Hammersley = _engine("Hammersley", "hammersley", False, _doc(
    "The Hammersley set (i/n, Halton): a fresh set per call.", "hammersley",
    ">>> Hammersley(2, scramble=\"none\").random(4)[:, 0].tolist()\n    [0.0, 0.25, 0.5, 0.75]",
    "J. M. Hammersley, \"Monte Carlo methods for solving multivariable problems\", Ann. NY Acad. Sci. 86 (1960)."))
CMJ = _engine("CMJ", "cmj", False, _doc(
    "The correlated multi-jittered set: a fresh set per call.", "cmj",
    ">>> CMJ(2, rng=1).random(16).shape\n    (16, 2)",
    "A. Kensler, \"Correlated multi-jittered sampling\", Pixar Technical Memo 13-01 (2013)."))
Stratified = _engine("Stratified", "stratified", False, _doc(
    "A jittered grid (strata, jitter, padding): a fresh set per call.", "stratified",
    ">>> x = Stratified(2, rng=1).random(16)\n    >>> sorted(np.floor(x[:, 0] * 4).tolist()) == sorted([0.0, 1.0, 2.0, 3.0] * 4)\n    True",
    "R. L. Cook, \"Stochastic sampling in computer graphics\", ACM TOG 5(1) (1986)."))


class Lattice(_CoreEngine):
    """Rank-1 lattice engine.

    By default the extensible lattice sequence (embedded CBC, weights j^-2): ``random(n)``
    continues the sequence and every power-of-two prefix is a lattice, as Sobol' prefixes are
    nets.

    Parameters
    ----------
    d : int
    scramble : bool
        A random Cranley–Patterson shift drawn from ``rng`` (default True).
    baker : bool
        The baker's (tent) transform, for non-periodic integrands.
    construction : {"cbc", "korobov", "fibonacci"}, optional
        Build a rule for the n of each call instead (a fresh shift per call, as scipy's
        LatinHypercube draws a fresh set).
    generator : sequence of int, optional
        A given generating vector.
    weights, weight_decay, alpha : optional
        The figure of merit of ``cbc`` and ``korobov``.
    rng, seed, optimization : optional
        As scipy.

    Examples
    --------
    >>> x = Lattice(2, scramble=False).random(4)
    >>> x.tolist()[:2]
    [[0.0, 0.0], [0.5, 0.5]]

    References
    ----------
    .. [1] D. Nuyens and R. Cools, "Fast algorithms for component-by-component construction of
       rank-1 lattice rules in shift-invariant reproducing kernel Hilbert spaces", Math. Comp. 75
       (2006).
    """

    _pattern = "lattice"

    @_transition_to_rng("seed", replace_doc=False)
    def __init__(self, d, *, scramble=True, baker=False, construction=None, generator=None,
                 weights=None, weight_decay=None, alpha=None, optimization=None, rng=None):
        self._init_quad = {"d": d, "scramble": True, "baker": baker, "construction": construction,
                           "generator": generator, "weights": weights, "weight_decay": weight_decay,
                           "alpha": alpha, "optimization": optimization}
        super()._initialize(d=d, optimization=optimization, rng=rng)
        self.scramble = _bool("scramble", scramble)
        self.baker = _bool("baker", baker)
        if construction is not None and d > 0:
            # the core's registry checks the name (an empty rule builds nothing)
            _samplekit.generate("lattice", 0, d, 0, 0, {"construction": construction}, _LIMIT)
        self._sequence = generator is None and construction in (None, "sequence")
        self._setup(shift=self.scramble, baker=self.baker, construction=construction,
                    generator=None if generator is None else np.asarray(generator).tolist(),
                    weights=None if weights is None else np.asarray(weights).tolist(),
                    weight_decay=weight_decay, alpha=alpha)
        if self._sequence:
            # check the options once, now, rather than on the first call
            self._core(0, 0, self._seed)

# Keep the scipy module reachable for users who want the originals side by side.
scipy_qmc = _scipy_qmc
