r"""Collision model for pairs that come too close (after Lee et al. 2011, Koshizuka).

For a pair closer than ``distance`` that still approaches (:math:`v_{ab}\cdot n < 0`
with :math:`n = r_{ab}/|r_{ab}|`, :math:`v_{ab} = u_b - u_a`), the normal relative
velocity is reversed with restitution ``e``. Two fluid particles of equal mass share
the impulse, :math:`\Delta u_a = \frac{1+e}{2}(v_{ab}\cdot n)\, n = -\Delta u_b`; against
a particle with prescribed velocity (wall, solid, inflow) the fluid particle takes all
of it, :math:`(1+e)(v_{ab}\cdot n)\, n`. Positions move by :math:`\Delta t\, \Delta u`.
Contributions of several pairs add (vectorised, no loop over particles).

One such pass is simultaneous: it sees the velocities from before the pass, so a chain
of contacts is not resolved. A surge front particle stopped by a wall in one pass leaves
the particle behind it approaching at the front's old speed; the next step's
incompressibility then sees a pair closing at 2.9 m/s at 0.76 l0 and answers with
100 kPa, which threw the front particle through the wall (docs/mps.md, "Violent flow",
mechanism 3). :func:`collide_passes` repeats the pass on the updated velocities and
positions (in place), each pass colliding the pairs the previous one left approaching,
until none approaches or ``passes`` are done.

:func:`collide_with_reaction` also returns what the fixed partners (walls, a solid's
boundary particles) received, so that a solid's force can include the collisions'
impulse (``fsikit_mps.solid_force`` does not use it yet: the NumPy reference only).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from fsikit_mps.operators import scatter


def collide(a: np.ndarray, b: np.ndarray, rij: np.ndarray, dist: np.ndarray,
            velocity: np.ndarray, moving: np.ndarray, distance: float,
            restitution: float) -> np.ndarray:
    """Velocity changes (N, 2) [m/s] of the collision model; ``moving`` (N,) bool marks
    the particles that may change (fluid), ``distance`` [m]."""
    return collide_with_reaction(a, b, rij, dist, velocity, moving, distance,
                                 restitution)[0]


def collide_with_reaction(a: np.ndarray, b: np.ndarray, rij: np.ndarray,
                          dist: np.ndarray, velocity: np.ndarray, moving: np.ndarray,
                          distance: float, restitution: float
                          ) -> tuple[np.ndarray, np.ndarray]:
    """(du, reaction), both (N, 2) [m/s]: the velocity changes of :func:`collide`, and on
    each particle that does not move (wall, solid, inflow) the negated sum of what its
    fluid partners took, so ``m * reaction`` [kg m/s per unit depth] is the impulse the
    collisions gave it and ``m * reaction / dt`` the force (fluid and boundary
    particles have the same mass ``rho l0^2``); zero on moving particles. The total
    ``du.sum() + reaction.sum()`` is zero: the model conserves momentum."""
    close = (dist < distance) & (dist > 0) & (moving[a] | moving[b])
    a, b, rij, dist = a[close], b[close], rij[close], dist[close]
    normal = rij / dist[:, None]
    approach = np.einsum("ij,ij->i", velocity[b] - velocity[a], normal)
    hit = approach < 0
    a, b, normal, approach = a[hit], b[hit], normal[hit], approach[hit]
    both = moving[a] & moving[b]
    share_a = np.where(both, 0.5, moving[a].astype(float))
    share_b = np.where(both, 0.5, moving[b].astype(float))
    impulse = ((1.0 + restitution) * approach)[:, None] * normal
    to_a, to_b = share_a[:, None] * impulse, -share_b[:, None] * impulse
    du = scatter(a, b, to_a, to_b, len(velocity))
    # what a fixed partner receives: the negated change of the fluid particle
    reaction = scatter(a, b, np.where(moving[a][:, None], 0.0, -to_b),
                       np.where(moving[b][:, None], 0.0, -to_a), len(velocity))
    return du, reaction

def collide_passes(one_pass: Callable[[np.ndarray, np.ndarray],
                                     tuple[np.ndarray, np.ndarray]],
                   position: np.ndarray, velocity: np.ndarray, dt: float,
                   passes: int) -> np.ndarray:
    """Up to ``passes`` passes of the collision model, applied in place: after each
    pass ``velocity += du`` [m/s] and ``position += dt du`` [m] (``dt`` [s]), both
    (N, 2). ``one_pass(x, u)`` returns one pass's (du, reaction) at positions ``x`` and
    velocities ``u`` (:func:`collide_with_reaction` or its numba twin). Returns the
    total reaction (N, 2) [m/s] on the particles that do not move (walls, solid
    boundary particles: see :func:`collide_with_reaction`). Stops early when a pass
    changes nothing (no close pair approaches). No copy of the state is made: at most
    one pass's two arrays and the total are held (memory, docs/performance.md)."""
    reaction = None
    for _ in range(passes):
        du, pushed = one_pass(position, velocity)
        if not du.any():
            break
        velocity += du
        du *= dt                                   # dt du, in du's own buffer
        position += du
        if reaction is None:
            reaction = pushed
        else:
            reaction += pushed
        del du, pushed                             # not held through the next pass
    return np.zeros_like(velocity) if reaction is None else reaction
