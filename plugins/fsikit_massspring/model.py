"""The ``mass-spring`` solid: a spring network, velocity Verlet, the area constraint.

One step of length dt from (r_n, v_n) at time t (paper section 3, "Verlet method")::

    F_n       = F_int(r_n) + F_damp(v_n) + F_ext(t) + M g(t) + F_coupling(t)
    v_{n+1/2} = v_n + dt/2 M^-1 F_n
    r_{n+1}   = r_n + dt v_{n+1/2}
    (area constraint: r_{n+1}, v_{n+1/2} corrected by eqs. 10-12, see constraint.py)
    F_{n+1}   = F_int(r_{n+1}) + F_damp(v_{n+1/2}) + F_ext(t + dt) + M g(t + dt)
                + F_coupling(t + dt)
    v_{n+1}   = v_{n+1/2} + dt/2 M^-1 F_{n+1}

The two halves are computed by the backend ``solid.params.kernels`` (kernels.py: numba,
or the NumPy reference); this class is the one skeleton around them. Without
``solid.params.dt`` a sub-step is DT_FRACTION of Verlet's limit at rest.

F_n is recomputed from the state at the start of every step (the spring part F_int(r_n)
is reused from the previous step's end, keyed on a step counter; ``restore`` and an
assignment to ``position`` drop it, and the position array is read-only so it cannot
change behind the cache's back), so a run restored from (r_n, v_n) continues
bit-identically. F_damp is the paper's relative damping -b (v_i - v_j) or, with
``damping_model = "axial"``, its part along the spring (forces.py); at the end of the
step it uses v_{n+1/2} (the explicit choice; the paper leaves it open), which is why
damping enters ``stable_dt()`` (stability.py). Fixed nodes have M^-1 = 0. The area
constraint acts
only when at least one boundary node is free: with every boundary node fixed the
polygon cannot move, its area stays V0 exactly, and the constraint is skipped.
Typical use, through a scene::

    [solid]
    plugin = "mass-spring"
    [solid.params.lattice]
    nx = 7
    ny = 7
    spacing = 0.1
"""

from __future__ import annotations

import time as wallclock
import warnings
from functools import cached_property
from typing import Any

import numpy as np

from fsikit.errors import InputError
from fsikit.gravity import gravity_at, ramp_factor
from fsikit.state import Diagnostic, SolidState, SolidTopology
from fsikit_massspring.area import polygon_area
from fsikit_massspring.constraint import project
from fsikit_massspring.forces import kinetic_energy, spring_energy
from fsikit_massspring.kernels import DAMPING_CODES, KERNELS, Springs, ramp
from fsikit_massspring.loads import Loads
from fsikit_massspring.network import build_network
from fsikit_massspring.params import MassSpringParams
from fsikit_massspring.stability import (damped_verlet_limit, damping_matrix, omega_max,
                                         stiffness_matrix, verlet_limit)

DT_FRACTION = 0.5   # default solid step / Verlet's limit at rest (docs/massspring.md)


