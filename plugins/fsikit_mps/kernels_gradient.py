r"""Fused numba kernel of the pressure gradient and its variants (``gradient``: eq. 6
as written is ``symmetric = corrected = False``): the fast twin of :func:`fsikit_mps.operators.gradient_pair_terms` with
``symmetric`` and ``correction`` (:func:`fsikit_mps.operators.correction_matrices`).

Three passes over the unordered pairs by rows (``start``, ``b`` of a ``PairList``),
distances computed from the positions: the reference ``phi'_i`` (neighbours' minimum),
the corrective matrices ``C_i`` (only when corrected), then the pair terms. Tested
against the NumPy reference in ``tests/mps/test_gradient_variants.py``.

Typical use::

    accel = variant_pressure_terms(start, b, x, felt, pressure_particle, re_n, n0, rho, True,
                                   False, True, 0.35)
"""

from __future__ import annotations

import numba
import numpy as np

from fsikit_mps.kernels_weight import pair_weight, row_pair, separation
from fsikit_mps.operators import DIMENSIONS

jit = numba.njit(cache=True, error_model="numpy")


@jit
def _reference(start, b, x, phi, pressure_particle, re_n, use_minimum):
    ref = phi.copy()
    if not use_minimum:
        return ref
    lowest = np.full(x.shape[0], np.inf)
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            if pressure_particle[i] and pressure_particle[j] and \
                    separation(x, i, j)[2] < re_n:
                lowest[i] = min(lowest[i], phi[j])
                lowest[j] = min(lowest[j], phi[i])
    for i in range(x.shape[0]):
        if np.isfinite(lowest[i]):
            ref[i] = lowest[i]
    return ref


@jit
def _corrections(start, b, x, pressure_particle, re_n, n0, floor):
    """(N, 2, 2) C_i: inverse of d/n0 sum_j w r (x) r / r^2, identity below ``floor``."""
    n = x.shape[0]
    m = np.zeros((n, 3))                       # xx, xy, yy
    g0 = DIMENSIONS / n0
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            if not (pressure_particle[i] and pressure_particle[j]):
                continue
            dx, dy, r = separation(x, i, j)
            if r < re_n:
                g = g0 * pair_weight(r, re_n) / (r * r)
                for p in (i, np.uint32(j)):
                    m[p, 0] += g * dx * dx
                    m[p, 1] += g * dx * dy
                    m[p, 2] += g * dy * dy
    out = np.zeros((n, 2, 2))
    for p in range(n):
        xx, xy, yy = m[p, 0], m[p, 1], m[p, 2]
        smallest = 0.5 * (xx + yy) - np.sqrt(0.25 * (xx - yy) ** 2 + xy * xy)
        if smallest >= floor:
            det = xx * yy - xy * xy
            out[p, 0, 0] = yy / det
            out[p, 1, 1] = xx / det
            out[p, 0, 1] = -xy / det
            out[p, 1, 0] = -xy / det
        else:
            out[p, 0, 0] = 1.0
            out[p, 1, 1] = 1.0
    return out


@jit
def variant_pressure_terms(start, b, x, phi, pressure_particle, re_n, n0, rho, use_minimum,
                           symmetric, corrected, floor):
    """At ``x`` [m]: the pressure acceleration ``-<grad phi>_i / rho`` [m/s^2], (N, 2), of
    the chosen variant (eq. 6; ``symmetric``: Khayyer and Gotoh 2008; ``corrected``:
    C_i with conditioning ``floor``), over pressure-particle pairs."""
    n = x.shape[0]
    ref = _reference(start, b, x, phi, pressure_particle, re_n, use_minimum)
    if corrected:
        c = _corrections(start, b, x, pressure_particle, re_n, n0, floor)
    else:
        c = np.zeros((n, 2, 2))
        for p in range(n):
            c[p, 0, 0] = 1.0
            c[p, 1, 1] = 1.0
    accel = np.zeros((n, 2))
    g0 = DIMENSIONS / (n0 * rho)
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            if not (pressure_particle[i] and pressure_particle[j]):
                continue
            dx, dy, r = separation(x, i, j)
            if r >= re_n:
                continue
            g = g0 * pair_weight(r, re_n) / (r * r)
            if symmetric:
                on_i = -(phi[i] + phi[j] - ref[i] - ref[j]) * g   # times (r_j - r_i)
                on_j = -on_i
            else:
                on_i = -(phi[j] - ref[i]) * g
                on_j = (phi[i] - ref[j]) * g
            ix = on_i * (c[i, 0, 0] * dx + c[i, 0, 1] * dy)
            iy = on_i * (c[i, 1, 0] * dx + c[i, 1, 1] * dy)
            jx = on_j * (c[j, 0, 0] * dx + c[j, 0, 1] * dy)
            jy = on_j * (c[j, 1, 0] * dx + c[j, 1, 1] * dy)
            accel[i, 0] += ix
            accel[i, 1] += iy
            accel[j, 0] += jx
            accel[j, 1] += jy
    return accel
