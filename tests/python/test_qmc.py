"""samplekit.qmc engines as drop-in replacements for scipy.stats.qmc."""

import warnings

import numpy as np
import pytest
from scipy.integrate import qmc_quad
from scipy.stats import qmc as sq

import samplekit
from samplekit import qmc


@pytest.mark.parametrize("d", [1, 2, 40, 1111, 21201])
def test_unscrambled_sobol_equals_scipy_bit_for_bit(d):
    ours = qmc.Sobol(d, scramble=False).random(1024)
    theirs = sq.Sobol(d, scramble=False).random(1024)
    assert ours.dtype == theirs.dtype
    assert np.array_equal(ours, theirs)


@pytest.mark.parametrize("bits", [10, 30, 32, 40, 53])
def test_unscrambled_sobol_equals_scipy_for_bits_and_continuation(bits):
    a, b = qmc.Sobol(7, scramble=False, bits=bits), sq.Sobol(7, scramble=False, bits=bits)
    for n in [1, 3, 60, 192]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            assert np.array_equal(a.random(n), b.random(n))
    a.reset(); b.reset()
    if bits <= 32:  # scipy 1.17's fast_forward fails for bits > 32 (uint32 buffer); use random
        b.fast_forward(100)
    else:
        b.random(100)
    a.fast_forward(100)
    assert np.array_equal(a.random(28), b.random(28))


def test_unscrambled_halton_equals_scipy():
    for d in [1, 2, 8, 100]:
        ours = qmc.Halton(d, scramble=False).random(2000)
        theirs = sq.Halton(d, scramble=False).random(2000)
        assert np.max(np.abs(ours - theirs)) <= 1e-15
    a, b = qmc.Halton(3, scramble=False), sq.Halton(3, scramble=False)
    a.random(10); b.random(10)
    assert np.max(np.abs(a.random(5) - b.random(5))) <= 1e-15


def test_engines_are_qmcengines_and_scipy_functions_accept_them():
    engines = [qmc.Sobol(3, seed=1), qmc.Halton(3, seed=1), qmc.LatinHypercube(3, seed=1),
               qmc.Kronecker(3, seed=1), qmc.PMJ02(3, seed=1), qmc.Hammersley(3, seed=1),
               qmc.CMJ(3, seed=1), qmc.Lattice(3, seed=1)]
    for e in engines:
        assert isinstance(e, sq.QMCEngine)
        x = e.random(64)
        assert x.shape == (64, 3) and np.all((x >= 0) & (x < 1))
        assert sq.discrepancy(x) < 0.02
        y = sq.scale(x, [-1, 0, 2], [1, 5, 3])
        assert y.shape == (64, 3)
        ints = e.integers(l_bounds=[0, 0, 0], u_bounds=[4, 5, 6], n=16)
        assert ints.dtype.kind == "i" and ints.shape == (16, 3)
    res = qmc_quad(lambda x: np.prod(x, axis=0), [0, 0], [1, 1], qrng=qmc.Sobol(2, seed=3))
    assert abs(res.integral - 0.25) < 5 * res.standard_error + 1e-6
    res = qmc_quad(lambda x: np.prod(x, axis=0), [0, 0], [1, 1], qrng=qmc.Halton(2, seed=3))
    assert abs(res.integral - 0.25) < 5 * res.standard_error + 1e-6


def test_seed_rng_reset_and_fast_forward():
    a = qmc.Sobol(4, rng=np.random.default_rng(5))
    b = qmc.Sobol(4, rng=np.random.default_rng(5))
    first = a.random(64)
    assert np.array_equal(first, b.random(64))
    rest = a.random(64)
    a.reset()
    assert np.array_equal(a.random(128), np.vstack([first, rest]))
    a.reset().fast_forward(64)
    assert np.array_equal(a.random(64), rest)
    assert a.num_generated == 128
    s1, s2 = qmc.Halton(2, seed=9).random(8), qmc.Halton(2, seed=9).random(8)
    assert np.array_equal(s1, s2)
    assert not np.array_equal(qmc.Halton(2, seed=10).random(8), s1)
    # LatinHypercube draws a fresh set per call, reproducibly after reset
    lhs = qmc.LatinHypercube(2, rng=3)
    x1, x2 = lhs.random(10), lhs.random(10)
    assert not np.array_equal(x1, x2)
    lhs.reset()
    assert np.array_equal(lhs.random(10), x1)


