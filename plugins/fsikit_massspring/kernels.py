"""The two halves of a velocity-Verlet step, as two interchangeable backends.

``solid.params.kernels`` chooses one: ``"numpy"`` (the reference, built on forces.py)
or ``"numba"`` (compiled loops over springs and nodes, the default). Both take the same
arguments and return new arrays; the model (model.py) is the one skeleton that calls
them. With ``F(r, v, t) = F_int(r) + F_damp(r, v) + F_ext(t) + m g(t) + F_coupling``::

    kick_drift: v_half = v + dt/2 M^-1 F(r_n, v_n, t_n);   r_new = r_n + dt v_half
    force_kick: F_int(r_new);  v_new = v_half + dt/2 M^-1 F(r_new, v_half, t_n + dt)
    step:       kick_drift then force_kick (the numba backend fuses them in one call)

F_coupling is taken at the step's start in the first half and at its end in the second,
as F_ext and g are: held (one array) or, in ``step_many`` with ``external_end``, ramped
linearly over the K steps, F_coupling(t_n + s dt) = (1 - s/K) F_0 + (s/K) F_K
(:func:`ramp`; the coupling's ``force_in_step = "linear"``). Verlet's velocity update
is the trapezoid of the force, so the impulse of a ramp is K dt (F_0 + F_K) / 2 exactly.

``f_int`` is F_int(r_n), reused from the previous step (model.py's cache). The area
constraint sits between the halves (model.py); a step without it calls ``step``. Damping
codes: 0 none, 1 relative ``-b (v_i - v_j)``, 2 axial ``-b ((v_i - v_j) . n) n``
(forces.py). The backends agree to round-off (summation order; tested on every option).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from fsikit_massspring.forces import axial_damping_forces, damping_forces, spring_forces

DAMPING_CODES = {None: 0, "relative": 1, "axial": 2}


def ramp(start: np.ndarray, end: np.ndarray, w: float) -> np.ndarray:
    """(1 - w) start + w end: a force varying linearly over a window, at the fraction
    ``w`` of it (0 the start, 1 the end, both exact)."""
    return (1.0 - w) * start + w * end


@dataclass(frozen=True)
class Springs:
    """The network's constant arrays a step needs: springs (S, 2) int64, k, rest, b (S,)
    [N/m, m, N s/m], mass and inv_mass (M,) [kg, 1/kg] (inv_mass 0 on fixed nodes) and
    the damping code (module docstring)."""

    springs: np.ndarray
    k: np.ndarray
    rest: np.ndarray
    b: np.ndarray
    mass: np.ndarray
    inv_mass: np.ndarray
    damping: int


class NumpyKernels:
    """The reference backend: forces.py's vectorised functions."""

    def __init__(self, net: Springs):
        self.net = net

    def internal(self, position: np.ndarray) -> np.ndarray:
        """(M, 2) [N] F_int(r)."""
        n = self.net
        return spring_forces(position, n.springs, n.k, n.rest)

    def _total(self, f_int, position, velocity, load, gravity, external):
        n = self.net
        total = f_int + load + n.mass[:, None] * gravity + external
        if n.damping == 1:
            total = total + damping_forces(velocity, n.springs, n.b)
        elif n.damping == 2:
            total = total + axial_damping_forces(position, velocity, n.springs, n.b)
        return total

    def kick_drift(self, x, v, f_int, load, gravity, external, dt):
        """(v_half, r_new) from (r_n, v_n), F_int(r_n), F_ext(t_n), g(t_n), F_coupling."""
        kick = 0.5 * dt * self.net.inv_mass[:, None]
        v_half = v + kick * self._total(f_int, x, v, load, gravity, external)
        return v_half, x + dt * v_half

    def force_kick(self, x_new, v_half, load, gravity, external, dt):
        """(v_new, F_int(r_new)) with F_ext, g at t_n + dt."""
        f_int = self.internal(x_new)
        kick = 0.5 * dt * self.net.inv_mass[:, None]
        total = self._total(f_int, x_new, v_half, load, gravity, external)
        return v_half + kick * total, f_int

    def step(self, x, v, f_int, loads, gravities, externals, dt):
        """(r_new, v_new, F_int(r_new)): a whole step; ``loads``, ``gravities`` and
        ``externals`` (the coupling force) are the pairs at (t_n, t_n + dt)."""
        v_half, x_new = self.kick_drift(x, v, f_int, loads[0], gravities[0],
                                        externals[0], dt)
        v_new, f_new = self.force_kick(x_new, v_half, loads[1], gravities[1],
                                       externals[1], dt)
        return x_new, v_new, f_new

    def step_many(self, x, v, f_int, load, gravity_start, gravity_end, external, dt,
                  external_end=None):
        """(r, v, F_int(r)) after K = len(gravity_start) steps of ``dt`` under one
        ``load`` (M, 2) [N]; step k feels g = gravity_start[k] at its start and
        gravity_end[k] at its end, (K, 2) [m/s^2], and the coupling force ``external``
        (M, 2) [N] held, or with ``external_end`` ramped from ``external`` at the first
        step's start to ``external_end`` at the last one's end (:func:`ramp` at k / K
        and (k + 1) / K). Bit for bit K calls of :meth:`step` with those pairs (the
        same operations in the same order)."""
        count = len(gravity_start)
        for k, (g0, g1) in enumerate(zip(gravity_start, gravity_end)):
            externals = ((external, external) if external_end is None else
                         (ramp(external, external_end, k / count),
                          ramp(external, external_end, (k + 1) / count)))
            x, v, f_int = self.step(x, v, f_int, (load, load), (g0, g1), externals, dt)
        return x, v, f_int


