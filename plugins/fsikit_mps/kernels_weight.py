"""The pair geometry and the MPS weight as compiled functions that every numba kernel
calls (numba inlines them); :func:`fsikit_mps.kernels.weight` is the NumPy reference of
the weight with its cut-off.

    w(r) = re / r - 1     for 0 < r < re   (paper section 2.2)
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def pair_weight(r: float, re: float) -> float:
    """w(r) = re/r - 1 [1] of a pair at distance ``r`` [m] inside the radius ``re`` [m]
    (the caller has checked 0 < r < re)."""
    return re / r - 1.0


@numba.njit(cache=True, inline="always")
def separation(x, i, j):
    """``(dx, dy, r)``: r_j - r_i [m] of the positions ``x`` (N, 2) and its length [m]."""
    dx = x[j, 0] - x[i, 0]
    dy = x[j, 1] - x[i, 1]
    return dx, dy, np.sqrt(dx * dx + dy * dy)


@numba.njit(cache=True, inline="always")
def row_pair(row, b, k):
    """``(i, j)``: the pair ``k`` of row ``row`` of a pair list stored by rows
    (:class:`fsikit.particles.neighbours.PairList`: ``i = row``, ``j = b[k]``); ``i``
    unsigned, so that numba skips the negative-index test."""
    return np.uint32(row), b[k]


@numba.njit(cache=True, inline="always")
def add_pair_density(density, i, j, r, re):
    """Adds the pair's weight w(r) [1] to the number density of both particles (eq. 5)
    when ``r < re`` [m]."""
    if r < re:
        w = pair_weight(r, re)
        density[i] += w
        density[j] += w