def test_legacy_randomstate_seed_and_empty_shapes_like_scipy():
    for ours, theirs in [(qmc.Sobol, sq.Sobol), (qmc.Halton, sq.Halton), (qmc.LatinHypercube, sq.LatinHypercube)]:
        a = ours(3, seed=np.random.RandomState(5)).random(8)
        b = ours(3, seed=np.random.RandomState(5)).random(8)
        assert np.array_equal(a, b) and a.shape == theirs(3, seed=np.random.RandomState(5)).random(8).shape
        assert ours(0, seed=1).random(4).shape == theirs(0, seed=1).random(4).shape == (4, 0)
        assert ours(2, seed=1).random(0).shape == (0, 2)


def test_sobol_errors_and_warnings_match_scipy():
    for cls in (qmc.Sobol, sq.Sobol):
        with pytest.raises(ValueError, match="Maximum supported dimensionality is 21201."):
            cls(21202)
        with pytest.raises(ValueError, match="Maximum supported 'bits' is 64"):
            cls(2, bits=65)
        with pytest.warns(UserWarning, match="The balance properties of Sobol' points require n to be a power of 2."):
            cls(2, seed=1).random(10)
        e = cls(2, bits=3, seed=1)
        e.random(8)
        with pytest.raises(ValueError, match=r"At most 2\*\*3=8 distinct points can be generated. 8 points have been previously generated, then: n=8\+1=9. Consider increasing `bits`."):
            e.random(1)
        e = cls(2, seed=1)
        e.random_base2(2)
        with pytest.raises(ValueError, match=r"n=4\+2\*\*1=6"):
            e.random_base2(1)
        with pytest.raises(ValueError, match="d must be a non-negative integer value"):
            cls(-1)


def test_lhs_strength_two_and_errors_match_scipy():
    x = qmc.LatinHypercube(6, strength=2, seed=1).random(49)
    for j in range(6):
        assert sorted((x[:, j] * 49).astype(int)) == list(range(49))
    for a in range(6):
        for b in range(a + 1, 6):
            cells = {(int(u * 7), int(v * 7)) for u, v in x[:, [a, b]]}
            assert len(cells) == 49
    for cls in (qmc.LatinHypercube, sq.LatinHypercube):
        with pytest.raises(ValueError, match=r"3 is not a valid strength. It must be one of \{1, 2\}"):
            cls(2, strength=3)
        with pytest.raises(ValueError, match="n is not the square of a prime number. Close values are"):
            cls(2, strength=2, seed=1).random(50)
        with pytest.raises(ValueError, match=r"n is too small for d. Must be n > \(d-1\)\*\*2"):
            cls(5, strength=2, seed=1).random(9)
    centred = qmc.LatinHypercube(3, scramble=False, seed=2).random(20)
    assert np.allclose((centred * 20) % 1, 0.5)


