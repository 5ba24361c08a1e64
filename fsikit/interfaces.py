"""The three roles a scene fills, as ``typing.Protocol`` classes.

A plugin needs no base class: any class with these methods, a nested ``Params``
dataclass (see :mod:`fsikit.params`) and the constructor below fits. The scheduler
constructs the parts a scene names and calls only what is written here; a coupling
scheme talks to the fluid and the solid only through these methods.

Construction (done by :func:`fsikit.scheduler.build_parts`)::

    fluid = FluidClass(scene, params)            # params: FluidClass.Params
    solid = SolidClass(scene, params)
    coupling = CouplingClass(scene, params, fluid=fluid, solid=solid)   # either may be None

Time is passed explicitly: ``time`` is the start of the step [s], ``dt`` its length [s].

A fluid or solid that an iterating (strong) coupling scheme may drive also fills
:class:`Rollback`: ``checkpoint()`` at the start of a coupled step, then any number of
trial steps each followed by ``rollback()``. Schemes that take one pass (``weak``) never
call them, so a plugin without them still runs every one-pass scheme.

A coupling scheme whose step reads its own history (a relaxed force, a boundary
velocity averaged over the last step) also fills :class:`CouplingHistory`, so that a
restart continues the run exactly.
"""

from __future__ import annotations

from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from fsikit.state import (CouplingState, Diagnostic, FluidState, SolidState,
                          SolidTopology)


