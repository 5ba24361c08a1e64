"""Escaping fluid particles (fsikit_mps.escape): left the domain or isolated spray are
retired with their ids, counted, written as fluid_retired, and do not stop the run."""

import math

import numpy as np
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.params import parse_params
from fsikit.scene import scene_from_table
from fsikit.scheduler import build_parts, run_scene
from fsikit.state import ParticleKind
from fsikit_mps.escape import SprayClock, spray_time
from fsikit_mps.solver import MPSSolver

L0 = 0.02
TABLE = {"scene": {"name": "pool", "end_time": 0.01, "output_interval": 0.005},
         "time": {"dt": 1e-3},
         "fluid": {"plugin": "mps", "spacing": L0, "gravity": [0.0, -9.81]},
         "geometry": [{"type": "tank", "lower": [0.0, 0.0], "upper": [0.2, 0.2]},
                      {"type": "fluid_block", "lower": [0.0, 0.0], "upper": [0.2, 0.1]}]}


def test_spray_time_is_a_ballistic_flight_through_the_domain():
    # thrown up through H and back: 2 sqrt(2 H / g)
    assert math.isclose(spray_time(0.5, 9.81), 2 * math.sqrt(1.0 / 9.81))
    assert spray_time(0.5, 0.0) == math.inf


def test_clock_retires_outside_at_once_and_isolated_only_after_the_limit():
    clock = SprayClock()
    kind = np.array([0, 0, 0, 1], np.int8)
    ids = np.array([4, 7, 9, 2])
    lower, upper = np.zeros(2), np.ones(2)
    position = np.array([[0.5, 0.5], [0.5, 1.5], [0.2, 0.2], [5.0, 5.0]])
    n_star = np.array([0.0, 5.0, 6.0, 0.0])
    gone = clock.escaped(position, kind, ids, n_star, 0.1, lower, upper, 0.25)
    assert gone.tolist() == [False, True, False, False]      # walls are never retired
    for _ in range(2):
        gone = clock.escaped(position, kind, ids, n_star, 0.1, lower, upper, 0.25)
    assert gone[0]                                           # 0.3 s alone > 0.25 s
    # meeting a neighbour resets the clock
    n_star[0] = 1.0
    clock.escaped(position, kind, ids, n_star, 0.1, lower, upper, 0.25)
    n_star[0] = 0.0
    assert not clock.escaped(position, kind, ids, n_star, 0.1, lower, upper, 0.25)[0]


def test_a_particle_thrown_out_is_retired_counted_and_written(tmp_path):
    scene = scene_from_table(TABLE)
    fluid = MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))
    top = np.flatnonzero(fluid.store.kind == ParticleKind.FLUID)[-1]
    thrown = int(fluid.store.id[top])
    fluid.store.velocity[top] = [400.0, 0.0]      # through the right wall, out of the domain in one step
    before = int((fluid.store.kind == ParticleKind.FLUID).sum())
    fluid.step(0.0, 1e-3)
    state = fluid.state()
    assert thrown not in state.id.tolist()
    assert int((state.kind == ParticleKind.FLUID).sum()) == before - 1
    assert fluid.retired == {"outflow": 0, "escape": 1}
    assert fluid.diagnostics()["fluid_retired"].value == 1.0

    # the same through the scheduler: no divergence, the count in the run file
    parts = build_parts(scene)
    parts.fluid.store.velocity[top] = [400.0, 0.0]
    result = run_scene(scene, out=tmp_path / "t.nc", parts=parts)
    assert result.status == "finished" and result.retired["escape"] == 1
    with xr.open_dataset(tmp_path / "t.nc") as ds:
        assert ds.fluid_retired.values[-1] == 1
        assert "escape" in ds.fluid_retired.long_name and \
            "outflow" in ds.fluid_retired.long_name
        assert np.isnan(ds.fluid_position.values[-1, thrown]).all()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_clock_counts_each_id_across_growing_ids(seed):
    """Consistency test: the clock, stored by id and grown in place as an inflow adds
    new ids, gives each id the time a per-id dictionary counts (reset when it has a
    neighbour), whatever the order of the slots."""
    rng = np.random.default_rng(seed)
    clock, seconds, dt, limit = SprayClock(), {}, 1e-3, 2.5e-3
    ids = np.arange(5)
    for _ in range(12):
        ids = rng.permutation(np.concatenate([ids, ids.max() + 1 + np.arange(
            rng.integers(0, 6))]))
        isolated = rng.random(len(ids)) < 0.7
        kind = np.full(len(ids), ParticleKind.FLUID)
        gone = clock.escaped(np.zeros((len(ids), 2)), kind, ids,
                             np.where(isolated, 0.0, 1.0), dt, np.full(2, -1.0),
                             np.full(2, 1.0), limit)
        for i, alone in zip(ids, isolated):
            seconds[i] = seconds.get(i, 0.0) + dt if alone else 0.0
        assert np.array_equal(gone, [seconds[i] > limit for i in ids])
        assert len(clock.alone) <= ids.max() + 1 + ids.max() // 8   # an eighth spare
