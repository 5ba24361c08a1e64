"""Weak (explicit, one-pass) fluid-solid coupling with solid sub-cycling (paper section 5).

One coupled step of length dt = dt_fluid, exactly the paper's four steps::

    1. x_p, v_p = W x_nodes, W v_nodes        wetted surface -> moving boundary particles
       fluid.step(t, dt)                      MPS step with those particles as walls
    2. F_nodes = W^T F_p                      F_p = fluid.solid_boundary_force(): pressure
                                              on the particle's wetted face, -P(y_p) A_p,
                                              + viscous force (eq. 13 rhs)
    3. n = ceil(dt / dt_solid) solid steps of h = dt / n, each with F_nodes held constant
    4. repeat

W is the interpolation map of :mod:`fsikit_coupling.surface`; its rows sum to one, so
the impulse dt sum_p F_p that the fluid gives the boundary particles is exactly the
impulse the solid's nodes receive. The scheme talks to the parts only through
:class:`fsikit.interfaces.FluidSolver` and :class:`fsikit.interfaces.SolidModel`.

Typical scene::

    [coupling]
    plugin = "weak"
    [coupling.params]
    wetted = "free-edges"       # edges between two fixed nodes are the fluid's own walls
    boundary_spacing = 1.0      # particle spacing along the surface, in units of l0
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from time import perf_counter
from typing import Any, Literal

import numpy as np

from fsikit.errors import InputError
from fsikit.params import non_negative, param, positive
from fsikit.state import CouplingState, Diagnostic, StateArray
from fsikit.subcycle import substeps
from fsikit_coupling.carve import carve
from fsikit_coupling.surface import SurfaceMap, Wetted, build_surface_map


@dataclass(frozen=True)
class WeakParams:
    """Options of the weak coupling scheme."""

    wetted: Wetted = param("free-edges", doc="which edges of the solid's boundary polygon "
                           "carry moving boundary particles: 'free-edges' (edges with at "
                           "least one free node) or 'all-edges'")
    boundary_spacing: float = param(1.0, check=positive,
                                    doc="largest spacing of the boundary particles along "
                                        "the wetted surface at rest, in units of "
                                        "fluid.spacing l0 (each edge is split into "
                                        "ceil(L / (s l0)) equal parts)")
    backing: bool = param(True, doc="also place particles on the l0 lattice inside the "
                          "solid's body (its spring triangles), so that the wetted "
                          "surface has the full number density a wall's dummy layers "
                          "give it; false: the surface row only")
    face_offset: float = param(0.0, unit="l0", check=non_negative,
                               doc="the wetted face, where the fluid's pressure acts on "
                                   "the solid, lies this far in front of the boundary "
                                   "polygon on the fluid's side, in units of l0. 0: the "
                                   "face is the body's outline through its outer nodes, "
                                   "the one its mass and stiffness belong to (the scene "
                                   "convention, docs/coupling.md section 9); the surface "
                                   "particles sit l0/2 behind it, as a wall's row sits "
                                   "behind its face, and the fluid is carved to l0/2 in "
                                   "front of it. 0.5: the first round's layout, particles "
                                   "on the nodes and the face l0/2 in front")
    relaxation: float = param(
        1.0, check=(lambda v: 0 < v <= 1, "in (0, 1]"),
        doc="omega of the force handed to the solid, F^n = omega F_fluid^n + (1 - "
            "omega) (F^(n-1) - dW^n), dW^n the change of the node's weight m g(t) over "
            "the step (1 = the paper's weak coupling). It is the solid integrated with an "
            "artificial added mass m* = m (1 - omega) / omega (Idelsohn et al. 2009): "
            "the explicit step is unstable once the fluid's added mass m_a exceeds "
            "about the solid's own mass m, and stable for m* > (m_a - m) / 2; omega = "
            "m / (m + m_a) cancels the added-mass feedback. A steady force is passed on "
            "unchanged and weight and buoyancy rise together (docs/coupling.md, "
            "'Added mass')")
    carve: bool = param(True, doc="remove, when the coupling is built, the fluid particles "
                        "that overlap the solid's body (closer than (face_offset + 1/2) l0 "
                        "to it; their number is coupling_carved_particles); false: keep "
                        "them (docs/coupling.md, 'Scene convention')")
    boundary_velocity: Literal["end", "mean"] = param(
        "end", doc="the solid velocity the fluid's boundary particles carry: 'end', the "
                   "nodes' velocity at the end of the last solid sub-step, or 'mean', "
                   "their displacement over the last coupled step divided by dt (the "
                   "sub-steps' average, as SPHinXsys' AverageVelocityAndAcceleration "
                   "gives its fluid). A stiff solid sub-cycled hundreds of times per "
                   "fluid step vibrates within the step; 'end' hands the fluid a random "
                   "phase of that vibration (docs/coupling.md, 'Benchmarks')")
    backing_pressure: bool = param(False, doc="backing particles, and the surface "
                                   "particles of a dry face, join the pressure equation "
                                   "like wall particles (true) or enter the number "
                                   "density only, like dummies (false: a surface particle "
                                   "solves the pressure equation only while fluid stands "
                                   "within re in front of its face). A body that deforms "
                                   "fast gets a spurious interior pressure with true, and "
                                   "a thin body's dry row pulls the water's pressure down "
                                   "through it (docs/coupling.md section 11); a closed "
                                   "tube whose only free surface is a membrane's dry "
                                   "side needs true, since the dry-side backing row is "
                                   "its P = 0 reference")


class WeakCoupling:
    """Fluid step, fluid force on the wetted nodes, solid sub-steps (paper section 5)."""

    Params = WeakParams

    def __init__(self, scene: Any, params: WeakParams, *, fluid: Any = None,
                 solid: Any = None):
        if fluid is None or solid is None:
            raise ValueError("weak coupling needs both a fluid and a solid part")
        self.fluid, self.solid, self.params = fluid, solid, params
        topology = solid.topology()
        self.carved = self._carve(scene.fluid.spacing, topology) if params.carve else 0
        self.surface: SurfaceMap = build_surface_map(
            solid.state().position, topology.boundary, topology.fixed, topology.springs,
            spacing=params.boundary_spacing * scene.fluid.spacing, wetted=params.wetted,
            backing=params.backing, face_offset=params.face_offset * scene.fluid.spacing)
        self._density_only = (np.zeros(self.surface.count, bool) if params.backing_pressure
                              else self.surface.backing)
        self.l0 = scene.fluid.spacing
        self._gravity_at = scene.gravity_at
        self._mass = np.asarray(topology.mass, float)[:, None]       # [kg/m] per node
        self._last_time: float | None = None
        self.node_force = np.zeros_like(solid.state().position)   # [N/m], last step
        self.impulse = np.zeros(2)          # [N s/m] on the solid since construction
        self.substeps = 0
        self._mean_velocity: np.ndarray | None = None   # [m/s], boundary_velocity = "mean"
        # wall seconds of the scheme's own work (fsikit.interfaces.WorkCounters)
        self.phase_seconds = {"boundary": 0.0, "forces": 0.0}
        self._place_boundary()

    def _carve(self, l0: float, topology: Any) -> int:
        """Remove the fluid particles that overlap the solid's body, closer than
        (face_offset + 1/2) l0 to it (fsikit_coupling.carve); their number."""
        state, removed = carve(self.fluid.state(), self.solid.state().position,
                               topology.springs, topology.fixed,
                               (self.params.face_offset + 0.5) * l0, l0)
        if removed:
            self.fluid.restore(state)
            warnings.warn(f"coupling: {removed} fluid particles overlapping the solid were "
                          "removed (closer than the wetted face plus l0/2 to its body; "
                          "coupling_carved_particles in the output)", UserWarning,
                          stacklevel=2)
        return removed

    def _place_boundary(self) -> None:
        """Copy the wetted surface onto the fluid's moving boundary particles."""
        state = self.solid.state()
        face_point, face_area = self.surface.faces(state.position,
                                                   self.params.face_offset * self.l0)
        velocity = state.velocity if self._mean_velocity is None else self._mean_velocity
        self.fluid.set_solid_boundary(self.surface.positions(state.position),
                                      self.surface.positions(velocity),
                                      density_only=self._density_only,
                                      face_point=face_point, face_area=face_area,
                                      wetted_only=not self.params.backing_pressure)

    def stable_dt(self) -> float:
        """The fluid's limit: the solid meets its own by sub-cycling."""
        return self.fluid.stable_dt()

    def advance(self, time: float, dt: float) -> None:
        """One coupled step from ``time`` to ``time + dt`` [s] (steps 1-3 above)."""
        started = perf_counter()
        self._place_boundary()                                             # step 1
        self.phase_seconds["boundary"] += perf_counter() - started
        self.fluid.step(time, dt)
        started = perf_counter()
        fluid_force = self.surface.node_forces(self.fluid.solid_boundary_force())  # 2
        omega = self.params.relaxation
        if omega < 1.0 and self._last_time is not None:      # the first step: unrelaxed
            weight_change = self._mass * (self._gravity_at(time)
                                          - self._gravity_at(self._last_time))
            fluid_force = omega * fluid_force + (1.0 - omega) * (self.node_force
                                                                 - weight_change)
        self.node_force = fluid_force
        self._last_time = time
        self.impulse = self.impulse + dt * self.node_force.sum(axis=0)
        self.phase_seconds["forces"] += perf_counter() - started
        self._solid_substeps(time, dt, self.node_force)                    # step 3

    def _solid_substeps(self, time: float, dt: float, force: np.ndarray,
                        force_end: np.ndarray | None = None) -> None:
        """n = ceil(dt / dt_solid) solid steps of dt / n under ``force`` (M, 2) [N/m]
        held or, with ``force_end``, varying linearly from ``force`` at ``time`` to
        ``force_end`` at ``time + dt`` (the solid's ``step_many`` ramps it, a solid
        without one gets each sub-step's mid-point force); with boundary_velocity =
        "mean", remember the nodes' mean velocity over them."""
        start = self.solid.state().position
        self.substeps, h = substeps(dt, self.solid.substep_dt())
        n = self.substeps
        if hasattr(self.solid, "step_many"):       # the same steps in one call
            if force_end is None:
                self.solid.step_many(time, h, n, force)
            else:
                self.solid.step_many(time, h, n, force, external_force_end=force_end)
        else:
            for k in range(n):
                w = (k + 0.5) / n
                self.solid.step(time + k * h, h, force if force_end is None
                                else (1.0 - w) * force + w * force_end)
        if self.params.boundary_velocity == "mean":
            self._mean_velocity = (self.solid.state().position - start) / dt

    def state(self) -> CouplingState:
        """The scheme's own history (:class:`fsikit.interfaces.CouplingHistory`): the
        force F^(n-1) the next step relaxes towards, the time its weight refers to
        (NaN before the first step: the next force passes unrelaxed), the impulse so
        far and, with boundary_velocity = "mean", the nodes' velocity the next step
        hands the fluid."""
        last = np.nan if self._last_time is None else self._last_time
        state = {
            "node_force": StateArray(self.node_force.copy(), ("node", "xy"), "N m-1",
                                     "force on each node in the last step, F^(n-1)"),
            "force_time": StateArray(np.asarray(last, float), (), "s",
                                     "start of the last step (NaN: none yet)"),
            "impulse": StateArray(self.impulse.copy(), ("xy",), "N s m-1",
                                  "impulse of the fluid force on the solid so far"),
        }
        if self.params.boundary_velocity == "mean":
            velocity = (self.solid.state().velocity if self._mean_velocity is None
                        else self._mean_velocity)
            state["mean_velocity"] = StateArray(
                np.array(velocity, float), ("node", "xy"), "m s-1",
                "nodes' mean velocity over the last step, handed to the fluid next")
        return state

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Continue from :meth:`state`'s values (a restart, after the fluid's and the
        solid's restores); a name missing leaves that history as at a start."""
        nodes = self.node_force.shape
        for name, shape in (("node_force", nodes), ("force_time", ()), ("impulse", (2,)),
                            ("mean_velocity", nodes)):
            if name in state and np.shape(state[name]) != shape:
                raise InputError(f"the restart frame's coupling state {name} has shape "
                                 f"{np.shape(state[name])}, this coupling needs {shape} "
                                 f"(another solid?)", key="--restart")
        if "node_force" in state:
            self.node_force = np.array(state["node_force"], float)
        if "force_time" in state:
            last = float(state["force_time"])
            self._last_time = None if np.isnan(last) else last
        if "impulse" in state:
            self.impulse = np.array(state["impulse"], float)
        if "mean_velocity" in state and self.params.boundary_velocity == "mean":
            self._mean_velocity = np.array(state["mean_velocity"], float)

    def diagnostics(self) -> dict[str, Diagnostic]:
        fx, fy = self.node_force.sum(axis=0)
        spacing = self.surface.spacing(self.solid.state().position)
        return {
            "coupling_force_x": Diagnostic(float(fx), "N m-1",
                                           "x fluid force on the solid (last step)"),
            "coupling_force_y": Diagnostic(float(fy), "N m-1",
                                           "y fluid force on the solid (last step)"),
            "coupling_impulse_x": Diagnostic(float(self.impulse[0]), "N s m-1",
                                             "x impulse of the fluid force on the solid "
                                             "since the run began (a restart "
                                             "continues it)"),
            "coupling_impulse_y": Diagnostic(float(self.impulse[1]), "N s m-1",
                                             "y impulse of the fluid force on the solid "
                                             "since the run began (a restart "
                                             "continues it)"),
            "coupling_substeps": Diagnostic(float(self.substeps), "1",
                                            "solid sub-steps per fluid step"),
            "coupling_boundary_particles": Diagnostic(float(self.surface.count), "1",
                                                      "moving boundary particles"),
            "coupling_carved_particles": Diagnostic(float(self.carved), "1",
                                                    "fluid particles removed at the start "
                                                    "where they overlapped the solid"),
            "coupling_max_spacing": Diagnostic(
                float(spacing.max() / self.l0) if spacing.size else 0.0, "1",
                "largest boundary-particle spacing along the wetted surface / l0"),
        }
