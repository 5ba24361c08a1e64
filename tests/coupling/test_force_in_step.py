"""The interface force within the fluid step (``coupling.params.force_in_step``): the
ramp from the last converged force pairs with the end-of-step boundary velocity, the
held force with the step's mean one (docs/coupling.md, section 12); the impulse the
coupling books is the one the solid received; on the real wet plate a tenth as dense as
the water the default keeps the short waves that the held force with the end velocity
grows."""

from __future__ import annotations

import numpy as np
import pytest

from coupling_fakes import (RollbackFreeLattice, RollbackSpringFluid, SpringFluidParams,
                            FreeLatticeParams)
from fsikit.errors import InputError
from fsikit.scene import load_scene, scene_from_table
from fsikit.scheduler import build_parts
from fsikit_coupling.iterative import IterativeCoupling, IterativeParams

DT = 1e-3


def scene():
    return scene_from_table({
        "scene": {"name": "fake-fsi", "end_time": 0.01, "output_interval": DT},
        "time": {"dt": DT}, "fluid": {"plugin": "spring-fluid", "spacing": 0.05},
        "solid": {"plugin": "free-lattice"}, "coupling": {"plugin": "iterative"}})


def build(**params):
    fluid = RollbackSpringFluid(scene(), SpringFluidParams(damping=300.0))
    solid = RollbackFreeLattice(scene(), FreeLatticeParams(dt=DT / 3))
    return IterativeCoupling(scene(), IterativeParams(**params), fluid=fluid,
                             solid=solid), solid


@pytest.mark.parametrize("velocity, ramped", [("end", True), ("mean", False)])
def test_auto_ramps_the_force_with_the_end_velocity_and_holds_it_with_the_mean(velocity,
                                                                               ramped):
    coupling, _ = build(boundary_velocity=velocity)
    assert coupling.params.force_in_step == "auto" and coupling.ramped is ramped


def test_a_ramp_with_the_mean_velocity_is_a_bad_input():
    with pytest.raises(InputError, match="half a step") as err:
        build(force_in_step="linear", boundary_velocity="mean")
    assert err.value.key == "coupling.params.force_in_step"


@pytest.mark.parametrize("force_in_step", ["linear", "constant"])
def test_the_booked_impulse_is_the_momentum_the_solid_received(force_in_step):
    """The fake solid starts at rest and feels only the coupling force (three sub-steps
    at their mid-point force): its momentum is the impulse the coupling books, dt
    (F^n + F^{n+1}) / 2 per step with the ramp, dt F^{n+1} held."""
    coupling, solid = build(force_in_step=force_in_step, tolerance=1e-10,
                            max_iterations=200)
    for k in range(6):
        coupling.advance(k * DT, DT)
    np.testing.assert_allclose(solid.momentum(), coupling.impulse, rtol=1e-10,
                               atol=1e-12 * np.abs(coupling.impulse).max())


def short_waves(force_in_step: str, steps: int) -> tuple[np.ndarray, bool]:
    """Largest |a_n| [m], n = 7 ... 13, of the wetted row's sine series over ``steps``
    steps of the wet plate at rho_s = 100 kg/m^3, dt = 1e-3 s, and whether it ran."""
    parts = build_parts(load_scene("wet-plate", [
        "solid.params.material.density=100.0", 'coupling.plugin="iterative"',
        f'coupling.params.force_in_step="{force_in_step}"']))
    solid, coupling = parts.solid, parts.coupling
    rest = solid.state().position.copy()
    wet = np.flatnonzero(np.abs(rest[:, 1] - rest[:, 1].min()) < 1e-9)
    x = (rest[wet, 0] - rest[wet, 0].min()) / np.ptp(rest[wet, 0])
    basis = np.sin(np.outer(np.arange(7, 14), np.pi * x)) * 2 / (len(x) - 1)
    largest = 0.0
    for k in range(steps):
        try:
            coupling.advance(k * DT, DT)
        except Exception:                        # the stop of an unstable run
            return largest, False
        w = solid.state().position[wet, 1] - rest[wet, 1]
        largest = max(largest, float(np.abs(basis @ w).max()))
    return largest, True


def test_the_light_plate_keeps_its_short_waves_quiet():
    """The 20 ms antisymmetric kick drives the long waves (and, through the clamped
    modes' shapes, a few um of n = 7 ... 13); with the default (a ramp, the end velocity)
    the short waves stay there over 40 steps, where with the force held they ring at
    omega dt > pi dry (n >= 7 at 1e-3 s), reach 127 um in the second step (14 times per
    step) and the iteration stops in the third (docs/coupling.md, section 12)."""
    quiet, ran = short_waves("auto", 40)
    assert ran and quiet < 15e-6
    loud, _ = short_waves("constant", 3)
    assert loud > 50e-6
