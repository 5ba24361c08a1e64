"""The free-surface and regularisation options (docs/mps.md, "Free surface and wall
corners"): particle shifting (fsikit_mps.shifting) and the extrapolated surface
pressure (fsikit_mps.surface)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.errors import InputError
from fsikit.params import parse_params
from fsikit.particles import PairList
from fsikit.scene import load_scene
from fsikit.state import ParticleKind
from fsikit.testing.strategies import jittered_sets
from fsikit_mps import kernels_surface, ppe
from fsikit_mps.kernels import lattice_constants
from fsikit_mps.shifting import concentration_gradient, shift, surface_vicinity
from fsikit_mps.solver import MPSSolver
from fsikit_mps.surface import extrapolated_rows, surface_coefficient

L0 = 0.01
RE_N, RE_LAP = 2.1 * L0, 3.1 * L0
N0, _ = lattice_constants(RE_N, L0)
N0_LAP, LAM = lattice_constants(RE_LAP, L0)
SETTINGS = settings(max_examples=30, deadline=None)


def lattice(half_width: int, angle: float, keep_below: bool = False) -> np.ndarray:
    """A square lattice (2 half_width + 1)^2 rotated by ``angle``; optionally only the
    points with y <= 0 before the rotation (a half-plane with its top row at y = 0)."""
    grid = np.arange(-half_width, half_width + 1) * L0
    gx, gy = np.meshgrid(grid, grid, indexing="ij")
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    if keep_below:
        points = points[points[:, 1] <= 1e-12]
    c, s = math.cos(angle), math.sin(angle)
    return points @ np.array([[c, s], [-s, c]])


def gradient_of(x: np.ndarray) -> np.ndarray:
    pairs = PairList.build(x, RE_LAP)
    rij, dist = pairs.geometry(x)
    return concentration_gradient(pairs.a, pairs.b, rij, dist, RE_N, N0, len(x))


@SETTINGS
@given(st.floats(0.0, 2 * math.pi))
def test_shifting_leaves_a_full_lattice_alone_at_any_rotation(angle):
    x = lattice(5, angle)
    interior = np.max(np.abs(lattice(5, 0.0)), axis=1) < 3 * L0
    moved = shift(gradient_of(x), np.zeros(len(x), bool), 0.05, L0)
    assert np.abs(moved[interior]).max() < 1e-15


@SETTINGS
@given(st.floats(0.0, 2 * math.pi))
def test_shifting_leaves_the_surface_vicinity_of_a_half_plane_in_place(angle):
    x = lattice(5, angle, keep_below=True)
    up = np.array([-math.sin(angle), math.cos(angle)])        # rotated +y
    height = x @ up
    gradient = gradient_of(x)
    top = np.abs(height) < 1e-9
    # unconstrained, the top row would move outward (up), away from its neighbours
    free = shift(gradient, np.zeros(len(x), bool), 0.05, L0)
    assert (free[top] @ up > 1e-6 * L0).all()
    constrained = shift(gradient, top, 0.05, L0)
    assert not constrained[top].any()
    np.testing.assert_array_equal(constrained[~top], free[~top])


@SETTINGS
@given(jittered_sets(half_width=5, jitter=0.4, spacing=L0))
def test_numba_concentration_gradient_equals_the_reference(x):
    pairs = PairList.build(x, RE_LAP)
    got = kernels_surface.concentration_gradient(pairs.start, pairs.b, x, RE_N, N0)
    want = gradient_of(x)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())


def test_extrapolated_surface_reproduces_a_linear_pressure_with_its_zero_above():
    # top row at y = 0 of a half-plane lattice; P = G (l0/2 - y) must satisfy the
    # surface rows exactly (the calibration of surface_coefficient)
    x = lattice(8, 0.0, keep_below=True)
    pairs = PairList.build(x, RE_LAP)
    rij, dist = pairs.geometry(x)
    n_star = np.bincount(pairs.a, np.where(dist < RE_N, RE_N / dist - 1, 0), len(x)) + \
        np.bincount(pairs.b, np.where(dist < RE_N, RE_N / dist - 1, 0), len(x))
    surface = n_star < 0.97 * N0
    every = np.ones(len(x), bool)
    source, kappa = extrapolated_rows(surface, n_star, N0,
                                      surface_coefficient(RE_N, RE_LAP, L0),
                                      np.ones(len(x)), 0.0)
    system = ppe.assemble(pairs.a, pairs.b, dist, every, every, source, kappa, RE_LAP,
                          N0_LAP, LAM)
    pressure = 1000.0 * 9.81 * (0.5 * L0 - x[:, 1])
    residual = system.matrix @ pressure[system.unknown] - system.rhs
    rows = x[system.unknown]
    top = (np.abs(rows[:, 1]) < 1e-12) & (np.abs(rows[:, 0]) < 5 * L0)   # away from the sides
    assert top.sum() == 9 and surface[system.unknown][top].all()
    assert np.abs(residual[top]).max() < 1e-9 * 9810.0 / L0
    assert (system.rhs[surface[system.unknown]] == 0).all()


def small_column(*sets: str) -> MPSSolver:
    scene = load_scene("hydrostatic", ["fluid.spacing=0.02", "scene.gravity_ramp_time=0.0",
                                       'fluid.params.linear_solver="direct"', *sets])
    return MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))


MIRROR = ['fluid.params.gradient="mps"', 'fluid.params.surface_gradient="mirror"']


@pytest.mark.parametrize("options", [
    ["fluid.params.shifting=0.05"], ['fluid.params.surface_pressure="particle"'],
    [*MIRROR, 'fluid.params.surface_pressure="particle"'], MIRROR])
def test_numba_step_equals_the_numpy_step(options):
    fast = small_column(*options)
    slow = small_column(*options, 'fluid.params.kernels="numpy"')
    for step in range(20):
        fast.step(step * 1e-3, 1e-3)
        slow.step(step * 1e-3, 1e-3)
    np.testing.assert_allclose(fast.store.position, slow.store.position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.store.velocity, slow.store.velocity, rtol=0, atol=1e-10)
    np.testing.assert_allclose(fast.store.pressure, slow.store.pressure, rtol=1e-8, atol=1e-6)


def test_mirror_with_a_corrected_gradient_is_an_input_error():
    with pytest.raises(InputError, match="surface_gradient"):
        small_column('fluid.params.surface_gradient="mirror"')


def test_shifting_moves_positions_only():
    # one step from the same state: shifting moves the fluid but changes no velocity
    # (so the fluid's momentum is the unshifted one) and keeps every particle
    plain, shifted = small_column(), small_column("fluid.params.shifting=0.05")
    plain.step(0.0, 1e-3)
    shifted.step(0.0, 1e-3)
    np.testing.assert_array_equal(plain.store.velocity, shifted.store.velocity)
    np.testing.assert_array_equal(plain.store.kind, shifted.store.kind)
    moved = np.abs(plain.store.position - shifted.store.position).max()
    assert 0 < moved < 0.01 * plain.l0


def near_surface_pressure(*sets: str) -> np.ndarray:
    """Mean pressure of the 2nd, 3rd and 4th fluid rows from the top, away from the side
    walls, at t = 0.2 s of the H/l0 = 20 column (gravity ramped over 0.5 s), in units of
    rho g(t) l0: hydrostatics with P = 0 on the top row gives 1, 2, 3."""
    scene = load_scene("hydrostatic", ["fluid.spacing=0.01", *sets])
    fluid = MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))
    s = fluid.store
    row = np.round(s.position[:, 1] / fluid.l0 - 0.5).astype(int)
    inner = (s.kind == ParticleKind.FLUID) & (np.abs(s.position[:, 0] - 0.1) < 0.06)
    time, dt = 0.0, fluid.stable_dt()
    while time < 0.2 - 1e-9:
        fluid.step(time, dt)
        time += dt
    g = 9.81 * 0.5 * (1 - math.cos(math.pi * time / 0.5))
    return np.array([s.pressure[inner & (row == r)].mean() for r in (18, 17, 16)]) / \
        (1000.0 * g * fluid.l0)


def test_mirror_surface_gradient_gives_the_linear_profile_below_the_surface():
    # measured: truncated (eq. 6 as is) 1.67, 2.22, 3.33 -- the second row carries the
    # top row, which the truncated gradient cannot hold up; mirror 1.00, 2.00, 2.98
    # (both on eq. 6 as written, P = 0 on the top row: the defaults changed both)
    eq6 = ('fluid.params.gradient="mps"', 'fluid.params.surface_pressure="particle"')
    truncated = near_surface_pressure(*eq6)
    mirror = near_surface_pressure(*eq6, 'fluid.params.surface_gradient="mirror"')
    np.testing.assert_allclose(mirror, [1.0, 2.0, 3.0], rtol=0.03)
    assert truncated[0] > 1.3


@SETTINGS
@given(jittered_sets(half_width=5, jitter=0.4, spacing=L0), st.integers(0, 2**32 - 1))
def test_numba_surface_vicinity_equals_the_reference(x, seed):
    surface = np.random.default_rng(seed).random(len(x)) < 0.2
    pairs = PairList.build(x, RE_LAP)
    _, dist = pairs.geometry(x)
    want = surface_vicinity(pairs.a, pairs.b, dist, surface, RE_N)
    got = kernels_surface.surface_vicinity(pairs.start, pairs.b, x, surface, RE_N)
    np.testing.assert_array_equal(got, want)
    assert want[surface].all()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_compressive_surface_rows_keep_only_a_positive_source(seed):
    # surface_source = "compressive": a surface row resists compression (f > 0 kept)
    # and never pulls (f < 0 dropped); interior rows and the Robin diagonal unchanged
    rng = np.random.default_rng(seed)
    n_star = rng.uniform(0.3, 1.2, 50) * N0
    surface = n_star < 0.97 * N0
    source = rng.normal(0.0, 1e8, 50)
    c_s = surface_coefficient(RE_N, RE_LAP, L0)
    plain, kappa = extrapolated_rows(surface, n_star, N0, c_s, source, 0.0)
    kept, kappa_kept = extrapolated_rows(surface, n_star, N0, c_s, source, 0.0,
                                         compressive=True)
    assert np.array_equal(kappa, kappa_kept)
    assert np.array_equal(kept[~surface], source[~surface])
    assert np.array_equal(plain[surface], np.zeros(surface.sum()))
    assert np.array_equal(kept[surface], np.maximum(source[surface], 0.0))
