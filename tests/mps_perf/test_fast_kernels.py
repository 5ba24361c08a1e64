"""Each fast path (fused numba kernels; the cell list: tests/particles) equals its NumPy reference to
round-off on random particle sets with random particle kinds (issue 8)."""

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.particles import PairList, build_pairs
from fsikit.testing.strategies import jittered_sets
from fsikit_mps import kernels_numba as fused
from fsikit_mps import ppe
from fsikit_mps.collision import collide_with_reaction
from fsikit_mps.kernels import lattice_constants
from fsikit_mps.operators import (divergence, gradient_pair_terms, laplacian_pair_terms,
                                  number_density, reaction, reference_values, scatter)

L0 = 0.01
RE_N, RE_LAP = 2.1 * L0, 3.1 * L0
N0, _ = lattice_constants(RE_N, L0)
N0_LAP, LAM = lattice_constants(RE_LAP, L0)
SETTINGS = settings(max_examples=30, deadline=None)


@dataclass
class Particles:
    """Positions [m], velocities [m/s], a pressure-like field [Pa] and kind masks."""

    x: np.ndarray
    u: np.ndarray
    phi: np.ndarray
    pressure_particle: np.ndarray
    fluid: np.ndarray
    solid: np.ndarray


@st.composite
def particle_sets(draw, jitter=0.45):
    x = draw(jittered_sets(half_width=5, jitter=jitter, spacing=L0))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = rng.choice(4, size=len(x), p=[0.6, 0.15, 0.1, 0.15])  # fluid, wall, dummy, solid
    return Particles(x, rng.normal(size=x.shape), rng.normal(1e3, 5e2, len(x)),
                     kind != 2, kind == 0, kind == 3)


def reference_pairs(x):
    pairs = PairList.build(x, RE_LAP + 0.3 * L0)
    rij, dist = pairs.geometry(x)
    return pairs.a, pairs.b, rij, dist


def close(got, want):
    scale = max(np.abs(want).max(initial=0.0), 1.0)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * scale)


@SETTINGS
@given(particle_sets())
def test_explicit_terms_equal_reference(s):
    a, b, rij, dist = reference_pairs(s.x)
    count, mass, nu = len(s.x), 0.1, 1e-3
    fast = build_pairs(s.x, RE_LAP + 0.3 * L0)
    density, accel, force = fused.explicit_terms(
        fast.start, fast.b, s.x, s.u, s.pressure_particle, s.fluid, s.solid, RE_N, RE_LAP,
        nu * 4.0 / (LAM * N0_LAP), mass)
    close(density, number_density(a, b, dist, RE_N, count))
    pp = s.pressure_particle[a] & s.pressure_particle[b]
    va, vb = laplacian_pair_terms(a[pp], b[pp], dist[pp], s.u, RE_LAP, N0_LAP, LAM)
    close(accel, scatter(a[pp], b[pp], nu * va, nu * vb, count))
    want = reaction(a[pp], b[pp], nu * va, nu * vb, s.fluid, s.solid, count, mass)
    close(force, want if s.solid.any() else want[:0])   # (0, 2) without a solid


@SETTINGS
@given(particle_sets())
def test_density_and_divergence_equal_reference(s):
    a, b, rij, dist = reference_pairs(s.x)
    fast = build_pairs(s.x, RE_LAP + 0.3 * L0)
    density, div = fused.density_and_divergence(fast.start, fast.b, s.x, s.u,
                                                s.pressure_particle, RE_N, N0, True)
    pp = s.pressure_particle[a] & s.pressure_particle[b]
    close(density, number_density(a, b, dist, RE_N, len(s.x)))
    close(div, divergence(a[pp], b[pp], rij[pp], dist[pp], s.u, RE_N, N0, len(s.x)))
    _, none = fused.density_and_divergence(fast.start, fast.b, s.x, s.u, s.pressure_particle,
                                           RE_N, N0, False)
    assert not none.any()


@SETTINGS
@given(particle_sets(), st.sampled_from(["zero", "scalar", "per particle"]))
def test_csr_assembly_equals_reference(s, diagonal):
    # per particle: the extrapolated surface's Robin rows (fsikit_mps.surface)
    kappa = {"zero": 0.0, "scalar": 3.0, "per particle": 3.0 * s.phi ** 2}[diagonal]
    a, b, rij, dist = reference_pairs(s.x)
    n = number_density(a, b, dist, RE_N, len(s.x))
    unknown = s.pressure_particle & (n >= 0.97 * N0)
    source = s.phi - s.phi.mean()
    pp = s.pressure_particle[a] & s.pressure_particle[b]
    want = ppe.assemble(a[pp], b[pp], dist[pp], unknown, s.pressure_particle, source,
                        kappa, RE_LAP, N0_LAP, LAM)
    fast = build_pairs(s.x, RE_LAP + 0.3 * L0)
    got = fused.assemble_csr(fast.start, fast.b, s.x, unknown, s.pressure_particle, source,
                             kappa, RE_LAP, N0_LAP, LAM)
    np.testing.assert_array_equal(got.unknown, want.unknown)
    np.testing.assert_array_equal(got.rhs, want.rhs)
    got.matrix.has_sorted_indices = False          # ask scipy to check, not trust
    got.matrix.sort_indices()
    assert got.matrix.nnz == want.matrix.nnz
    close(got.matrix.toarray(), want.matrix.toarray())
    fresh = fused.assemble_csr(fast.start, fast.b, s.x, unknown, s.pressure_particle, source,
                               kappa, RE_LAP, N0_LAP, LAM).matrix
    np.testing.assert_array_equal(fresh.indices, got.matrix.indices)  # rows came sorted


@SETTINGS
@given(particle_sets(jitter=0.5), st.floats(0.0, 1.0))
def test_collisions_equal_reference(s, restitution):
    a, b, rij, dist = reference_pairs(s.x)
    want = collide_with_reaction(a, b, rij, dist, s.u, s.fluid, 0.8 * L0, restitution)
    fast = build_pairs(s.x, RE_LAP + 0.3 * L0)
    got = fused.collisions(fast.start, fast.b, s.x, s.u, s.fluid, 0.8 * L0, restitution)
    close(got[0], want[0])                # velocity changes
    close(got[1], want[1])                # reaction on walls and solid particles


@SETTINGS
@given(particle_sets(), st.floats(1e-5, 1e-2), st.floats(-10.0, 10.0))
def test_add_scaled_equals_the_masked_update(s, dt, offset):
    want = s.x.copy()
    want[s.fluid] += dt * (s.u[s.fluid] + np.array([0.0, offset]))
    got = s.x.copy()
    fused.add_scaled(got, s.fluid, dt, s.u, np.array([0.0, offset]))
    np.testing.assert_array_equal(got, want)


def test_assembly_beyond_int32_csr_indices_is_a_clear_error():
    x = np.zeros((4, 2))
    many = np.broadcast_to(np.uint32(1), (2**30,))          # a view: no memory
    start = np.array([0, 2**30, 2**30, 2**30, 2**30])
    with pytest.raises(ValueError, match="2\\^31 - 1 matrix entries"):
        fused.assemble_csr(start, many, x, np.ones(4, bool), np.ones(4, bool), np.zeros(4),
                           0.0, RE_LAP, N0_LAP, LAM)