def test_poissondisk_fill_space_is_maximal_and_matches_scipy_api():
    from scipy.spatial import cKDTree
    from scipy.spatial.distance import pdist
    r = 0.05
    eng = qmc.PoissonDisk(2, radius=r, seed=4)
    full = eng.fill_space()
    assert pdist(full).min() >= r
    g = (np.arange(400) + 0.5) / 400
    probes = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    assert cKDTree(full).query(probes)[0].max() <= r
    scipy_full = sq.PoissonDisk(2, radius=r, seed=4).fill_space()
    assert cKDTree(scipy_full).query(probes)[0].max() > r  # scipy leaves gaps
    assert len(full) > len(scipy_full)
    eng.reset()
    head = eng.random(100)
    assert np.array_equal(head, full[:100])
    assert np.array_equal(eng.fill_space(), full[100:])
    # bounds: radius in the scaled space, points inside the box
    b = qmc.PoissonDisk(2, radius=0.5, l_bounds=[0, 0], u_bounds=[10, 4], seed=1).fill_space()
    assert np.all(b >= [0, 0]) and np.all(b < [10, 4]) and pdist(b).min() >= 0.5
    with pytest.raises(ValueError, match="'cube' is not a valid hypersphere sampling method"):
        qmc.PoissonDisk(2, hypersphere="cube")
    with pytest.raises(ValueError, match="Bounds are not consistent"):
        qmc.PoissonDisk(2, l_bounds=[1, 1], u_bounds=[0, 2])
    with pytest.raises(ValueError, match="radius = -1 is out of range"):
        qmc.PoissonDisk(2, radius=-1)


def test_optimization_keyword_is_applied():
    x = qmc.LatinHypercube(2, optimization="random-cd", seed=3).random(64)
    y = qmc.LatinHypercube(2, seed=3).random(64)
    assert sq.discrepancy(x) <= sq.discrepancy(y)


def test_lattice_engine_is_an_extensible_sequence():
    a = qmc.Lattice(4, seed=3)
    first, rest = a.random(64), a.random(64)
    assert np.array_equal(np.vstack([first, rest]), qmc.Lattice(4, seed=3).random(128))
    # unshifted, every power-of-two prefix is a lattice: closed under addition mod 1
    x = qmc.Lattice(4, scramble=False).random(256)
    for k in (4, 6, 8):
        n = 2**k
        pts = {tuple(r) for r in np.rint(x[:n] * n).astype(np.int64) % n}
        assert len(pts) == n
        for i in range(0, n, 5):
            for j in range(0, n, 3):
                s = tuple((np.rint((x[i] + x[j]) * n).astype(np.int64)) % n)
                assert s in pts


def test_lattice_engine_rules_and_options():
    e = qmc.Lattice(3, construction="cbc", weights=np.array([1.0, 0.5, 0.25]), seed=1)
    a, b = e.random(1021), e.random(1021)
    assert a.shape == (1021, 3) and not np.array_equal(a, b)
    # the same rule with another shift: the differences of consecutive points agree mod 1
    da, db = np.diff(a, axis=0) % 1.0, np.diff(b, axis=0) % 1.0
    assert np.allclose(np.minimum(np.abs(da - db), 1 - np.abs(da - db)), 0, atol=1e-12)
    x = samplekit.generate("lattice", 101, 3, construction="cbc", weights=[1, 2, 3], shift=False)
    assert np.array_equal(x[0], [0, 0, 0]) and x[1, 0] == 1 / 101
    assert samplekit.generate("lattice", 64, 2, seed=1, replications=4).shape == (256, 2)
    baked = samplekit.generate("lattice", 64, 2, seed=1, baker=True)
    plain = samplekit.generate("lattice", 64, 2, seed=1)
    assert np.array_equal(baked, 1 - np.abs(2 * plain - 1))
    with pytest.raises(TypeError, match="scramble must be a bool"):
        qmc.Lattice(2, scramble="no")
    with pytest.raises(ValueError, match="construction"):
        qmc.Lattice(2, construction="cbd")
    with pytest.raises(ValueError, match="construction = cbc"):
        qmc.Lattice(2, weights=[1.0, 0.5])
    with pytest.raises(ValueError, match=r"generator entry = 0 is out of range"):
        samplekit.generate("lattice", 8, 2, generator=[0, 3])
    with pytest.raises(ValueError, match="alpha"):
        samplekit.generate("lattice", 64, 2, construction="cbc", alpha=3)