class NumbaKernels(NumpyKernels):
    """The compiled backend: one loop over springs for every force, one over nodes for
    the kicks; ``step`` is a single call. The spring ends are held as ``uint32``, so the
    compiled loops index without numba's test for negative indices (about 10 % of a
    500-node step; docs/performance.md)."""

    def __init__(self, net: Springs):
        super().__init__(net)
        self.ends = np.ascontiguousarray(net.springs, dtype=np.uint32)

    def internal(self, position):
        n = self.net
        out = np.empty_like(position)
        _spring_forces(position, self.ends, n.k, n.rest, out)
        return out

    def kick_drift(self, x, v, f_int, load, gravity, external, dt):
        n = self.net
        v_half, x_new = np.empty_like(v), np.empty_like(x)
        _kick_drift(x, v, f_int, load, gravity, external, self.ends, n.b, n.mass,
                    n.inv_mass, n.damping, dt, v_half, x_new)
        return v_half, x_new

    def force_kick(self, x_new, v_half, load, gravity, external, dt):
        n = self.net
        v_new, f_int = np.empty_like(v_half), np.empty_like(x_new)
        _force_kick(x_new, v_half, load, gravity, external, self.ends, n.k, n.rest, n.b,
                    n.mass, n.inv_mass, n.damping, dt, v_new, f_int)
        return v_new, f_int

    def step(self, x, v, f_int, loads, gravities, externals, dt):
        if externals[0] is not externals[1]:        # a ramped force: the two halves
            return super().step(x, v, f_int, loads, gravities, externals, dt)
        n = self.net
        x_new, v_new, f_new = np.empty_like(x), np.empty_like(v), np.empty_like(x)
        _step(x, v, f_int, loads[0], loads[1], gravities[0], gravities[1], externals[0],
              self.ends, n.k, n.rest, n.b, n.mass, n.inv_mass, n.damping, dt,
              x_new, v_new, f_new)
        return x_new, v_new, f_new

    def step_many(self, x, v, f_int, load, gravity_start, gravity_end, external, dt,
                  external_end=None):
        """The K steps in one compiled call: no Python and no dispatch per step, which
        at a few hundred nodes cost more than the step itself. A held force takes the
        loop it always took; a ramp one node loop more per step for the force."""
        n = self.net
        x_new, v_new, f_new = x.copy(), v.copy(), f_int.copy()
        arrays = (x_new, v_new, f_new, load, np.ascontiguousarray(gravity_start),
                  np.ascontiguousarray(gravity_end), np.ascontiguousarray(external))
        network = (self.ends, n.k, n.rest, n.b, n.mass, n.inv_mass, n.damping, dt)
        if external_end is None:
            _step_many(*arrays, *network)
        else:
            _step_many_ramped(*arrays, np.ascontiguousarray(external_end), *network)
        return x_new, v_new, f_new


KERNELS = {"numpy": NumpyKernels, "numba": NumbaKernels}


