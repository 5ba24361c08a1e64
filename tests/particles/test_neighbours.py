"""The neighbour search of the particle layer: the numba cell list finds the cKDTree's
pairs, sorted; the list by rows (one index per pair and row offsets); the Verlet skin;
explicit invalidation when particles are added or retired (issue 15)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.particles import PairList, ParticleStore, build_pairs
from fsikit.state import ParticleKind
from fsikit.testing.strategies import jittered_sets

L0 = 0.01
SETTINGS = settings(max_examples=30, deadline=None)


@SETTINGS
@given(jittered_sets(half_width=6, jitter=0.5, spacing=L0), st.floats(1.0, 4.0))
def test_cell_list_finds_the_tree_pairs_in_sorted_order(x, radius):
    fast = build_pairs(x, radius * L0)
    tree = PairList.build(x, radius * L0)
    assert set(zip(fast.a.tolist(), fast.b.tolist())) == \
        set(zip(tree.a.tolist(), tree.b.tolist()))
    assert len(fast.a) == len(tree.a)
    key = fast.a.astype(np.int64) * len(x) + fast.b
    assert (np.diff(key) > 0).all() and (fast.a < fast.b).all()


def assert_rows(pairs, count):
    """The row layout of a PairList over ``count`` particles: offsets from 0 to M, the
    pairs of row i are (i, b[k]) with b[k] > i ascending, and ``a`` repeats the rows."""
    start = pairs.start
    assert start.shape == (count + 1,) and start[0] == 0 and start[-1] == len(pairs.b)
    assert (np.diff(start) >= 0).all()
    rows = np.repeat(np.arange(count), np.diff(start))
    np.testing.assert_array_equal(pairs.a, rows)
    assert pairs.a.dtype == pairs.b.dtype
    key = rows * count + pairs.b.astype(np.int64)
    assert (np.diff(key) > 0).all() and (rows < pairs.b).all()


@SETTINGS
@given(jittered_sets(half_width=6, jitter=0.5, spacing=L0), st.floats(1.0, 4.0),
       st.integers(0, 2**32 - 1))
def test_the_list_is_stored_by_rows_whatever_order_the_pairs_come_in(x, radius, seed):
    """Consistency test of the layout: the cell list, the tree and a shuffled copy of the
    tree's pairs give the same rows."""
    fast = build_pairs(x, radius * L0)
    tree = PairList.build(x, radius * L0)
    assert_rows(fast, len(x))
    assert_rows(tree, len(x))
    assert fast.b.dtype == np.uint32 and tree.b.dtype == np.int64
    np.testing.assert_array_equal(fast.start, tree.start)
    np.testing.assert_array_equal(fast.b, tree.b)
    order = np.random.default_rng(seed).permutation(len(tree.b))
    shuffled = PairList.from_pairs(tree.a[order], tree.b[order], tree.radius, tree.origin)
    np.testing.assert_array_equal(shuffled.start, tree.start)
    np.testing.assert_array_equal(shuffled.b, tree.b)


def test_too_many_particles_for_uint32_indices_is_a_clear_error():
    huge = np.broadcast_to(np.zeros(2), (2**32, 2))          # a view: no memory
    with pytest.raises(ValueError, match="2\\^32"):
        build_pairs(huge, 0.1)


def test_cell_list_rejects_non_finite_and_handles_scattered_particles():
    x = np.random.default_rng(0).uniform(0, 1, (50, 2))
    x[7] = np.nan
    with pytest.raises(ValueError, match="finite"):
        build_pairs(x, 0.1)
    far = np.array([[0.0, 0.0], [0.05, 0.0], [1e9, 1e9], [1e9, 1e9 + 0.05]])
    pairs = build_pairs(far, 0.1)
    assert sorted(zip(pairs.a.tolist(), pairs.b.tolist())) == [(0, 1), (2, 3)]


@SETTINGS
@given(jittered_sets(half_width=4, jitter=0.5, spacing=L0), st.integers(0, 2**32 - 1))
def test_scattered_particles_give_the_cell_lists_order_and_dtype(x, seed):
    """The tree fallback (far more cells than particles) keeps build_pairs' contract:
    uint32, lexicographically sorted, the pairs of the cell list."""
    clusters = x + 1e7 * np.random.default_rng(seed).integers(0, 3, (len(x), 1))
    pairs = build_pairs(clusters, 2.5 * L0)
    assert pairs.a.dtype == pairs.b.dtype == np.uint32
    key = pairs.a.astype(np.int64) * len(x) + pairs.b
    assert (np.diff(key) > 0).all() and (pairs.a < pairs.b).all()
    tree = PairList.build(clusters, 2.5 * L0)
    assert set(zip(pairs.a.tolist(), pairs.b.tolist())) == \
        set(zip(tree.a.tolist(), tree.b.tolist()))


def test_skin_keeps_the_list_valid_up_to_half_the_skin():
    x = np.random.default_rng(1).uniform(0, 0.1, (40, 2))
    pairs = PairList.build(x, 3.0 * L0)
    moved = x.copy()
    moved[3, 0] += 0.49 * L0
    assert pairs.still_valid(moved, 2.0 * L0)
    moved[3, 0] += 0.02 * L0
    assert not pairs.still_valid(moved, 2.0 * L0)


def test_store_drops_its_pair_list_when_particles_are_added_or_retired():
    x = np.random.default_rng(2).uniform(0, 0.1, (30, 2))
    store = ParticleStore.from_arrays(x, np.zeros_like(x), np.zeros(30, np.int8))
    store.pairs = PairList.build(store.position, 3.0 * L0)
    store.add(np.zeros((0, 2)), np.zeros((0, 2)), ParticleKind.FLUID)    # no change
    assert store.pairs is not None
    store.retire(np.zeros(store.count, bool))                           # no change
    assert store.pairs is not None
    store.add(np.array([[0.5, 0.5]]), np.zeros((1, 2)), ParticleKind.INFLOW)
    assert store.pairs is None
    store.pairs = PairList.build(store.position, 3.0 * L0)
    store.retire(np.arange(store.count) == 4)
    assert store.pairs is None


def test_a_list_used_for_other_slots_is_an_error_not_a_guess():
    """Adding one particle and retiring another keeps the count: shapes cannot tell."""
    x = np.random.default_rng(3).uniform(0, 0.1, (20, 2))
    pairs = PairList.build(x, 3.0 * L0)
    with pytest.raises(ValueError, match="stale pair list"):
        pairs.still_valid(x[:-1], 2.0 * L0)