class MassSpringSolid:
    """A mass-spring network with an optional area constraint (role ``solid``)."""

    Params = MassSpringParams

    def __init__(self, scene: Any, params: MassSpringParams):
        self.params = params
        net = build_network(params)
        self.net = net
        self.damped = bool(net.b.any())
        self.inv_mass = np.where(net.fixed, 0.0, 1.0 / net.mass)
        free = ~net.fixed[:, None]
        position = net.position.copy()
        if params.jitter > 0:
            rng = np.random.default_rng(params.seed)
            position += free * rng.uniform(-params.jitter, params.jitter, position.shape)
        self._steps = 0                      # steps since construction (cache key)
        self._spring_cache: tuple[int, np.ndarray] | None = None
        self.position = position
        self.velocity = free * np.asarray(params.initial_velocity, float)
        self.loads = Loads(params.loads, net.position, "solid.params.loads")
        # weight m g(t) of every node: the scene's one gravity (fsikit.gravity)
        self.gravity = np.asarray(getattr(scene, "gravity", (0.0, 0.0)), float)
        meta = getattr(scene, "meta", None)
        self.gravity_ramp_time = getattr(meta, "gravity_ramp_time", 0.0)
        self.weighted = bool(self.gravity.any())
        self._no_gravity = np.zeros(2)
        self._zero = np.zeros_like(position)
        self.kernels = KERNELS[params.kernels](Springs(
            springs=net.springs, k=net.k, rest=net.rest, b=net.b, mass=net.mass,
            inv_mass=self.inv_mass,
            damping=DAMPING_CODES[params.damping_model if self.damped else None]))
        self.v0 = polygon_area(position[net.boundary]) if net.boundary.size else 0.0
        self.constrained = (params.volume_constraint and net.boundary.size > 0
                            and bool((self.inv_mass[net.boundary] > 0).any()))
        self.courant = getattr(getattr(scene, "time", None), "courant", None) or 1.0
        lo, hi = position.min(axis=0), position.max(axis=0)
        size = max(float(np.max(hi - lo)), float(net.rest.max(initial=0.0)), 1e-12)
        grow = params.domain_margin * size
        self._domain = (lo - grow, hi + grow)
        self.last_multiplier = 0.0
        self.last_iterations = 0
        self.last_residual = 0.0 if self.constrained else np.nan
        self._warned = False
        self.phase_seconds = {"forces": 0.0, "constraint": 0.0}

    # -- state ------------------------------------------------------------------------
    def state(self) -> SolidState:
        return SolidState(self.position.copy(), self.velocity.copy())

    def restore(self, state: SolidState) -> None:
        if state.position.shape != self.position.shape:
            raise InputError(f"the restart frame has {len(state.position)} nodes, the "
                             f"scene's network {len(self.position)}", key="solid.params")
        self.position = state.position
        self.velocity = np.array(state.velocity, dtype=np.float64)

    def checkpoint(self) -> None:
        """Remember the state for :meth:`rollback` (fsikit.interfaces.Rollback): the
        position array (read-only, so shared), a copy of the velocity, the step count
        with the spring-force cache it keys, and the constraint's last results. The
        network and its matrices are not touched."""
        self._checkpoint = (self._position, self.velocity.copy(), self._steps,
                            self._spring_cache, self.last_multiplier,
                            self.last_iterations, self.last_residual)

    def rollback(self) -> None:
        """Return to the last :meth:`checkpoint`, bit for bit."""
        saved = getattr(self, "_checkpoint", None)
        if saved is None:
            raise RuntimeError("MassSpringSolid.rollback() before checkpoint()")
        position, velocity, self._steps, cache, *last = saved
        self.position = position                  # the setter drops the cache ...
        self._spring_cache = cache                # ... which is valid for it again
        self.velocity = velocity.copy()
        self.last_multiplier, self.last_iterations, self.last_residual = last

    @property
    def position(self) -> np.ndarray:
        """(M, 2) [m] node positions (read-only; assign a new array to change them)."""
        return self._position

    @position.setter
    def position(self, value: np.ndarray) -> None:
        self._position = np.array(value, dtype=np.float64)
        self._position.flags.writeable = False
        self._spring_cache = None

    def topology(self) -> SolidTopology:
        net = self.net
        return SolidTopology(springs=net.springs.copy(), boundary=net.boundary.copy(),
                             mass=net.mass.copy(), fixed=net.fixed.copy())

    # -- time step --------------------------------------------------------------------
    @cached_property
    def omega_max(self) -> float:
        """Highest natural frequency [rad/s] of the network at its initial positions."""
        net = self.net
        return omega_max(net.position, net.springs, net.k, net.rest, net.mass, net.fixed)

    @cached_property
    def step_limit(self) -> float:
        """Verlet's largest stable step [s] at the initial positions: 2 / omega_max
        undamped, the damped modes' limit otherwise (stability.py)."""
        net = self.net
        if not self.damped:
            return verlet_limit(self.omega_max)
        return damped_verlet_limit(
            stiffness_matrix(net.position, net.springs, net.k, net.rest),
            damping_matrix(net.position, net.springs, net.b, self.params.damping_model),
            net.mass, net.fixed)

    def stable_dt(self) -> float:
        """:attr:`step_limit` [s] times time.courant if the scene gives one (computed
        on first use: eigenvalue problems of the network's size)."""
        return self.courant * self.step_limit

    def substep_dt(self) -> float:
        """The solid's own step [s] under sub-cycling: ``solid.params.dt``, or without it
        DT_FRACTION x :attr:`step_limit` (the measured Verlet limit at rest)."""
        if self.params.dt is not None:
            return self.params.dt
        return DT_FRACTION * self.step_limit

    def _applied(self, time: float) -> tuple[np.ndarray, np.ndarray]:
        """(F_ext(t) [N] (M, 2), g(t) [m/s^2] (2,)) at ``time`` [s]."""
        if not self.weighted:
            g = self._no_gravity
        elif time >= self.gravity_ramp_time:           # the ramp is over: g itself
            g = self.gravity
        else:
            g = gravity_at(self.gravity, self.gravity_ramp_time, time)
        return self.loads.at(time), g

    def _gravity(self, times: np.ndarray) -> np.ndarray:
        """(K, 2) [m/s^2] g at each of ``times`` [s], as :meth:`_applied` gives it."""
        if not self.weighted:
            return np.zeros((len(times), 2))
        ramp = self.gravity_ramp_time
        factor = (np.array([ramp_factor(t, ramp) for t in times.tolist()])
                  if ramp > 0 and times[0] < ramp else np.ones(len(times)))
        return factor[:, None] * self.gravity

    def _project(self, x_new: np.ndarray, x: np.ndarray, time: float, dt: float
                 ) -> np.ndarray:
        """The area constraint's correction [m] of the predicted positions (eqs. 10-12);
        warns once when Newton stops above its tolerance."""
        started = wallclock.perf_counter()
        p = self.params
        result = project(x_new, x, self.inv_mass, self.net.boundary, self.v0, dt,
                         newton=p.constraint_solver == "newton",
                         tolerance=p.newton_tolerance, max_iterations=p.newton_max_iterations)
        self.last_multiplier, self.last_iterations = result.multiplier, result.iterations
        self.last_residual = result.residual
        if not result.converged and not self._warned:
            self._warned = True
            warnings.warn(f"area constraint: Newton stopped after {result.iterations} "
                          f"iterations at |V - V0|/V0 = {result.residual:.3g} > "
                          f"solid.params.newton_tolerance = {p.newton_tolerance:g} "
                          f"(t = {time + dt:g} s; warned once per run, the diagnostic "
                          "solid_constraint_residual has every frame's value)",
                          RuntimeWarning, stacklevel=3)
        self.phase_seconds["constraint"] += wallclock.perf_counter() - started
        return result.correction

    def step(self, time: float, dt: float, external_force: np.ndarray | None = None,
             external_force_end: np.ndarray | None = None) -> None:
        """One velocity-Verlet step from ``time`` to ``time + dt`` [s] (module docstring),
        by the backend ``solid.params.kernels`` (kernels.py). ``external_force`` (M, 2)
        [N] is F_coupling at the step's start, ``external_force_end`` at its end (None:
        the same, a held force)."""
        started = wallclock.perf_counter()
        x, v = self._position, self.velocity
        cache = self._spring_cache
        f_int = (cache[1] if cache is not None and cache[0] == self._steps
                 else self.kernels.internal(x))
        external = self._zero if external_force is None else external_force
        external_end = external if external_force_end is None else external_force_end
        (load0, g0), (load1, g1) = self._applied(time), self._applied(time + dt)
        if not self.constrained:
            x_new, v_new, f_int = self.kernels.step(x, v, f_int, (load0, load1), (g0, g1),
                                                    (external, external_end), dt)
        else:
            v_half, x_new = self.kernels.kick_drift(x, v, f_int, load0, g0, external, dt)
            self.phase_seconds["forces"] += wallclock.perf_counter() - started
            correction = self._project(x_new, x, time, dt)
            started = wallclock.perf_counter()
            x_new = x_new + correction
            v_half = v_half + correction / dt
            v_new, f_int = self.kernels.force_kick(x_new, v_half, load1, g1, external_end,
                                                   dt)
        self.velocity = v_new
        x_new.flags.writeable = False        # the position setter's guard, without its copy
        self._position = x_new
        self._steps += 1
        self._spring_cache = (self._steps, f_int)
        self.phase_seconds["forces"] += wallclock.perf_counter() - started

    def step_many(self, time: float, dt: float, count: int,
                  external_force: np.ndarray | None = None,
                  external_force_end: np.ndarray | None = None) -> None:
        """``count`` steps of ``dt`` [s] from ``time``, step k from ``time + k dt``
        (what a coupling's sub-cycle does), under ``external_force`` (M, 2) [N] held or,
        with ``external_force_end``, varying linearly from it at ``time`` to
        ``external_force_end`` at ``time + count dt`` (kernels.ramp at k / count and
        (k + 1) / count: each step's start and end). Bit for bit ``count`` calls of
        :meth:`step` with those forces, in one call of the backend while the loads stay
        the same over the window and no area constraint acts (else step by step).
        Gravity may ramp: g(t) is taken at every step's start and end."""
        start = time + np.arange(count) * dt          # time + k dt, as the loop has it
        end = float(start[-1] + dt)
        loads_change = any(time < bound <= end for window in self.loads.windows
                           for bound in window)
        if self.constrained or loads_change:
            for k in range(count):
                if external_force_end is None:
                    self.step(float(start[k]), dt, external_force)
                else:
                    held = self._zero if external_force is None else external_force
                    self.step(float(start[k]), dt,
                              ramp(held, external_force_end, k / count),
                              ramp(held, external_force_end, (k + 1) / count))
            return
        started = wallclock.perf_counter()
        cache = self._spring_cache
        f_int = (cache[1] if cache is not None and cache[0] == self._steps
                 else self.kernels.internal(self._position))
        x_new, v_new, f_int = self.kernels.step_many(
            self._position, self.velocity, f_int, self.loads.at(time),
            self._gravity(start), self._gravity(start + dt),
            self._zero if external_force is None else external_force, dt,
            external_force_end)
        self.velocity = v_new
        x_new.flags.writeable = False
        self._position = x_new
        self._steps += count
        self._spring_cache = (self._steps, f_int)
        self.phase_seconds["forces"] += wallclock.perf_counter() - started

    # -- measures ---------------------------------------------------------------------
    def volume(self) -> float:
        """Area [m^2] of the boundary polygon (0 for a network without one)."""
        if not self.net.boundary.size:
            return 0.0
        return polygon_area(self.position[self.net.boundary])

    def reference_volume(self) -> float:
        return self.v0

    def domain(self) -> tuple[np.ndarray, np.ndarray]:
        """The initial bounding box grown by ``domain_margin`` body sizes [m]."""
        return self._domain

    def energy(self) -> tuple[float, float]:
        """(kinetic, elastic) energy [J] now."""
        net = self.net
        return (kinetic_energy(self.velocity, net.mass),
                spring_energy(self.position, net.springs, net.k, net.rest))

    def diagnostics(self) -> dict[str, Diagnostic]:
        kinetic, elastic = self.energy()
        return {
            "solid_kinetic_energy": Diagnostic(kinetic, "J", "kinetic energy of the nodes"),
            "solid_elastic_energy": Diagnostic(elastic, "J", "elastic energy of the springs"),
            "solid_multiplier": Diagnostic(self.last_multiplier, "N m-1",
                                           "area constraint multiplier lambda (eq. 12), "
                                           "last step"),
            "solid_newton_iterations": Diagnostic(float(self.last_iterations), "1",
                                                  "Newton iterations of the area "
                                                  "constraint, last step"),
            "solid_constraint_residual": Diagnostic(self.last_residual, "1",
                                                    "|V - V0| / V0 after the area "
                                                    "constraint, last step (NaN when "
                                                    "the constraint is off)"),
        }
