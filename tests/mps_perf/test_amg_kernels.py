"""The multigrid kernels (fsikit_mps.kernels_amg) equal their scipy / pyamg references
to round-off, on PPE matrices of random particle sets and random vectors."""

import numpy as np
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from pyamg.relaxation.relaxation import gauss_seidel

from fsikit_mps import kernels_amg as mg
from fsikit_mps import ppe_amg
from fsikit_mps.ppe_amg import arrays, rows_of
from test_amg_reuse import block, system_at


def case(seed, side):
    rng = np.random.default_rng(seed)
    A = system_at(block(side, rng, jitter=0.3)).matrix
    n = A.shape[0]
    P = sp.random(n, max(1, n // 9), density=0.1, format="csr", random_state=seed)
    P.indices = P.indices.astype(np.int32)
    P.indptr = P.indptr.astype(np.int32)
    return A, P, rng.normal(size=n), rng.normal(size=n), rng.normal(size=P.shape[1])


def close(got, expected):
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(5, 25))
def test_sweeps_equal_pyamg_gauss_seidel(seed, side):
    A, _, b, x, _ = case(seed, side)
    a = arrays(A)
    expected = np.zeros_like(b)
    gauss_seidel(A, expected, b, sweep="forward")
    close(mg.forward_sweep_from_zero(*a, b), expected)
    got, expected = x.copy(), x.copy()
    mg.sweep(*a, b, got, False)
    gauss_seidel(A, expected, b, sweep="forward")
    close(got, expected)
    mg.sweep(*a, b, got, True)
    gauss_seidel(A, expected, b, sweep="backward")
    close(got, expected)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(5, 25))
def test_residual_restriction_and_prolongation_equal_scipy(seed, side):
    A, P, b, x, coarse = case(seed, side)
    a, p = arrays(A), rows_of(P)
    close(mg.residual(*a, x, b), b - A @ x)
    close(mg.restricted_residual(*a, *p, P.shape[1], x, b), P.T @ (b - A @ x))
    got = x.copy()
    mg.prolong_add(*p, coarse, got)
    close(got, x + P @ coarse)


def test_hierarchy_drops_aggregates_whose_candidate_vanished():
    # isolated unknowns (diagonal only, like a lone spray particle next to the surface)
    # relax the candidate B = 1 to exactly 0: their aggregates must not become zero rows
    # of a coarse matrix (the dam break crashed in the spectral-radius estimate)
    from fsikit_mps.ppe import PPESystem
    from fsikit_mps.ppe_amg import ReusedAMG, _Hierarchy

    chain = sp.diags([-np.ones(199), 2.0 * np.ones(200), -np.ones(199)], [-1, 0, 1])
    A = sp.block_diag([chain, sp.identity(5)], format="csr")
    hierarchy = _Hierarchy(A, np.arange(A.shape[0]))
    assert hierarchy.matrices
    for coarse in hierarchy.matrices:
        assert (coarse.diagonal() > 0).all()
    b = np.random.default_rng(3).random(A.shape[0])
    x, iterations = ReusedAMG().solve(PPESystem(A, b, np.arange(A.shape[0])),
                                      keys=np.arange(A.shape[0]), tolerance=1e-10,
                                      max_iterations=200)
    assert np.linalg.norm(A @ x - b) <= 1e-9 * np.linalg.norm(b)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(5, 20))
def test_jacobi_smoothing_over_AT_equals_scipy_bit_for_bit(seed, side):
    """``T - diag(s) A T`` written over ``A T`` (memory) gives scipy's entries exactly."""
    rng = np.random.default_rng(seed)
    A = system_at(block(side, rng, jitter=0.3)).matrix
    n = A.shape[0]
    aggregate = np.minimum(np.arange(n) // 5, (n - 1) // 5)
    T = sp.csr_matrix((rng.uniform(0.1, 1.0, n), aggregate.astype(np.int32),
                       np.arange(n + 1, dtype=np.int32)), shape=(n, aggregate.max() + 1))
    scale = rng.uniform(0.1, 2.0, n)
    AT = ppe_amg._csr32(A @ T)
    scaled = AT.copy()
    scaled.data *= np.repeat(scale, np.diff(scaled.indptr))
    want = (T - scaled).tocsr()
    got = ppe_amg.jacobi_smoothed(T, AT, scale)
    assert got is AT                                   # written in place
    got.sort_indices()
    want.sort_indices()
    assert (abs(got - want)).max() == 0.0
    np.testing.assert_array_equal(got.toarray(), want.toarray())


def test_jacobi_smoothing_falls_back_to_scipy_where_A_T_cancelled():
    # row 0 of A T vanishes exactly ((1 - 1) / sqrt 2): scipy's product drops it, so T's
    # entry (0, 0) has no place in A T
    A = sp.csr_matrix(np.array([[1.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]]))
    t = np.array([1.0, 1.0, 1.0]) / np.sqrt(2.0)
    T = sp.csr_matrix((t, np.array([0, 0, 1], np.int32), np.arange(4, dtype=np.int32)),
                      shape=(3, 2))
    AT = ppe_amg._csr32(A @ T)
    assert AT[0].nnz == 0
    scale = np.array([0.5, 0.25, 0.5])
    expected = T.toarray() - scale[:, None] * (A @ T).toarray()
    np.testing.assert_array_equal(ppe_amg.jacobi_smoothed(T, AT, scale).toarray(), expected)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(-10.0, 10.0))
def test_cg_update_equals_the_numpy_update_bit_for_bit(seed, alpha):
    rng = np.random.default_rng(seed)
    x, r, d, q = rng.normal(size=(4, 50))
    want_x, want_r = x + alpha * d, r - alpha * q
    mg.cg_update(x, r, d, q, alpha)
    np.testing.assert_array_equal(x, want_x)
    np.testing.assert_array_equal(r, want_r)
