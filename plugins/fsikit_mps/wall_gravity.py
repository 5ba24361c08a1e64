r"""Gravity at walls and bodies: the hydrostatic Neumann condition in the PPE
(``boundary_gravity`` in :class:`fsikit_mps.params.MPSParams`).

The mixed source (:mod:`fsikit_mps.sources`) sees gravity at a boundary only through
the divergence of :math:`u^* = u + \Delta t\, g` against the boundary particles, whose
velocity gravity does not change; the Laplacian leaves the density-only particles
(dummies, a body's backing) out, which is a zero-flux wall. Together they do not admit
the hydrostatic field: on the square lattice next to a floor (re = 2.1 / 3.1 l0), with
:math:`P = \rho g (H - y)` and the fluid at rest, the PPE's residual
:math:`-\langle\nabla^2 P\rangle_i - f_i` is :math:`+0.23\, \rho g / l_0` on the wall row
and :math:`-0.22\, \rho g / l_0` on the first fluid row
(``tests/mps/test_wall_gravity.py``). At rest the density term has to make it up: the
first row closes in on the wall until its number density supplies the missing source,
by :math:`\delta \approx 0.23\, g \Delta t^2 n^0 / (\gamma_m l_0\, \partial n / \partial y)
\approx 0.08\, l_0` at the gravity step ``0.045 sqrt(l0/g)`` and
:math:`\gamma_m = 0.01`, the same fraction of l0 at every l0. Under a body's bottom face
(g . n > 0) the sign turns: the water hangs ``0.08 l0`` too far from it. The pressure of
the rows next to the body is biased the same way (+ above, - below), and the body loses
a first-order part of its buoyancy (the ``archimedes`` case, docs/coupling.md section 7).

``"neumann"`` puts gravity where the continuum has it, in the wall's pressure condition
:math:`\partial P / \partial n = \rho\, g \cdot n`: in the PPE row of each pressure particle
i, each density-only particle d within the Laplacian's radius takes the hydrostatic
continuation :math:`P_d = P_i + \rho\, g \cdot (r_d - r_i)`, and gravity's share of the
divergence against the boundary particles (wall, solid surface) is taken out, so it is
not counted twice. Both are known terms, so the matrix is unchanged and the source gains

.. math:: \Delta f_i = \frac{2d}{\lambda n^0} \rho \sum_{d} w_{id}\, g \cdot (r_d - r_i)
          + \frac{\rho}{\Delta t} \langle\nabla\cdot (\Delta t\, g\, \chi_f)\rangle_i,

:math:`\chi_f` = 1 on fluid particles (those gravity advances), 0 on boundary particles.
The fluid's own pairs are untouched (g dt is uniform over them), and the wall's
impermeability to the fluid's motion stays in the divergence of the rest of ``u*``. A
fluid at rest on a full lattice next to a wall or a body is then an exact discrete
solution of the PPE. Where a boundary moves, its velocity (its acceleration) still
enters through the divergence, as before; gravity is the fluid's, so the hydrostatic
continuation uses g alone (Adami, Hu and Adams 2012, eq. 27, with the wall's
acceleration carried by the divergence instead).

Typical use (the solver, after the divergence of ``u*``)::

    div += gravity_divergence_shift(a, b, x, fluid, boundary, density_only,
                                    pressure_particle, g, dt, re_n, n0, re_lap, n0_lap,
                                    lam)
"""

from __future__ import annotations

import numpy as np

from fsikit_mps.kernels import weight
from fsikit_mps.operators import DIMENSIONS, divergence_factors


def gravity_divergence_shift(a: np.ndarray, b: np.ndarray, x: np.ndarray,
                             fluid: np.ndarray, boundary: np.ndarray,
                             density_only: np.ndarray, pressure_particle: np.ndarray,
                             g: np.ndarray, dt: float, re_n: float, n0: float,
                             re_lap: float, n0_lap: float, lam: float,
                             rate: bool = False) -> np.ndarray:
    r"""(N,) [1/s]: what to add to the divergence of ``u*`` so that the mixed source
    ``-(rho/dt) div`` gains :math:`\Delta f_i` above (``"neumann"``):

    .. math:: -\Delta t \frac{2d}{\lambda n^0} \sum_d w_{id}\, g\cdot(r_d - r_i)
              - \frac{d}{n^0} \sum_{j} \frac{(\chi_j - \chi_i) \Delta t\, g \cdot r_{ij}}
                {|r_{ij}|^2} w_{ij}

    the first over the density-only particles d within ``re_lap`` of each pressure
    particle i (Laplacian weights), the second over the pairs of a fluid and a
    ``boundary`` particle within ``re_n`` (the divergence's weights), :math:`\chi` =
    ``fluid``. Pairs ``a, b`` (unordered) at the positions ``x`` (N, 2) [m]; ``g`` (2,)
    [m/s^2]; masks (N,) bool; radii [m]; ``n0``, ``n0_lap`` [1], ``lam`` [m^2]. With
    ``rate`` the second sum takes the density rate's pair factor in place of
    :math:`w/r^2` and ``n0`` is its normalisation (the divergence it corrects is that
    form's: fsikit_mps.kernels_density_rate)."""
    count = len(x)
    shift = np.zeros(count)
    special = boundary | density_only
    m = special[a] | special[b]
    a, b = a[m], b[m]
    rij = x[b] - x[a]                                       # r_b - r_a
    dist = np.sqrt(np.einsum("ij,ij->i", rij, rij))
    g_r = rij @ g                                            # g . (r_b - r_a)
    # the Neumann term: d = b seen from a (g.(r_d - r_i) = g_r), and d = a from b (-g_r)
    lap = (dist < re_lap) & (dist > 0)
    c = (2.0 * DIMENSIONS / (lam * n0_lap)) * weight(np.where(lap, dist, re_lap), re_lap)
    for i, d, sign in ((a, b, 1.0), (b, a, -1.0)):
        use = lap & pressure_particle[i] & density_only[d]
        shift -= dt * np.bincount(i[use], sign * c[use] * g_r[use], minlength=count)
    # gravity's share of the divergence against the boundary: flux (chi_b - chi_a) dt g.r
    pair = (dist < re_n) & (dist > 0) & ((fluid[a] & boundary[b]) | (boundary[a] & fluid[b]))
    chi = fluid.astype(float)
    a, b, dist = a[pair], b[pair], dist[pair]
    flux = (DIMENSIONS / n0) * (chi[b] - chi[a]) * dt * g_r[pair] \
        * divergence_factors(dist, re_n, rate)
    shift -= np.bincount(a, flux, minlength=count) + np.bincount(b, flux, minlength=count)
    return shift
