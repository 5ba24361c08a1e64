"""The hydrostatic Neumann condition at walls and bodies (fsikit_mps.wall_gravity): a
fluid at rest next to a wall is an exact discrete solution of the PPE, at any rotation
of the lattice and any direction of gravity."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from fsikit.particles import PairList
from fsikit_mps import ppe
from fsikit_mps.kernels import lattice_constants
from fsikit_mps.operators import divergence, divergence_normalisation
from fsikit_mps import kernels_wall_gravity
from fsikit_mps.wall_gravity import gravity_divergence_shift

L0, RHO, DT = 0.01, 1000.0, 1.0e-3
RE_N, RE_LAP = 2.1 * L0, 3.1 * L0


def half_plane(angle: float) -> tuple[np.ndarray, np.ndarray]:
    """(positions (N, 2) [m], kind (N,): 0 fluid, 1 wall row, 2 dummy): fluid rows at
    y = 0.5 .. 11.5 l0, the wall row at -0.5 l0 and three dummy rows below it, the
    Laplacian's reach (a tank's floor, or a body's face with its surface row and
    backing), rotated by ``angle``."""
    i, j = np.meshgrid(np.arange(-15, 16), np.arange(-4, 12))
    local = np.stack([i.ravel(), j.ravel() + 0.5], axis=1) * L0
    kind = np.where(local[:, 1] > 0, 0, np.where(local[:, 1] > -L0, 1, 2))
    c, s = np.cos(angle), np.sin(angle)
    return local @ np.array([[c, s], [-s, c]]), kind


def residual(angle: float, g: np.ndarray, neumann: bool,
             rate: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(R [Pa/m^2], local y [m]) of the rows far from the lattice's cut edges: the
    PPE's ``-<lap P>_i - f_i`` for P = rho g . r and the rest state's mixed source
    ``f = -(rho/dt) div u*`` (u* = g dt on the fluid, 0 on the wall), with the Neumann
    shift of the divergence or without it; ``rate``: the density-rate divergence
    (fsikit_mps.kernels_density_rate) with its share of the shift."""
    x, kind = half_plane(angle)
    fluid, wall, dummy = kind == 0, kind == 1, kind == 2
    pressure = ~dummy
    a, b = np.array(sorted(cKDTree(x).query_pairs(RE_LAP * (1 + 1e-9)))).T
    rij = x[b] - x[a]
    dist = np.hypot(rij[:, 0], rij[:, 1])
    n0 = divergence_normalisation(RE_N, L0, rate)
    n0_lap, lam = lattice_constants(RE_LAP, L0)
    u_star = np.where(fluid[:, None], g * DT, 0.0)
    pp = pressure[a] & pressure[b]
    div = divergence(a[pp], b[pp], rij[pp], dist[pp], u_star, RE_N, n0, len(x), rate)
    if neumann:
        div += gravity_divergence_shift(a, b, x, fluid, wall, dummy, pressure, g, DT,
                                        RE_N, n0, RE_LAP, n0_lap, lam, rate)
    source = -(RHO / DT) * div
    system = ppe.assemble(a, b, dist, pressure, pressure, source, 0.0, RE_LAP, n0_lap, lam)
    p = RHO * x @ g
    r = system.matrix @ p[system.unknown] - system.rhs
    c, s = np.cos(angle), np.sin(angle)
    local = x[system.unknown] @ np.array([[c, -s], [s, c]])
    inner = (np.abs(local[:, 0]) < 11 * L0) & (local[:, 1] < 7 * L0)
    return r[inner], local[inner, 1]


@settings(max_examples=25, deadline=None)
@given(angle=st.floats(0.0, 2.0 * np.pi), direction=st.floats(0.0, 2.0 * np.pi),
       rate=st.booleans())
def test_fluid_at_rest_next_to_a_wall_solves_the_ppe(angle, direction, rate):
    """With the Neumann condition the hydrostatic field of any gravity is the PPE's
    solution at rest on every row, the wall row and the rows next to it included, with
    either form of the divergence."""
    g = 9.81 * np.array([np.cos(direction), np.sin(direction)])
    r, _ = residual(angle, g, neumann=True, rate=rate)
    assert np.abs(r).max() < 1e-9 * RHO * 9.81 / L0


def test_the_divergence_alone_misses_the_rows_next_to_the_wall():
    """Without it (gravity only in the divergence against the wall) the residual is the
    one fsikit_mps.wall_gravity states, +0.23 rho g / l0 on the wall row and -0.22 on
    the first fluid row under a floor; zero from the third row on."""
    r, y = residual(0.0, np.array([0.0, -9.81]), neumann=False)
    scale = RHO * 9.81 / L0
    wall_row = np.isclose(y, -0.5 * L0)
    first = np.isclose(y, 0.5 * L0)
    deep = y > 2.0 * L0
    assert np.allclose(r[wall_row] / scale, 0.23, atol=0.01)
    assert np.allclose(r[first] / scale, -0.22, atol=0.01)
    assert np.abs(r[deep]).max() < 1e-9 * scale


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_numba_twin_equals_the_reference(seed):
    """The fused kernel gives the NumPy reference's shift on a jittered set with every
    kind of particle."""
    rng = np.random.default_rng(seed)
    x, kind = half_plane(rng.uniform(0, 2 * np.pi))
    x = x + rng.uniform(-0.2, 0.2, x.shape) * L0
    fluid, wall, dummy = kind == 0, kind == 1, kind == 2
    a, b = np.array(sorted(cKDTree(x).query_pairs(RE_LAP * 1.2))).T
    g = rng.normal(size=2) * 9.81
    n0, _ = lattice_constants(RE_N, L0)
    n0_lap, lam = lattice_constants(RE_LAP, L0)
    rate = bool(rng.integers(2))                        # either divergence form
    args = (x, fluid, wall, dummy, ~dummy, g, DT, RE_N, n0, RE_LAP, n0_lap, lam, rate)
    reference = gravity_divergence_shift(a, b, *args)
    rows = PairList.from_pairs(a, b, RE_LAP * 1.2, x)
    fused = kernels_wall_gravity.gravity_divergence_shift(rows.start, rows.b, *args)
    assert np.allclose(fused, reference, rtol=1e-10, atol=1e-12 * np.abs(reference).max())