# -- compiled loops ---------------------------------------------------------------------
@numba.njit(cache=True, nogil=True, error_model="numpy")
def _spring_forces(x, springs, k, rest, out):
    """out = F_int: k (|l| - l0) l / |l| on i, minus that on j, l = r_j - r_i."""
    out[:] = 0.0
    for s in range(springs.shape[0]):
        i, j = springs[s, 0], springs[s, 1]
        lx, ly = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1]
        length = np.sqrt(lx * lx + ly * ly)
        f = k[s] * (length - rest[s]) / length
        out[i, 0] += f * lx
        out[i, 1] += f * ly
        out[j, 0] -= f * lx
        out[j, 1] -= f * ly


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _add_damping(x, v, springs, b, code, out):
    """out += F_damp: relative -b (v_i - v_j) (code 1) or axial (code 2) on i, minus on j."""
    for s in range(springs.shape[0]):
        i, j = springs[s, 0], springs[s, 1]
        vx, vy = v[i, 0] - v[j, 0], v[i, 1] - v[j, 1]
        if code == 1:
            fx, fy = -b[s] * vx, -b[s] * vy
        else:
            lx, ly = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1]
            rate = (vx * lx + vy * ly) / (lx * lx + ly * ly)
            fx, fy = -b[s] * rate * lx, -b[s] * rate * ly
        out[i, 0] += fx
        out[i, 1] += fy
        out[j, 0] -= fx
        out[j, 1] -= fy


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _kick(x, v, f_int, load, gravity, external, springs, b, mass, inv_mass, code, half,
          out):
    """out = v + dt/2 M^-1 (F_int + F_damp + F_ext + m g + F_coupling), per node
    (``half`` = dt/2; F_damp at (x, v); ``out`` must not be ``v``)."""
    for i in range(v.shape[0]):
        for a in range(2):
            out[i, a] = f_int[i, a] + load[i, a] + mass[i] * gravity[a] + external[i, a]
    if code != 0:
        _add_damping(x, v, springs, b, code, out)
    for i in range(v.shape[0]):
        scale = half * inv_mass[i]
        out[i, 0] = v[i, 0] + scale * out[i, 0]
        out[i, 1] = v[i, 1] + scale * out[i, 1]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _kick_drift(x, v, f_int, load, gravity, external, springs, b, mass, inv_mass, code,
                dt, v_half, x_new):
    _kick(x, v, f_int, load, gravity, external, springs, b, mass, inv_mass, code,
          0.5 * dt, v_half)
    for i in range(x.shape[0]):
        x_new[i, 0] = x[i, 0] + dt * v_half[i, 0]
        x_new[i, 1] = x[i, 1] + dt * v_half[i, 1]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _force_kick(x_new, v_half, load, gravity, external, springs, k, rest, b, mass,
                inv_mass, code, dt, v_new, f_int):
    _spring_forces(x_new, springs, k, rest, f_int)
    _kick(x_new, v_half, f_int, load, gravity, external, springs, b, mass, inv_mass, code,
          0.5 * dt, v_new)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _step(x, v, f_int, load0, load1, gravity0, gravity1, external, springs, k, rest, b,
          mass, inv_mass, code, dt, x_new, v_new, f_new):
    v_half = np.empty_like(v)
    _kick_drift(x, v, f_int, load0, gravity0, external, springs, b, mass, inv_mass, code,
                dt, v_half, x_new)
    _force_kick(x_new, v_half, load1, gravity1, external, springs, k, rest, b, mass,
                inv_mass, code, dt, v_new, f_new)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _ramp(start, end, w, out):
    """out = (1 - w) start + w end (:func:`ramp`, the same operations)."""
    for i in range(start.shape[0]):
        for a in range(2):
            out[i, a] = (1.0 - w) * start[i, a] + w * end[i, a]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _step_many(x, v, f_int, load, gravity0, gravity1, external, springs, k, rest, b, mass,
               inv_mass, code, dt):
    """``len(gravity0)`` calls of :func:`_step` in place on (x, v, f_int), step s with
    g = gravity0[s] at its start and gravity1[s] at its end, the coupling force held."""
    x_new, v_new, f_new = np.empty_like(x), np.empty_like(v), np.empty_like(f_int)
    for s in range(gravity0.shape[0]):
        _step(x, v, f_int, load, load, gravity0[s], gravity1[s], external, springs, k,
              rest, b, mass, inv_mass, code, dt, x_new, v_new, f_new)
        x[:] = x_new
        v[:] = v_new
        f_int[:] = f_new


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _step_many_ramped(x, v, f_int, load, gravity0, gravity1, external0, external1, springs,
                      k, rest, b, mass, inv_mass, code, dt):
    """:func:`_step_many` with the coupling force ramped from external0 at the first
    step's start to external1 at the last one's end (:func:`_ramp` at s / K, (s + 1) / K)."""
    x_new, v_new, f_new = np.empty_like(x), np.empty_like(v), np.empty_like(f_int)
    v_half = np.empty_like(v)
    count = gravity0.shape[0]
    start, end = external0.copy(), np.empty_like(external0)
    for s in range(count):
        _ramp(external0, external1, (s + 1) / count, end)
        _kick_drift(x, v, f_int, load, gravity0[s], start, springs, b, mass, inv_mass,
                    code, dt, v_half, x_new)
        _force_kick(x_new, v_half, load, gravity1[s], end, springs, k, rest, b, mass,
                    inv_mass, code, dt, v_new, f_new)
        x[:] = x_new
        v[:] = v_new
        f_int[:] = f_new
        start[:] = end
