r"""The velocity divergence next to walls without the wall's tangential slip (used with
``free_surface = "none"``, :mod:`fsikit_mps.confined`).

The mixed source (:mod:`fsikit_mps.sources`) takes
:math:`\langle\nabla\cdot u^*\rangle_i = \frac{d}{n^0}\sum_j (u_j - u_i)\cdot r_{ij}
w_{ij} / |r_{ij}|^2` over every pressure neighbour, walls included. A fluid row sliding
at speed U along a no-slip wall row at rest has a tangential velocity jump U across one
spacing; the sum over the wall row is zero only while the fluid row sits exactly above
(or half-way between) the wall particles. At any other phase the left and right wall
neighbours no longer cancel and the row sees a divergence of order
:math:`U \delta / l_0^2` (delta the offset of the rows), which changes sign with the
phase and so oscillates with the period :math:`l_0 / U`. In a channel every wall row
sees it with the same sign, so the PPE turns it into a uniform acceleration of the whole
column against the outflow: measured on ``channel-flow`` (l0 = 1 cm, U = 0.1 m/s) a
pressure swing of +-450 Pa (rho U^2 / 2 = 5 Pa) at the period 0.1 s, the mean speed
between 0.08 and 0.12 m/s.

The slip of a fluid particle along a wall is no divergence. So for the fluid particle
i of a pair with a boundary particle j (``WALL`` or ``SOLID``) only the normal part of
the relative velocity enters,

.. math:: (u_j - u_i) \rightarrow ((u_j - u_i)\cdot n_j)\, n_j,

with :math:`n_j` the unit normal of the boundary particle, pointing away from its
backing (dummy) particles: :math:`n_j \propto \sum_k (r_j - r_k) w_{jk}` over the
density-only neighbours k. A boundary particle without backing keeps the full relative
velocity. :func:`tangential_divergence` returns the part to remove.

Typical use::

    normal = boundary_normals(a, b, x, boundary, backing, re)
    div -= tangential_divergence(a, b, x, u, fluid, normal, re, n0, rate)
"""

from __future__ import annotations

import numba
import numpy as np

from fsikit_mps.kernels_density_rate import divergence_factor
from fsikit_mps.kernels_weight import pair_weight, separation
from fsikit_mps.operators import DIMENSIONS

jit = numba.njit(cache=True, error_model="numpy")


@jit
def boundary_normals(a, b, x, boundary, backing, re):
    """(N, 2) unit normals of the ``boundary`` particles, away from their ``backing``
    neighbours within ``re`` [m] (weighted by w); zero rows elsewhere."""
    n = x.shape[0]
    normal = np.zeros((n, 2))
    for k in range(a.shape[0]):
        i, j = a[k], b[k]
        dx, dy, r = separation(x, i, j)
        if r >= re or r <= 0.0:
            continue
        w = pair_weight(r, re)
        if boundary[i] and backing[j]:
            normal[i, 0] -= dx * w
            normal[i, 1] -= dy * w
        if boundary[j] and backing[i]:
            normal[j, 0] += dx * w
            normal[j, 1] += dy * w
    for i in range(n):
        length = np.sqrt(normal[i, 0] ** 2 + normal[i, 1] ** 2)
        if length > 0.0:
            normal[i, 0] /= length
            normal[i, 1] /= length
    return normal


@jit
def tangential_divergence(a, b, x, u, fluid, normal, re, n0, rate=False):
    r"""(N,) [1/s]: for each ``fluid`` particle i, the part of its divergence that
    comes from the tangential relative velocity of its boundary neighbours j (those
    with a nonzero ``normal``): :math:`\frac{d}{n^0}\sum_j (\Delta u - (\Delta u\cdot
    n_j) n_j)\cdot r_{ij} f / r^2`, :math:`\Delta u = u_j - u_i`, with the pair factor
    f of the MPS form (w) or, with ``rate``, of the density rate
    (fsikit_mps.kernels_density_rate; ``n0`` the form's normalisation)."""
    n = x.shape[0]
    out = np.zeros(n)
    g0 = DIMENSIONS / n0
    for k in range(a.shape[0]):
        i, j = a[k], b[k]
        for side in range(2):
            if side == 1:
                i, j = j, i
            if not fluid[i] or (normal[j, 0] == 0.0 and normal[j, 1] == 0.0):
                continue
            dx, dy, r = separation(x, i, j)
            if r >= re or r <= 0.0:
                continue
            factor = divergence_factor(r, re, rate)
            du0 = u[j, 0] - u[i, 0]
            du1 = u[j, 1] - u[i, 1]
            along = du0 * normal[j, 0] + du1 * normal[j, 1]
            t0 = du0 - along * normal[j, 0]
            t1 = du1 - along * normal[j, 1]
            out[i] += (t0 * dx + t1 * dy) * g0 * factor
    return out
