"""The density-rate divergence (``source_divergence = "density-rate"``,
fsikit_mps.kernels_density_rate): it is the rate of change of the number density
(the finite difference of n_i over a small displacement), zero for rigid motions, exact
for linear fields on the lattice, and the fused kernel equals the NumPy reference."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.particles import PairList, build_pairs
from fsikit.testing.strategies import jittered_sets, square_lattice
from fsikit_mps import kernels_numba as fused
from fsikit_mps.operators import (DIMENSIONS, divergence, divergence_normalisation,
                                  number_density)

L0 = 0.01
RE = 2.1 * L0
SETTINGS = settings(max_examples=30, deadline=None)


def pairs_of(x: np.ndarray):
    pairs = PairList.build(x, RE + 0.5 * L0)
    rij, dist = pairs.geometry(x)
    return pairs.a, pairs.b, rij, dist


def div_of(x: np.ndarray, u: np.ndarray, rate: bool) -> np.ndarray:
    a, b, rij, dist = pairs_of(x)
    return divergence(a, b, rij, dist, u, RE, divergence_normalisation(RE, L0, rate),
                      len(x), rate)


def density_at(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    dist = np.hypot(*(x[b] - x[a]).T)
    return number_density(a, b, dist, RE, len(x))


@SETTINGS
@given(x=jittered_sets(half_width=5, jitter=0.35, spacing=L0),
       seed=st.integers(0, 2**32 - 1))
def test_density_rate_is_the_finite_difference_of_the_number_density(x, seed):
    """-(N_f / d) <div u>_i = dn_i/dt: the central difference of n_i over the
    displacement +-h u, for every particle (every pair in the sum), to O(h^2); not at
    a particle with a pair within 1e-4 l0 of the cut-off, where w' jumps from -1/re
    to 0 and the difference is one-sided."""
    u = np.random.default_rng(seed).normal(size=x.shape)
    a, b, _, dist = pairs_of(x)
    h = 1e-6 * L0
    rate = (density_at(x + h * u, a, b) - density_at(x - h * u, a, b)) / (2 * h)
    predicted = -divergence_normalisation(RE, L0, True) / DIMENSIONS * div_of(x, u, True)
    kink = np.abs(dist - RE) < 1e-4 * L0
    away = ~np.isin(np.arange(len(x)), np.concatenate([a[kink], b[kink]]))
    scale = np.abs(rate).max()
    np.testing.assert_allclose(predicted[away], rate[away], rtol=0, atol=1e-5 * scale)


@SETTINGS
@given(x=jittered_sets(half_width=5, jitter=0.35, spacing=L0),
       seed=st.integers(0, 2**32 - 1))
def test_the_mps_divergence_is_not_the_density_rate(x, seed):
    """The MPS form (weights w / r^2) misses the number density's rate on a disordered
    set by a part of its own size (the drift of docs/mps.md, 'The cylinder in a
    channel'): a property of the operator, stated so the reason for the option stays
    checked."""
    u = np.random.default_rng(seed).normal(size=x.shape)
    a, b, _, _ = pairs_of(x)
    h = 1e-6 * L0
    rate = (density_at(x + h * u, a, b) - density_at(x - h * u, a, b)) / (2 * h)
    mps = -divergence_normalisation(RE, L0) / DIMENSIONS * div_of(x, u, False)
    assert np.sqrt(np.mean((mps - rate) ** 2)) > 0.1 * np.sqrt(np.mean(rate ** 2))


@SETTINGS
@given(x=jittered_sets(half_width=4, jitter=0.45, spacing=L0),
       velocity=st.tuples(st.floats(-2, 2), st.floats(-2, 2)),
       spin=st.floats(-50.0, 50.0), rate=st.booleans())
def test_rigid_motion_has_no_divergence(x, velocity, spin, rate):
    """A uniform translation plus a rigid rotation (u = U + Omega e_z x r) keeps every
    distance, so n_i and both divergences are zero on any arrangement."""
    u = np.asarray(velocity) + spin * np.column_stack([-x[:, 1], x[:, 0]])
    assert np.abs(div_of(x, u, rate)).max() < 1e-10 * (np.abs(u).max() / L0 + 1)


@SETTINGS
@given(angle=st.floats(0.0, 2 * np.pi), offset=st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
       matrix=st.lists(st.floats(-5, 5), min_size=4, max_size=4), rate=st.booleans())
def test_linear_field_is_exact_on_the_lattice(angle, offset, matrix, rate):
    """u = A r: <div u> = tr A at a full lattice point, at any rotation and offset (the
    normalisation N_f of each form)."""
    lattice = square_lattice(4, L0, angle, offset)
    x = lattice.position
    gradient = np.reshape(matrix, (2, 2))
    u = x @ gradient.T
    got = div_of(x, u, rate)[lattice.centre]
    assert abs(got - np.trace(gradient)) < 1e-9 * (np.abs(gradient).max() + 1)


@SETTINGS
@given(x=jittered_sets(half_width=5, jitter=0.45, spacing=L0),
       seed=st.integers(0, 2**32 - 1))
def test_fused_kernel_equals_the_reference(x, seed):
    """kernels_numba.density_and_divergence with ``rate`` against
    operators.divergence over the pressure-particle pairs (random dummies)."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=x.shape)
    pressure = rng.random(len(x)) > 0.15
    a, b, rij, dist = pairs_of(x)
    norm = divergence_normalisation(RE, L0, True)
    pp = pressure[a] & pressure[b]
    want = divergence(a[pp], b[pp], rij[pp], dist[pp], u, RE, norm, len(x), True)
    fast = build_pairs(x, RE + 0.5 * L0)
    _, got = fused.density_and_divergence(fast.start, fast.b, x, u, pressure, RE, norm,
                                          True, True)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())
