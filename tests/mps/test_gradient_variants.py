"""The pressure-gradient variants (``gradient``, docs/mps.md "Gradient variants"): the
corrected gradient is exact for linear fields on incomplete lattices, CMPS conserves
momentum pairwise, the numba kernel equals the NumPy reference, and the hydrostatic
column is calmer with the chosen variant."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.errors import InputError
from fsikit.params import parse_params
from fsikit.particles import PairList, build_pairs
from fsikit.scene import load_scene
from fsikit.testing.strategies import jittered_sets, square_lattice
from fsikit_mps.kernels import lattice_constants
from fsikit_mps.kernels_gradient import variant_pressure_terms
from fsikit_mps.operators import (FORMS, correction_matrices, gradient,
                                  gradient_pair_terms, reference_values, scatter)
from fsikit_mps.solver import MPSSolver

L0 = 0.01
RE_N = 2.1 * L0
N0, _ = lattice_constants(RE_N, L0)
FLOOR = 0.2
SETTINGS = settings(max_examples=40, deadline=None)


def pairs_of(position, radius=RE_N):
    pairs = PairList.build(position, radius)
    rij, dist = pairs.geometry(position)
    return pairs.a, pairs.b, rij, dist


def cut(angle, offset, region):
    """Lattice points (rotated by ``angle``, shifted) of a half plane or a quadrant,
    in the lattice's own frame: the incomplete neighbourhoods of walls and corners."""
    lattice = square_lattice(6, L0, angle, offset)
    c, s = np.cos(angle), np.sin(angle)
    local = (lattice.position - offset) @ np.array([[c, -s], [s, c]])
    keep = local[:, 1] < 1e-9 * L0
    if region == "corner":
        keep &= local[:, 0] < 1e-9 * L0
    return lattice.position[keep]


@SETTINGS
@given(st.floats(0, 2 * np.pi), st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
       st.sampled_from(["half-plane", "corner"]),
       st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4)), st.floats(-1e3, 1e3))
def test_corrected_gradient_exact_for_linear_fields_on_incomplete_lattices(
        angle, offset, region, slope, constant):
    x = cut(angle, np.array(offset), region)
    phi = constant + x @ np.array(slope)
    a, b, rij, dist = pairs_of(x)
    got = gradient(a, b, rij, dist, phi, RE_N, N0, len(x), mode="self", form="corrected",
                   floor=FLOOR)
    np.testing.assert_allclose(got, np.broadcast_to(slope, got.shape), rtol=0,
                               atol=1e-9 * (1 + np.hypot(*slope)))
    # the plain eq. 6 is not: at the edge it misses the gradient by O(1)
    plain = gradient(a, b, rij, dist, phi, RE_N, N0, len(x), mode="self")
    if np.hypot(*slope) > 1:
        assert np.abs(plain - slope).max() > 0.1 * np.hypot(*slope)


def test_full_lattice_correction_is_the_identity_and_spray_falls_back():
    x = square_lattice(5, L0, 0.3).position
    a, b, rij, dist = pairs_of(x)
    c = correction_matrices(a, b, rij, dist, RE_N, N0, len(x), FLOOR)
    centre = np.argmin(np.hypot(*(x - x.mean(axis=0)).T))
    np.testing.assert_allclose(c[centre], np.eye(2), atol=1e-12)
    pair = np.array([[0.0, 0.0], [L0, 0.0]])     # one neighbour: singular, plain eq. 6
    a, b, rij, dist = pairs_of(pair)
    np.testing.assert_array_equal(
        correction_matrices(a, b, rij, dist, RE_N, N0, 2, FLOOR), [np.eye(2)] * 2)


@SETTINGS
@given(jittered_sets(half_width=4, jitter=0.45, spacing=L0),
       st.integers(0, 2**32 - 1))
