"""Fused numba twin of :func:`fsikit_mps.wall_gravity.gravity_divergence_shift`: the
walls' hydrostatic Neumann condition as a shift of the divergence, one pass over the
unordered pairs by rows (``start``, ``b``). Tested against the NumPy reference in
``tests/mps/test_wall_gravity.py``.

Typical use::

    div += gravity_divergence_shift(start, b, x, fluid, boundary, density_only,
                                    pressure_particle, g, dt, re_n, n0, re_lap, n0_lap,
                                    lam)
"""

from __future__ import annotations

import numba
import numpy as np

from fsikit_mps.kernels_density_rate import divergence_factor
from fsikit_mps.kernels_weight import pair_weight, row_pair, separation
from fsikit_mps.operators import DIMENSIONS

jit = numba.njit(cache=True, error_model="numpy")


@jit
def gravity_divergence_shift(start, b, x, fluid, boundary, density_only, pressure_particle,
                             g, dt, re_n, n0, re_lap, n0_lap, lam, rate=False):
    """(N,) [1/s]: the divergence shift of the reference (same arguments)."""
    shift = np.zeros(x.shape[0])
    c_lap = 2.0 * DIMENSIONS / (lam * n0_lap)
    c_div = DIMENSIONS / n0
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            special_i = boundary[i] or density_only[i]
            special_j = boundary[j] or density_only[j]
            if not (special_i or special_j):
                continue
            dx, dy, r = separation(x, i, j)                 # r_j - r_i
            if r <= 0.0:
                continue
            if r < re_lap:
                w = c_lap * pair_weight(r, re_lap) * dt
                g_r = g[0] * dx + g[1] * dy                 # g . (r_j - r_i)
                if pressure_particle[i] and density_only[j]:       # d = j seen from i
                    shift[i] -= w * g_r
                if pressure_particle[j] and density_only[i]:       # d = i seen from j
                    shift[j] += w * g_r
            if r < re_n and ((fluid[i] and boundary[j]) or (boundary[i] and fluid[j])):
                chi = 1.0 if fluid[j] else -1.0              # chi_j - chi_i
                flux = c_div * dt * chi * (g[0] * dx + g[1] * dy) \
                    * divergence_factor(r, re_n, rate)
                shift[i] -= flux
                shift[j] -= flux
    return shift
