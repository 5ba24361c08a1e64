"""Numba kernels of the free-surface and regularisation options: the fast twins of
:func:`fsikit_mps.shifting.concentration_gradient`, ``surface_vicinity`` and of
:mod:`fsikit_mps.surface` (tests in
``tests/mps/test_surface_variants.py`` hold them equal to round-off).

Typical use::

    gradient = concentration_gradient(start, b, x, re_n, n0)
"""

from __future__ import annotations

import numba
import numpy as np

from fsikit_mps.kernels_weight import pair_weight, row_pair
from fsikit_mps.operators import DIMENSIONS

jit = numba.njit(cache=True, error_model="numpy")


@jit
def concentration_gradient(start, b, x, re, n0):
    """(N, 2) [1/m]: ``d/n0 sum_j (r_j - r_i) w / r^2`` over the pairs within ``re``
    [m] at positions ``x`` [m]."""
    n = x.shape[0]
    out = np.zeros((n, 2))
    g0 = DIMENSIONS / n0
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            r2 = dx * dx + dy * dy
            r = np.sqrt(r2)
            if r < re:
                c = g0 * pair_weight(r, re) / r2
                out[i, 0] += c * dx
                out[i, 1] += c * dy
                out[j, 0] -= c * dx
                out[j, 1] -= c * dy
    return out


@jit
def mirror_gradient(start, b, x, felt, surface, mirrored, normal, h, re, n0):
    """The twin of :func:`fsikit_mps.surface.mirror_gradient` at positions ``x`` [m]:
    (N, 2) [Pa/m] over the mirror ghosts of the ``surface`` particles."""
    n = x.shape[0]
    out = np.zeros((n, 2))
    g0 = DIMENSIONS / n0
    tiny = 1e-9 * max(h, 1e-300)
    for row in range(start.shape[0] - 1):
        p = np.uint32(row)        # unsigned: numba skips the negative-index test
        for k in range(start[row], start[row + 1]):
            for side in range(2):
                i, j = (p, b[k]) if side == 0 else (b[k], p)
                if not (surface[i] and mirrored[j]):
                    continue
                dx = x[j, 0] - x[i, 0]
                dy = x[j, 1] - x[i, 1]
                s = dx * normal[i, 0] + dy * normal[i, 1]
                if s >= h - tiny:
                    continue
                gx = dx + 2.0 * (h - s) * normal[i, 0]
                gy = dy + 2.0 * (h - s) * normal[i, 1]
                r2 = gx * gx + gy * gy
                r = np.sqrt(r2)
                if r < re:
                    c = g0 * (-felt[j] - felt[i]) * pair_weight(r, re) / r2
                    out[i, 0] += c * gx
                    out[i, 1] += c * gy
    if h > 0 and 2.0 * h < re:
        c = g0 * pair_weight(2.0 * h, re) / (4.0 * h * h)
        for i in range(n):
            if surface[i]:
                out[i, 0] += c * (-2.0 * felt[i]) * 2.0 * h * normal[i, 0]
                out[i, 1] += c * (-2.0 * felt[i]) * 2.0 * h * normal[i, 1]
    return out


@jit
def pressure_direction(start, b, x, felt, pressure_particle, re):
    """The twin of :func:`fsikit_mps.surface.pressure_direction` at positions ``x``,
    over the pairs of ``pressure_particle`` s."""
    n = x.shape[0]
    out = np.zeros((n, 2))
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            if not (pressure_particle[i] and pressure_particle[j]):
                continue
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            r2 = dx * dx + dy * dy
            r = np.sqrt(r2)
            if r < re:
                c = (felt[j] - felt[i]) * pair_weight(r, re) / r2
                out[i, 0] += c * dx
                out[i, 1] += c * dy
                out[j, 0] += c * dx
                out[j, 1] += c * dy
    return out


@jit
def surface_vicinity(start, b, x, surface, re):
    """The twin of :func:`fsikit_mps.shifting.surface_vicinity` at positions ``x``."""
    near = surface.copy()
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            if surface[i] == surface[j]:
                continue
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            if dx * dx + dy * dy < re * re:
                near[i] = True
                near[j] = True
    return near
