"""Fused numba twin of :func:`fsikit_mps.solid_force.face_pressure`: the fluid's pressure
at the solid's face points, one pass over the unordered pairs by rows (``start``, ``b``). Tested against
the NumPy reference in ``tests/mps/test_solid_force.py``.

Typical use::

    p_face = face_pressure(start, b, x, pressure, accel, fluid, face, area, re, rho)
"""

from __future__ import annotations

import numba
import numpy as np

from fsikit_mps.kernels_weight import pair_weight, row_pair
from fsikit_mps.solid_force import NEAREST

jit = numba.njit(cache=True, error_model="numpy")


@jit
def _add(f, s, x, pressure, accel, face, area, re, rho, numerator, denominator):
    dx = x[f, 0] - face[s, 0]                       # r_f - y
    dy = x[f, 1] - face[s, 1]
    r = max(np.sqrt(dx * dx + dy * dy), NEAREST * re)
    if r < re and dx * area[s, 0] + dy * area[s, 1] > 0.0:     # in front of the face
        w = pair_weight(r, re)
        numerator[s] += w * (pressure[f] + rho * (accel[f, 0] * dx + accel[f, 1] * dy))
        denominator[s] += w


@jit
def face_pressure(start, b, x, pressure, accel, fluid, face, area, re, rho):
    """(N,) pressure [Pa] at the face points of the particles with a nonzero ``area``
    (0 elsewhere and where no fluid particle is within ``re`` in front of the face)."""
    n = x.shape[0]
    has_face = (area[:, 0] != 0.0) | (area[:, 1] != 0.0)
    numerator = np.zeros(n)
    denominator = np.zeros(n)
    for row in range(start.shape[0] - 1):
        for k in range(start[row], start[row + 1]):
            i, j = row_pair(row, b, k)
            if fluid[i] and has_face[j]:
                _add(i, j, x, pressure, accel, face, area, re, rho, numerator, denominator)
            if fluid[j] and has_face[i]:
                _add(j, i, x, pressure, accel, face, area, re, rho, numerator, denominator)
    out = np.zeros(n)
    for p in range(n):
        if denominator[p] > 0.0:
            out[p] = numerator[p] / denominator[p]
    return out