def test_cmps_conserves_momentum_pairwise(x, seed):
    phi = np.random.default_rng(seed).normal(1e3, 5e2, len(x))
    a, b, rij, dist = pairs_of(x)
    ref = reference_values(a, b, dist, phi, RE_N, "min")
    to_a, to_b = gradient_pair_terms(a, b, rij, dist, phi, ref, RE_N, N0, symmetric=True)
    np.testing.assert_array_equal(to_a, -to_b)
    total = scatter(a, b, to_a, to_b, len(x)).sum(axis=0)
    scale = np.abs(to_a).sum()
    assert np.abs(total).max() <= 1e-12 * scale
    # the paper's eq. 6 does not
    plain = scatter(a, b, *gradient_pair_terms(a, b, rij, dist, phi, ref, RE_N, N0),
                    len(x)).sum(axis=0)
    assert np.abs(plain).max() > 1e-6 * scale


@SETTINGS
@given(jittered_sets(half_width=5, jitter=0.45, spacing=L0), st.integers(0, 2**32 - 1),
       st.sampled_from(sorted(FORMS)), st.sampled_from(["min", "self"]))
def test_numba_variant_equals_numpy_reference(x, seed, form, mode):
    rng = np.random.default_rng(seed)
    kind = rng.choice(4, size=len(x), p=[0.6, 0.15, 0.1, 0.15])  # fluid, wall, dummy, solid
    pressure_particle = kind != 2
    phi = rng.normal(1e3, 5e2, len(x))
    count, rho = len(x), 1000.0
    a, b, rij, dist = pairs_of(x, 3.4 * L0)
    pp = pressure_particle[a] & pressure_particle[b]
    a, b, rij, dist = a[pp], b[pp], rij[pp], dist[pp]
    symmetric, corrected = FORMS[form]
    ref = reference_values(a, b, dist, phi, RE_N, mode)
    matrices = correction_matrices(a, b, rij, dist, RE_N, N0, count, FLOOR) \
        if corrected else None
    pa, pb = gradient_pair_terms(a, b, rij, dist, phi, ref, RE_N, N0, symmetric, matrices)
    pa, pb = -pa / rho, -pb / rho
    fast = build_pairs(x, 3.4 * L0)
    accel = variant_pressure_terms(fast.start, fast.b, x, phi, pressure_particle, RE_N, N0,
                                   rho, mode == "min", symmetric, corrected, FLOOR)
    want = scatter(a, b, pa, pb, count)
    scale = max(np.abs(want).max(initial=0.0), 1.0)
    np.testing.assert_allclose(accel, want, rtol=1e-11, atol=1e-11 * scale)


def test_cmps_with_self_reference_is_an_input_error():
    scene = load_scene("hydrostatic", ['fluid.params.gradient="cmps"',
                                       'fluid.params.gradient_reference="self"'])
    with pytest.raises(InputError, match="gradient"):
        MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))


def mean_kinetic_energy(gradient: str, rows: int, start: float, end: float) -> float:
    """Mean fluid kinetic energy [J/m] over the steps in (start, end] [s] of the
    hydrostatic column (H = 0.2 m, gravity ramped in 0.5 s) with H/l0 = ``rows``."""
    scene = load_scene("hydrostatic", [f"fluid.spacing={0.2 / rows!r}",
                                       f'fluid.params.gradient="{gradient}"'])
    fluid = MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))
    time, energy = 0.0, []
    while time < end:
        dt = fluid.stable_dt()
        fluid.step(time, dt)
        time += dt
        if time > start:
            energy.append(fluid.diagnostics()["fluid_kinetic_energy"].value)
    return float(np.mean(energy))


def test_corrected_gradient_calms_the_hydrostatic_column():
    # H/l0 = 20, mean KE over 0.6-1.0 s (measured, docs/mps.md "Gradient variants"):
    # eq. 6 0.049 / 0.049 / 0.050 J/m at gravity_number 0.04 / 0.045 / 0.05,
    # corrected 0.0082 / 0.0078 / 0.0074 J/m
    assert mean_kinetic_energy("corrected", 20, 0.6, 1.0) < 0.02
