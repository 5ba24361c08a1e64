"""Confined and open flows: the PPE rows without a free surface, the pressure floor,
the slip-free wall divergence, periodic channels end to end, the outflow buffer and the
mass balance (docs/mps.md, "Confined and open flows")."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.params import parse_params
from fsikit.particles import (MassBalance, OutflowBuffer, PairList, ParticleStore,
                              box_lattice, enter_outflow, line_particles, retire_outflow)
from fsikit.particles.geometry import Outflow, WallLine
from fsikit.scene import scene_from_table
from fsikit.state import ParticleKind
from fsikit_mps.confined import confined_rows
from fsikit_mps.operators import divergence, divergence_normalisation
from fsikit_mps.pressure_floor import felt_pressure
from fsikit_mps.solver import MPSSolver
from fsikit_mps.validation_confined import poiseuille_series
from fsikit_mps.wall_divergence import boundary_normals, tangential_divergence

L0 = 0.01


def test_closed_domain_gets_a_mean_free_source_and_one_pinned_particle():
    pressure_particle = np.array([True, True, True, True, False])
    none = np.zeros(5, bool)
    source = np.array([1.0, 2.0, 3.0, 6.0, 9.0])
    surface, unknown, f, kappa = confined_rows(pressure_particle, none, none, source, 0.0)
    assert not surface.any()
    assert unknown.tolist() == [False, True, True, True, False]    # the first is pinned
    assert f[:4].sum() == pytest.approx(0.0)
    # with a Dirichlet particle (an outflow buffer) nothing is pinned or shifted
    dirichlet = np.array([False, False, False, True, False])
    _, unknown, f, _ = confined_rows(pressure_particle, dirichlet, none, source, 0.0)
    assert unknown.tolist() == [True, True, True, False, False]
    np.testing.assert_array_equal(f, source)
    # edge boundary particles carry no source
    edge = np.array([False, True, False, False, False])
    _, _, f, _ = confined_rows(pressure_particle, dirichlet, edge, source, 0.0)
    assert f[1] == 0.0 and f[2] == 3.0


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=4, max_size=4), st.floats(1.0, 1e5))
def test_pressure_floor(values, background):
    p = np.asarray(values)
    near = np.array([True, False, True, False])
    # background 0: max(P, 0) everywhere, exactly the clamp without a background
    np.testing.assert_array_equal(felt_pressure(p, True, 0.0, lambda: near),
                                  np.maximum(p, 0.0))
    felt = felt_pressure(p, True, background, lambda: near)
    np.testing.assert_array_equal(felt[near], np.maximum(p[near], 0.0))
    np.testing.assert_array_equal(felt[~near], np.maximum(p[~near], -background))
    np.testing.assert_array_equal(felt_pressure(p, False, background, lambda: near), p)


def _fluid_over_wall(phase: float) -> tuple[np.ndarray, np.ndarray]:
    """Four fluid rows shifted by ``phase`` l0 along x over a wall row and two dummy
    rows (positions, kinds)."""
    fluid = box_lattice((0.0, 0.0), (0.3, 0.04), L0) + [phase * L0, 0.0]
    wall, kind = line_particles(WallLine("wall_line", (-0.05, 0.0), (0.35, 0.0), "right"),
                                L0, 2)
    return (np.concatenate([fluid, wall]),
            np.concatenate([np.full(len(fluid), ParticleKind.FLUID, np.int8), kind]))


@settings(max_examples=20, deadline=None)
@given(st.floats(0.0, 1.0), st.booleans())
def test_sliding_along_a_wall_is_no_divergence(phase, rate):
    """Either divergence form (``rate``: the density rate) less the walls' tangential
    slip is zero for fluid rows sliding along a wall."""
    x, kind = _fluid_over_wall(phase)
    u = np.where((kind == ParticleKind.FLUID)[:, None], [0.1, 0.0], 0.0)
    re = 2.1 * L0
    n0 = divergence_normalisation(re, L0, rate)
    pairs = PairList.build(x, re)
    rij, dist = pairs.geometry(x)
    pressure = kind != ParticleKind.DUMMY
    pp = pressure[pairs.a] & pressure[pairs.b]
    div = divergence(pairs.a[pp], pairs.b[pp], rij[pp], dist[pp], u, re, n0, len(x), rate)
    normal = boundary_normals(pairs.a, pairs.b, x, kind == ParticleKind.WALL,
                              kind == ParticleKind.DUMMY, re)
    fixed = div - tangential_divergence(pairs.a, pairs.b, x, u, kind == ParticleKind.FLUID,
                                        normal, re, n0, rate)
    middle = (kind == ParticleKind.FLUID) & (x[:, 0] > 0.05) & (x[:, 0] < 0.25)
    assert np.abs(fixed[middle]).max() < 1e-10
    if 0.05 < phase < 0.45:           # off the symmetric phases the plain sum sees a source
        assert np.abs(div[middle]).max() > 1e-3


def periodic_channel(kernels: str, **extra):
    table = {"scene": {"end_time": 1.0}, "time": {"dt": 1e-3},
             "fluid": {"plugin": "mps", "spacing": L0, "gravity": [0.0, 0.0],
                       "kinematic_viscosity": 0.0,
                       "params": {"free_surface": "none", "background_pressure": 1e5,
                                  "kernels": kernels, **extra}},
             "geometry": [
                 {"type": "periodic", "x": [0.0, 0.1]},
                 {"type": "fluid_block", "lower": [0.0, 0.0], "upper": [0.1, 0.06],
                  "velocity": [1.0, 0.0]},
                 {"type": "wall_line", "start": [0.0, 0.0], "end": [0.1, 0.0],
                  "side": "right"},
                 {"type": "wall_line", "start": [0.0, 0.06], "end": [0.1, 0.06],
                  "side": "left"}]}
    scene = scene_from_table(table)
    return MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))


@pytest.mark.parametrize("kernels", ["numba", "numpy"])
def test_periodic_channel_carries_a_uniform_flow_round_and_round(kernels):
    fluid = periodic_channel(kernels)
    start = fluid.state()
    for k in range(250):                  # 0.25 m travelled: two and a half periods
        fluid.step(k * 1e-3, 1e-3)
    end = fluid.state()
    assert len(end.id) == len(start.id)
    np.testing.assert_array_equal(np.sort(end.id), np.sort(start.id))
    moving = end.kind == ParticleKind.FLUID
    assert np.all((end.position[moving, 0] >= 0.0) & (end.position[moving, 0] < 0.1))
    assert np.abs(end.velocity[moving, 0] - 1.0).max() < 1e-3
    assert np.abs(end.velocity[moving, 1]).max() < 1e-3
    assert np.abs(end.pressure).max() < 10.0        # rho U^2 / 2 = 500 Pa


def test_poiseuille_series_starts_at_rest_and_ends_in_the_parabola():
    y = np.linspace(0.0, 1e-3, 11)
    force, nu, width = 2e-4, 1e-6, 1e-3
    steady = force / (2 * nu) * y * (width - y)
    np.testing.assert_allclose(poiseuille_series(y, 0.0, force, nu, width, terms=2000),
                               0.0, atol=1e-3 * steady.max())
    np.testing.assert_allclose(poiseuille_series(y, 50.0, force, nu, width), steady,
                               atol=1e-12)


def test_outflow_buffer_holds_extrapolates_and_retires():
    fluid = box_lattice((0.0, 0.0), (0.1, 0.04), L0)
    store = ParticleStore.from_arrays(fluid, np.tile([0.2, 0.0], (len(fluid), 1)),
                                      np.full(len(fluid), ParticleKind.FLUID, np.int8))
    balance = MassBalance.at_start(store.kind, 0.1)
    buffer = OutflowBuffer.facing(Outflow("outflow", (0.07, 0.0), (0.1, 0.04)), fluid)
    assert (buffer.axis, buffer.side) == (0, -1)      # the fluid enters at x = 0.07
    assert enter_outflow(store, [buffer]) == 12        # three columns of four
    store.velocity[store.kind == ParticleKind.FLUID, 0] = np.repeat(
        [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.3], 4)       # the two columns upstream: 0.1, 0.3
    buffer.extrapolate(store, L0)
    out = store.kind == ParticleKind.OUTFLOW
    np.testing.assert_allclose(store.velocity[out, 0], 0.2)   # mean of the 2 l0 band
    store.position[out] += [0.02, 0.0]                 # the last column leaves the box
    assert retire_outflow(store, [buffer]) == 8
    into, left, stored = balance.of(store)
    assert (into, left) == (0.0, pytest.approx(1.2)) and stored == pytest.approx(2.8)


def test_restart_of_a_channel_with_an_inflow_is_exact(tmp_path):
    """0..T in one run equals 0..T/2 then --restart to T: the inflow buffer's state is
    its particles (fsikit.particles.boundaries), so the same particles are created at
    the same steps and the fields agree to round-off."""
    from fsikit.cli import main
    import xarray as xr

    whole, half = tmp_path / "whole.nc", tmp_path / "half.nc"
    common = ["--set", "scene.output_interval=0.05", "--quiet"]
    assert main(["run", "channel-flow", "--set", "scene.end_time=0.3", "--out",
                 str(whole), *common]) == 0
    assert main(["run", "channel-flow", "--set", "scene.end_time=0.15", "--out",
                 str(half), *common]) == 0
    assert main(["run", "--restart", str(half), "--set", "scene.end_time=0.3",
                 *common]) == 0
    a, b = xr.load_dataset(whole), xr.load_dataset(half)
    np.testing.assert_allclose(a.time.values, b.time.values, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(a.fluid_kind.values[-1], b.fluid_kind.values[-1])
    alive = np.isfinite(a.fluid_position.values[-1][:, 0])
    np.testing.assert_array_equal(alive, np.isfinite(b.fluid_position.values[-1][:, 0]))
    np.testing.assert_allclose(b.fluid_position.values[-1][alive],
                               a.fluid_position.values[-1][alive], rtol=0, atol=1e-10)
    np.testing.assert_allclose(b.fluid_mass_in.values, a.fluid_mass_in.values, rtol=1e-12)