@runtime_checkable
class FluidSolver(Protocol):
    """A particle fluid solver (role ``fluid``)."""

    Params: ClassVar[type]
    #: Wall seconds spent per phase since construction, e.g. ``{"neighbours": 1.2}``.
    #: Its keys, in the order of a step, are the phases ``fsikit bench`` reports (see
    #: :class:`WorkCounters`); an empty dict declares none (the step is one phase).
    phase_seconds: dict[str, float]
    # Optional (not part of the runtime check): ``retired``, a dict of cumulative
    # counts of retired fluid particles by cause, ``{"outflow": 3, "escape": 1}``; the
    # scheduler's escaped-fraction guard and the end-of-run summary read "escape";
    # ``work_counters()`` of :class:`WorkCounters`.

    def state(self) -> FluidState:
        """All active particles now (copies or read-only views)."""

    def restore(self, state: FluidState) -> None:
        """Continue from ``state`` (a restart); particle ids are kept."""

    def stable_dt(self) -> float:
        """The step [s] to take now when the scene uses ``time.courant``: C l0 / u_max,
        capped by the viscous limit."""

    def step(self, time: float, dt: float) -> None:
        """Advance the fluid from ``time`` to ``time + dt``."""

    def domain(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners [m] that particles must stay inside (guard)."""

    def diagnostics(self) -> dict[str, Diagnostic]:
        """Scalars to write with each output frame (kinetic energy, solver iterations)."""

    # -- for coupling schemes ---------------------------------------------------------
    def set_solid_boundary(self, position: np.ndarray, velocity: np.ndarray,
                           density_only: np.ndarray | None = None,
                           face_point: np.ndarray | None = None,
                           face_area: np.ndarray | None = None,
                           wetted_only: bool = False) -> None:
        """Place (K, 2) moving boundary particles [m] with velocities [m/s]; K and
        ``density_only`` are fixed after the first call. They enter the number density and
        the pressure equation like wall particles; those marked in the (K,) bool
        ``density_only`` (backing inside the body) enter the number density only, like
        dummy particles. ``face_point`` (K, 2) [m] and ``face_area`` (K, 2) [m per unit
        depth, pointing into the fluid] describe the piece of the solid's wetted face
        each particle stands for (zero area: none). ``wetted_only``: a particle whose
        face has no fluid in front of it (a dry side of the body) also enters the number
        density only, decided by the fluid at the start of each step (a fluid whose
        boundary particles solve no pressure equation of their own may ignore it)."""

    def solid_boundary_force(self) -> np.ndarray:
        """(K, 2) force [N per unit depth] the fluid exerted on each moving boundary
        particle in the last step: the fluid's absolute pressure at its face point
        times its face area, ``-P(y_p) A_p`` (so a body at rest in a fluid at rest gets
        its buoyancy), plus the viscous force (paper section 5, step 2)."""


@runtime_checkable
class SolidModel(Protocol):
    """A deformable solid (role ``solid``)."""

    Params: ClassVar[type]
    phase_seconds: dict[str, float]

    def state(self) -> SolidState: ...

    def restore(self, state: SolidState) -> None: ...

    def topology(self) -> SolidTopology: ...

    def stable_dt(self) -> float:
        """The step [s] to take when the scene uses ``time.courant``: the integrator's
        stability limit times C (C < 1 is a safety factor; C >= 1 is at or past the limit)."""

    def substep_dt(self) -> float:
        """The solid's own step dt_solid [s] used when sub-cycling under a fluid step."""

    def step(self, time: float, dt: float, external_force: np.ndarray | None = None) -> None:
        """One integrator step; ``external_force`` is (M, 2) [N] added to the node forces."""

    # Optional (not part of the runtime check): ``step_many(time, dt, count,
    # external_force=None, external_force_end=None)``, ``count`` steps of ``dt``, step k
    # from ``time + k dt``, each under ``external_force``: bit for bit ``count`` calls of
    # ``step``, in one call (a stiff solid sub-cycles hundreds of times per fluid step,
    # and the Python around each call costs more than a compiled step). With
    # ``external_force_end`` the force varies linearly from ``external_force`` at
    # ``time`` to ``external_force_end`` at ``time + count dt``, each step feeling it at
    # its start and its end (the iterative coupling's ``force_in_step``); the keyword is
    # passed only then. Couplings use it when present; without it a ramp reaches
    # ``step`` as each sub-step's mid-point force.

    def volume(self) -> float:
        """Area [m^2] enclosed by the boundary polygon (2D volume)."""

    def reference_volume(self) -> float:
        """Area V0 [m^2] the constraint keeps."""

    def domain(self) -> tuple[np.ndarray, np.ndarray]: ...

    def diagnostics(self) -> dict[str, Diagnostic]: ...


@runtime_checkable
class Rollback(Protocol):
    """Undo trial steps cheaply (optional for a fluid or a solid; needed by ``iterative``).

    Contract::

        part.checkpoint()            # remember the state now (replaces any earlier one)
        part.step(t, dt, ...)        # a trial
        part.rollback()              # back to the checkpoint; may be repeated
        part.step(t, dt, ...)        # the next trial, from the same state

    - After ``rollback()`` every quantity a later step reads (positions, velocities,
      pressure, ids, step counters, open-boundary buffers, constraint warm starts) equals
      its value at ``checkpoint()`` bit for bit, so ``state()`` is bit-identical.
    - What a step only *reuses* and does not change within a step is not copied or
      rebuilt: the fluid's pair list, its AMG hierarchy, the solid's network and
      matrices. A cache the trial rebuilt may be kept if it is valid for the restored
      state (a pair list whose skin still covers it, a fresh AMG hierarchy): a repeated
      trial then agrees with the first to round-off (bit for bit when the trial rebuilt
      nothing).
    - Work counters (``phase_seconds``, solver-iteration totals) are not rolled back:
      they count the work done, trials included.
    - ``rollback()`` before any ``checkpoint()`` is an error (RuntimeError).
    """

    def checkpoint(self) -> None:
        """Remember the present state as the point :meth:`rollback` returns to."""

    def rollback(self) -> None:
        """Return to the last :meth:`checkpoint` (bit for bit, see the class)."""


@runtime_checkable
class WorkCounters(Protocol):
    """What ``fsikit bench`` reads from any part (optional for every role).

    Phases: a part declares the phases of its step by the keys of its
    ``phase_seconds`` dict (wall seconds per phase since construction, never rolled
    back), created in the constructor in the order of a step, e.g. the mps fluid's
    ``{"neighbours": 0.0, "explicit": 0.0, "ppe_assembly": 0.0, "ppe_solve": 0.0,
    "correction": 0.0}``. The bench reports each declared phase, and the part's time
    outside them as ``<role>_other``; a part without ``phase_seconds`` (or with an
    empty one) is reported as one phase named after its role. A coupling scheme may
    declare ``phase_seconds`` too: its own work (placing the boundary, forces), not the
    fluid's and the solid's steps, which the bench times itself.

    Counters: :meth:`work_counters`, cumulative counts of inner iterations; the bench
    reports each per step (its mean over the measured steps). A part without the method
    has none.
    """

    def work_counters(self) -> dict[str, float]:
        """Cumulative counts since construction, by name, e.g. ``{"ppe_iterations":
        85}`` (iterations of the pressure solver over all steps; trials included)."""


@runtime_checkable
class CouplingScheme(Protocol):
    """Owns the order of one step (role ``coupling``)."""

    Params: ClassVar[type]

    def stable_dt(self) -> float: ...

    def advance(self, time: float, dt: float) -> None:
        """Advance every part from ``time`` to ``time + dt``."""

    def diagnostics(self) -> dict[str, Diagnostic]: ...


@runtime_checkable
class CouplingHistory(Protocol):
    """A coupling scheme's own state between steps (optional; the restart contract).

    The fluid and the solid restart from their ``state()``; a scheme whose next
    ``advance`` reads something of its own past (the weak scheme's relaxed force
    ``F^(n-1)`` and the time it was taken at, its mean boundary velocity over the last
    step; an iterative scheme's starting guess) hands it over here. Contract::

        arrays = coupling.state()           # CouplingState: name -> StateArray
        ...                                 # written with every frame of the run file
        coupling.restore({name: value})     # a restart, after fluid.restore and
                                            # solid.restore; before the first advance

    - ``state()`` holds every quantity the next ``advance`` reads that the parts'
      states do not, as float64 arrays of shapes fixed for the run (NaN may stand for
      "none yet", before the first step). Cumulative diagnostics (an impulse since the
      start) may be part of it, so that they continue across a restart.
    - After ``restore(values of state())`` (and the parts' own restores) the next steps
      are those the run would have taken: bit for bit, or to the round-off of the
      restarted clock (``time`` after a restart counts from the restart frame).
    - ``restore`` takes the arrays it knows; a name missing from ``state`` (a file
      written by a scheme with other options, or before this contract) leaves that
      part of the history as at a start; a shape that does not fit raises
      :class:`fsikit.errors.InputError`.
    - The run file stores array ``name`` as ``coupling_state_<name>`` over
      ``("time", *dims)``; the restart reads the last frame's
      (:func:`fsikit.io.reader.read_restart_point`).
    """

    def state(self) -> CouplingState:
        """The scheme's own state now (copies)."""

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Continue from ``state`` (values by name, as :meth:`state` named them)."""


Component = Any  # an instance of one of the roles above
