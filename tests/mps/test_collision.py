"""Collision model (fsikit_mps.collision): one simultaneous pass, and repeated passes
that resolve a chain of contacts (a front particle stopped by a wall, the particle
behind it still approaching)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.particles import PairList
from fsikit_mps import kernels_numba as fused
from fsikit_mps.collision import collide, collide_passes, collide_with_reaction

L0 = 0.01
DISTANCE = 0.8 * L0
DT = 1e-4


def one_pass(a, b, moving, restitution=0.2):
    def run(x, u):
        rij = x[b] - x[a]
        return collide_with_reaction(a, b, rij, np.hypot(*rij.T), u, moving, DISTANCE,
                                     restitution)
    return run


def passes_on_copies(one, x, u, passes):
    """(total du, reaction, positions after) of :func:`collide_passes` run in place on
    copies of ``x`` and ``u``."""
    x_after, u_after = x.copy(), u.copy()
    reaction = collide_passes(one, x_after, u_after, DT, passes)
    return u_after - u, reaction, x_after


def all_pairs(n):
    a, b = np.triu_indices(n, 1)
    return a, b


def approaching_close(x, u, a, b):
    """Normal approach speeds [m/s] of the pairs closer than the collision distance."""
    rij = x[b] - x[a]
    dist = np.hypot(*rij.T)
    close = dist < DISTANCE
    normal = rij[close] / dist[close, None]
    approach = np.einsum("ij,ij->i", u[b][close] - u[a][close], normal)
    return -approach[approach < 0]


def test_chain_against_a_wall_is_resolved_by_repeated_passes():
    # wall particle at 0, front particle 0.7 l0 off it, the next 0.7 l0 behind; both
    # fluid particles run at the wall at 2.5 m/s (the surge front of docs/mps.md)
    x = np.array([[0.0, 0.0], [0.7 * L0, 0.0], [1.4 * L0, 0.0]])
    u = np.array([[0.0, 0.0], [-2.5, 0.0], [-2.5, 0.0]])
    moving = np.array([False, True, True])
    a, b = all_pairs(3)
    single, _, moved = passes_on_copies(one_pass(a, b, moving), x, u, 1)
    after = u + single
    # one simultaneous pass stops the front particle only: the one behind now closes
    # on it at 3 m/s (the 100 kPa pair of mechanism 3)
    assert np.isclose(after[1, 0], 0.5) and np.isclose(after[2, 0], -2.5)
    assert np.allclose(moved, x + DT * single, rtol=0, atol=1e-15)   # r += dt du
    assert approaching_close(moved, after, a, b).max() > 2.9
    many, _, moved = passes_on_copies(one_pass(a, b, moving), x, u, 20)
    assert np.allclose(moved, x + DT * many, rtol=0, atol=1e-15)
    left = approaching_close(moved, u + many, a, b)
    assert left.max(initial=0.0) < 0.05           # within 2 % of the impact speed
    assert np.all((u + many)[1:, 0] > -0.05)      # neither runs into the wall any more
    assert np.array_equal(many[0], [0.0, 0.0])    # the wall keeps its velocity


def test_first_pass_is_the_single_collision_and_numba_agrees():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 3 * L0, (12, 2))
    u = rng.normal(0, 1, (12, 2))
    moving = np.ones(12, bool)
    moving[:3] = False
    a, b = all_pairs(12)
    want = one_pass(a, b, moving)(x, u)
    for got, expected in zip(passes_on_copies(one_pass(a, b, moving), x, u, 1), want):
        assert np.allclose(got, expected)
    rows = PairList.from_pairs(a, b, np.inf, x)
    fast = passes_on_copies(lambda xc, uc: fused.collisions(rows.start, rows.b, xc, uc,
                                                            moving, DISTANCE, 0.2), x, u, 4)
    for got, expected in zip(fast, passes_on_copies(one_pass(a, b, moving), x, u, 4)):
        assert np.allclose(got, expected, atol=1e-12)    # du, reaction and positions


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), passes=st.integers(1, 6),
       restitution=st.floats(0.0, 1.0))
def test_passes_between_fluid_particles_conserve_momentum(seed, passes, restitution):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 2 * L0, (10, 2))
    u = rng.normal(0, 2, (10, 2))
    moving = np.ones(10, bool)
    a, b = all_pairs(10)
    du, _, _ = passes_on_copies(one_pass(a, b, moving, restitution), x, u, passes)
    assert np.allclose(du.sum(axis=0), 0.0, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), passes=st.integers(1, 6))
def test_repeated_passes_with_fixed_particles_conserve_momentum(seed, passes):
    """Over several passes the reaction on walls and solid particles still balances
    what the fluid lost (the momentum the solver hands the solid as a force)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 2 * L0, (12, 2))
    u = rng.normal(0, 2, (12, 2))
    moving = rng.random(12) < 0.6
    a, b = all_pairs(12)
    du, reaction, _ = passes_on_copies(one_pass(a, b, moving), x, u, passes)
    assert np.allclose(du.sum(axis=0) + reaction.sum(axis=0), 0.0, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_reaction_on_fixed_particles_closes_the_momentum_balance(seed):
    # the impulse the collisions give walls and solid particles (m * reaction) is
    # what the fluid lost: fluid + boundary momentum is unchanged
    from fsikit_mps.collision import collide_with_reaction

    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 2 * L0, (12, 2))
    u = rng.normal(0, 2, (12, 2))
    moving = rng.random(12) < 0.6
    u[~moving] = rng.normal(0, 0.5, ((~moving).sum(), 2))   # a moving solid's particles
    a, b = all_pairs(12)
    rij = x[b] - x[a]
    du, reaction = collide_with_reaction(a, b, rij, np.hypot(*rij.T), u, moving,
                                         DISTANCE, 0.2)
    assert np.allclose(du.sum(axis=0) + reaction.sum(axis=0), 0.0, atol=1e-12)
    assert np.array_equal(du[~moving], np.zeros(((~moving).sum(), 2)))
    assert np.array_equal(reaction[moving], np.zeros((moving.sum(), 2)))
    assert np.allclose(du, collide(a, b, rij, np.hypot(*rij.T), u, moving, DISTANCE, 0.2))
