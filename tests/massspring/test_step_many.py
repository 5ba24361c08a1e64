"""``MassSpringSolid.step_many`` (a coupling's sub-cycle in one call) is ``count`` calls
of ``step`` bit for bit, on both backends, with gravity ramping, damping, loads that
switch within the window (then it steps one by one) and the area constraint; so is its
linearly ramped coupling force (``external_force_end``), whose impulse is the ramp's
trapezoid."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.params import parse_params
from fsikit_massspring.kernels import ramp
from fsikit_massspring.model import MassSpringSolid


class Scene:
    gravity = (0.3, -9.81)

    class meta:
        gravity_ramp_time = 0.01


def pair(table):
    return [MassSpringSolid(Scene, parse_params(MassSpringSolid.Params, table,
                                                key_prefix="solid.params"))
            for _ in range(2)]


@pytest.mark.parametrize("kernels", ["numba", "numpy"])
@pytest.mark.parametrize("options", [
    {}, {"damping": 0.3}, {"damping": 0.3, "damping_model": "axial"},
    {"loads": [{"select": "right", "force": [0.0, -1.5], "t0": 0.004, "t1": 0.2}]},
    {"volume_constraint": True, "constraint_solver": "newton"}])
def test_step_many_is_step_by_step_bit_for_bit(kernels, options):
    table = {"lattice": {"nx": 6, "ny": 4, "spacing": 0.1}, "mass": 0.1,
             "stiffness": 80.0, "jitter": 0.01, "seed": 3, "fixed": {"select": "left"},
             "volume_constraint": False, "kernels": kernels, **options}
    loop, many = pair(table)
    force = np.random.default_rng(4).normal(0.0, 0.2, loop.position.shape)
    h, count = 2.5e-4, 8
    for n in range(6):                       # across the ramp's end (t = 0.01 s)
        time = n * count * h
        external = force if n % 2 else None
        for k in range(count):
            loop.step(time + k * h, h, external)
        many.step_many(time, h, count, external)
        np.testing.assert_array_equal(many.position, loop.position)
        np.testing.assert_array_equal(many.velocity, loop.velocity)
    assert many._steps == loop._steps and many.phase_seconds["forces"] > 0


@pytest.mark.parametrize("kernels", ["numba", "numpy"])
@pytest.mark.parametrize("options", [
    {}, {"damping": 0.3},
    {"loads": [{"select": "right", "force": [0.0, -1.5], "t0": 0.004, "t1": 0.2}]},
    {"volume_constraint": True, "constraint_solver": "newton"}])
def test_a_ramped_force_is_step_by_step_with_the_ramp_at_each_end_bit_for_bit(kernels,
                                                                                options):
    """step_many with external_force_end: step k feels the ramp at k / count at its start
    and (k + 1) / count at its end, as ``step`` given that pair."""
    table = {"lattice": {"nx": 6, "ny": 4, "spacing": 0.1}, "mass": 0.1,
             "stiffness": 80.0, "jitter": 0.01, "seed": 3, "fixed": {"select": "left"},
             "volume_constraint": False, "kernels": kernels, **options}
    loop, many = pair(table)
    rng = np.random.default_rng(5)
    h, count = 2.5e-4, 8
    for n in range(4):
        time = n * count * h
        start, end = (rng.normal(0.0, 0.2, loop.position.shape) for _ in range(2))
        for k in range(count):
            loop.step(time + k * h, h, ramp(start, end, k / count),
                      ramp(start, end, (k + 1) / count))
        many.step_many(time, h, count, start, external_force_end=end)
        np.testing.assert_array_equal(many.position, loop.position)
        np.testing.assert_array_equal(many.velocity, loop.velocity)


def test_the_compiled_ramp_is_the_reference_ramp():
    table = {"lattice": {"nx": 7, "ny": 3, "spacing": 0.1}, "mass": 0.1,
             "stiffness": 80.0, "damping": 0.2, "jitter": 0.01, "seed": 2,
             "fixed": {"select": "left"}, "volume_constraint": False}
    fast, reference = (pair({**table, "kernels": name})[0] for name in ("numba", "numpy"))
    rng = np.random.default_rng(6)
    start, end = (rng.normal(0.0, 0.3, fast.position.shape) for _ in range(2))
    for solid in (fast, reference):
        solid.step_many(0.0, 2e-4, 40, start, external_force_end=end)
    np.testing.assert_allclose(fast.position, reference.position, rtol=0, atol=1e-13)
    np.testing.assert_allclose(fast.velocity, reference.velocity, rtol=0, atol=1e-11)


@settings(max_examples=25, deadline=None)
@given(count=st.integers(1, 60), seed=st.integers(0, 2 ** 16))
def test_the_impulse_of_a_ramp_is_its_trapezoid(count, seed):
    """Verlet's velocity update is the trapezoid of the force, and the springs' forces
    cancel: a free network's momentum changes by count h (F_0 + F_1) / 2 summed over the
    nodes, exactly to round-off, however many sub-steps share the ramp."""
    table = {"lattice": {"nx": 5, "ny": 3, "spacing": 0.1}, "mass": 0.1,
             "stiffness": 80.0, "jitter": 0.01, "seed": 3, "volume_constraint": False}
    solid = MassSpringSolid(Free, parse_params(MassSpringSolid.Params, table,
                                               key_prefix="solid.params"))
    rng = np.random.default_rng(seed)
    start, end = (rng.normal(0.0, 1.0, solid.position.shape) for _ in range(2))
    h = 1e-4
    solid.step_many(0.0, h, count, start, external_force_end=end)
    momentum = (solid.net.mass[:, None] * solid.velocity).sum(axis=0)
    np.testing.assert_allclose(momentum, count * h * 0.5 * (start + end).sum(axis=0),
                               rtol=1e-9, atol=1e-15)


class Free:
    gravity = (0.0, 0.0)
