"""The reused-hierarchy AMG-CG solves the PPE as the direct solver does, also when the
hierarchy was built for an earlier matrix with other unknowns; its preconditioner is
symmetric positive definite (so CG applies)."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.particles import build_pairs
from fsikit_mps import ppe, ppe_amg
from fsikit_mps.kernels import lattice_constants
from fsikit_mps.kernels_numba import assemble_csr, density_and_divergence
from fsikit_mps.ppe_amg import ReusedAMG, _Hierarchy, arrays

L0 = 0.01


def system_at(x):
    re_n, re_lap = 2.1 * L0, 3.1 * L0
    n0, _ = lattice_constants(re_n, L0)
    n0_lap, lam = lattice_constants(re_lap, L0)
    pairs = build_pairs(x, re_lap)
    n, _ = density_and_divergence(pairs.start, pairs.b, x, np.zeros_like(x),
                                  np.ones(len(x), bool), re_n, n0, False)
    unknown = n >= 0.97 * n0
    source = 1e9 * (n - n0) / n0 + 1e3
    return assemble_csr(pairs.start, pairs.b, x, unknown, np.ones(len(x), bool), source, 0.0,
                        re_lap, n0_lap, lam)


def block(side, rng, jitter=0.2):
    k = np.arange(side)
    grid = np.stack(np.meshgrid(k, k, indexing="ij"), -1).reshape(-1, 2) * L0
    return grid + rng.uniform(-jitter, jitter, grid.shape) * L0


@settings(max_examples=5, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_reused_hierarchy_solves_later_systems_like_direct(seed):
    rng = np.random.default_rng(seed)
    x = block(30, rng)
    amg = ReusedAMG(rebuild_every=10, growth=np.inf)   # reuse, whatever it costs
    ids = np.arange(len(x))
    for step in range(3):
        system = system_at(x)
        exact, _ = ppe.solve(system, method="direct")
        got, iterations = amg.solve(system, keys=ids[system.unknown], tolerance=1e-10,
                                    max_iterations=500)
        assert 0 < iterations < 100
        np.testing.assert_allclose(got, exact, rtol=0, atol=1e-7 * np.abs(exact).max())
        x = x + rng.uniform(-0.05, 0.05, x.shape) * L0      # the next step's motion
    assert amg.builds == 1


def test_preconditioner_is_symmetric_positive_definite_with_new_rows():
    rng = np.random.default_rng(3)
    x = block(14, rng)
    old = system_at(x)
    hierarchy = _Hierarchy(old.matrix, old.unknown)
    new = system_at(x + rng.uniform(-0.1, 0.1, x.shape) * L0)
    assert not np.isin(new.unknown, old.unknown).all()   # some rows are new to it
    p = hierarchy.fine_prolongator(new.unknown)
    start, stop = p[0].astype(np.int64), p[1].astype(np.int64)
    fresh = ~np.isin(new.unknown, old.unknown)
    assert (stop[fresh] == start[fresh]).all()           # new rows: smoothing only
    known = np.flatnonzero(~fresh)                       # old rows: the old P_0's
    P0 = hierarchy.prolongators[0]
    old_row = np.searchsorted(old.unknown, new.unknown[known])
    np.testing.assert_array_equal(stop[known] - start[known], np.diff(P0.indptr)[old_row])
    np.testing.assert_array_equal(start[known], P0.indptr[old_row])
    a = arrays(new.matrix)
    M = np.stack([hierarchy.cycle(a, p, e) for e in np.eye(len(new.unknown))], axis=1)
    np.testing.assert_allclose(M, M.T, atol=1e-10 * np.abs(M).max())
    assert np.linalg.eigvalsh(0.5 * (M + M.T)).min() > 0


def exact_spectral_radius(matrix) -> float:
    """max |eigenvalue| of a small matrix or LinearOperator (dense)."""
    dense = matrix @ np.eye(matrix.shape[0])
    return float(np.abs(np.linalg.eigvals(np.asarray(dense))).max())


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(10, 22))
def test_hierarchy_equals_pyamg_smoothed_aggregation(seed, side):
    """The hand-built hierarchy is pyamg's (naive aggregation, no strength filter) to
    round-off, level by level, when both use the exact spectral radius of D^-1 A (the
    two estimates differ: see the next test)."""
    import pyamg
    import pyamg.aggregation.smooth

    system = system_at(block(side, np.random.default_rng(seed), jitter=0.3))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(pyamg.aggregation.smooth, "approximate_spectral_radius",
                      exact_spectral_radius)
        patch.setattr(ppe_amg, "spectral_radius",
                      lambda A, inverse: exact_spectral_radius(sp.diags(inverse) @ A))
        ml = pyamg.smoothed_aggregation_solver(system.matrix, symmetry="symmetric",
                                               aggregate="naive", strength=None)
        hierarchy = _Hierarchy(system.matrix, system.unknown)
    assert len(hierarchy.matrices) == len(ml.levels) - 1
    for level, (P, A) in enumerate(zip(hierarchy.prolongators, hierarchy.matrices)):
        expected_P = ml.levels[level].P.toarray()
        expected_A = ml.levels[level + 1].A.toarray()
        np.testing.assert_allclose(P.toarray(), expected_P, rtol=0,
                                   atol=1e-12 * np.abs(expected_P).max())
        np.testing.assert_allclose(A.toarray(), expected_A, rtol=0,
                                   atol=1e-12 * np.abs(expected_A).max())


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(10, 30))
def test_lanczos_spectral_radius_is_a_close_lower_bound(seed, side):
    A = system_at(block(side, np.random.default_rng(seed), jitter=0.3)).matrix
    inverse = 1.0 / A.diagonal()
    exact = exact_spectral_radius(sp.diags(inverse) @ A)
    with ppe.seeded_global_random(seed % 1000):
        estimate = ppe_amg.spectral_radius(A, inverse)
    # pyamg asks 1 % of its own estimate (tol=0.01); a Ritz value never exceeds rho
    assert exact * (1 - 1e-2) <= estimate <= exact * (1 + 1e-12)


def test_rebuilds_when_the_hierarchy_is_old():
    rng = np.random.default_rng(4)
    x = block(12, rng)
    amg = ReusedAMG(rebuild_every=2)
    for _ in range(5):
        system = system_at(x)
        amg.solve(system, keys=system.unknown, tolerance=1e-8, max_iterations=200)
    assert amg.builds == 3


def test_runs_are_reproducible_and_leave_the_global_random_state_alone():
    rng = np.random.default_rng(5)
    system = system_at(block(20, rng))
    np.random.seed(123)
    expected_next = np.random.rand()
    np.random.seed(123)
    first, _ = ReusedAMG().solve(system, keys=system.unknown, tolerance=1e-8,
                                 max_iterations=200)
    assert np.random.rand() == expected_next
    second, _ = ReusedAMG().solve(system, keys=system.unknown, tolerance=1e-8,
                                  max_iterations=200)
    np.testing.assert_array_equal(first, second)


def test_systems_too_small_to_coarsen_are_solved_exactly():
    A = sp.csr_matrix(np.array([[4.0, -1, 0], [-1, 4, -1], [0, -1, 4]]))
    system = ppe.PPESystem(matrix=A, rhs=np.array([1.0, 2.0, 3.0]), unknown=np.arange(3))
    amg = ReusedAMG()
    got, iterations = amg.solve(system, keys=np.arange(3), tolerance=1e-12,
                                max_iterations=10)
    np.testing.assert_allclose(got, np.linalg.solve(A.toarray(), system.rhs), rtol=1e-12)
    assert iterations == 1 and amg._hierarchy.matrices == []
