"""Iterative coupling against fakes: the converged step is the monolithic (implicit)
step of a linear fluid model, also where the weak scheme diverges (an added-mass-like
dashpot heavier than the solid); the stop / accept guard; parts without rollback."""

from __future__ import annotations

import numpy as np
import pytest

from coupling_fakes import (FreeLattice, FreeLatticeParams, RollbackFreeLattice,
                            RollbackSpringFluid, SpringFluid, SpringFluidParams)
from fsikit.errors import Diverged, InputError
from fsikit.scene import scene_from_table
from fsikit_coupling.iterative import IterativeCoupling, IterativeParams
from fsikit_coupling.weak import WeakCoupling, WeakParams

L0 = 0.05
DT = 1e-3


def scene():
    return scene_from_table({
        "scene": {"name": "fake-fsi", "end_time": 0.01, "output_interval": DT},
        "time": {"dt": DT}, "fluid": {"plugin": "spring-fluid", "spacing": L0},
        "solid": {"plugin": "free-lattice"}, "coupling": {"plugin": "iterative"}})


def build(damping, scheme=IterativeCoupling, **params):
    fluid = RollbackSpringFluid(scene(), SpringFluidParams(damping=damping))
    solid = RollbackFreeLattice(scene(), FreeLatticeParams(dt=DT))   # one sub-step
    options = (IterativeParams(**params) if scheme is IterativeCoupling
               else WeakParams())
    return scheme(scene(), options, fluid=fluid, solid=solid), fluid, solid


def monolithic_step(coupling, x, v, dt, start_force=None):
    """(x', v') of the implicit step m v' = m v + dt F_s, x' = x + dt v', with the fake's
    F_p = -k (x_p - c) - b v_p + push at the end, F' = W^T F_p(W x', W v'), and F_s = F'
    (force held) or, given the last step's converged node force F^n, the sub-step's mean
    of the ramp (F^n + F') / 2 (the fake solid takes one sub-step, at its mid-point
    force): one linear solve."""
    p = coupling.fluid.p
    W = coupling.surface.matrix.toarray()
    m = coupling.solid.mass[:, None]
    share = 1.0 if start_force is None else 0.5
    A = np.diag(m[:, 0]) + share * dt * (p.stiffness * dt + p.damping) * (W.T @ W)
    g = W.T @ (-p.stiffness * (W @ x - np.asarray(p.centre)) + np.asarray(p.push))
    rhs = m * v + share * dt * g
    if start_force is not None:
        rhs = rhs + 0.5 * dt * start_force
    v_new = np.linalg.solve(A, rhs)
    return x + dt * v_new, v_new


@pytest.mark.parametrize("force_in_step", ["constant", "linear"])
@pytest.mark.parametrize("method", ["iqn-ils", "aitken", "constant"])
@pytest.mark.parametrize("damping", [0.3, 3000.0])
def test_converged_steps_are_the_monolithic_steps(method, damping, force_in_step):
    """damping 3000 N s/m^2 makes dt b / m about 3-6: an added mass several times the
    solid's, where the weak scheme diverges (next test); the iterative one still gives
    the implicit step, to its tolerance, with the force held over the step or ramped
    from the last converged one (the first step holds it: no force before it)."""
    coupling, fluid, solid = build(damping, acceleration=method, tolerance=1e-10,
                                   max_iterations=400, relaxation=0.1,
                                   force_in_step=force_in_step)
    x, v = solid.x.copy(), solid.v.copy()
    for k in range(5):
        start = (coupling.node_force.copy() if force_in_step == "linear" and k
                 else None)
        coupling.advance(k * DT, DT)
        x, v = monolithic_step(coupling, x, v, DT, start)
        scale = np.abs(v).max()
        np.testing.assert_allclose(solid.v, v, atol=1e-7 * scale)
        np.testing.assert_allclose(solid.x, x, atol=1e-9)
    assert coupling.residual <= 1e-10


def test_weak_diverges_where_iterative_runs():
    weak, _, weak_solid = build(3000.0, scheme=WeakCoupling)
    strong, _, strong_solid = build(3000.0, tolerance=1e-8)
    for k in range(40):
        weak.advance(k * DT, DT)
        strong.advance(k * DT, DT)
    assert np.abs(weak_solid.v).max() > 1e6 * np.abs(strong_solid.v).max()


def test_iqn_ils_reuse_lowers_the_iterations():
    """On a linear interface the last steps' secant columns carry over: after the first
    step the IQN-ILS iterations drop."""
    coupling, _, _ = build(3000.0, tolerance=1e-8, time_steps_reused=10)
    counts = []
    for k in range(6):
        coupling.advance(k * DT, DT)
        counts.append(coupling.iterations)
    assert max(counts[2:]) < counts[0]


def test_no_convergence_stops_with_a_clear_message_or_is_accepted_and_counted():
    coupling, _, _ = build(3000.0, max_iterations=2)
    with pytest.raises(Diverged, match="did not converge.*max_iterations = 2"):
        coupling.advance(0.0, DT)
    coupling, _, _ = build(3000.0, max_iterations=2, on_no_convergence="accept")
    with pytest.warns(RuntimeWarning, match="step accepted"):
        coupling.advance(0.0, DT)
        coupling.advance(DT, DT)
    diagnostics = coupling.diagnostics()
    assert diagnostics["coupling_unconverged_steps"].value == 2
    assert diagnostics["coupling_iterations"].value == 2
    assert diagnostics["coupling_residual"].value > coupling.params.tolerance


def test_an_accepted_step_ends_on_its_best_iterate_not_its_last():
    """Unrelaxed fixed-point iterations against an added mass several times the solid's
    grow the residual; an accepted step is the trial with the smallest residual (run
    again: one more fluid solve), so the solid does not keep the worst iterate."""
    coupling, _, solid = build(3000.0, acceleration="constant", relaxation=1.0,
                               max_iterations=5, on_no_convergence="accept")
    residuals, trial = [], coupling._trial

    def recorded(time, dt, force):
        answer = trial(time, dt, force)
        image, x = answer[coupling.active].ravel(), force[coupling.active].ravel()
        residuals.append(np.linalg.norm(image - x) / np.linalg.norm(image))
        return answer

    coupling._trial = recorded
    with pytest.warns(RuntimeWarning, match="step accepted"):
        coupling.advance(0.0, DT)
    assert residuals[4] > residuals[0]                 # the iteration diverges
    assert len(residuals) == 6 and coupling.iterations == 6
    assert coupling.residual == pytest.approx(min(residuals[:5]), rel=1e-9)
    assert residuals[5] == pytest.approx(min(residuals[:5]), rel=1e-9)


def test_parts_without_rollback_are_a_bad_input():
    fluid = SpringFluid(scene(), SpringFluidParams())
    solid = FreeLattice(scene(), FreeLatticeParams())
    with pytest.raises(InputError, match="checkpoint"):
        IterativeCoupling(scene(), IterativeParams(), fluid=fluid, solid=solid)


def test_a_non_finite_interface_force_stops_the_run_as_a_guard():
    coupling, fluid, _ = build(0.3)
    fluid.boundary_force = lambda x, v: np.full_like(x, np.nan)
    with pytest.raises(Diverged, match="non-finite interface force"):
        coupling.advance(0.0, DT)
