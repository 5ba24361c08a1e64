"""Pair geometry for compiled pair loops, shared by every particle method's numba
kernels (numba inlines these, so a kernel calls them at no cost).

Typical use, inside an ``@numba.njit`` loop over the pairs of a pair list (by rows:
``for i ...: for k in range(start[i], start[i + 1]): j = b[k]``, or over ``a[k], b[k]``)::

    dx, dy, r2 = pair_offset(x, i, j)                # r_j - r_i [m], its square [m^2]
    dx, dy, r2, r = pair_within(x, i, j, 2 * h)      # r = 0: beyond 2h, or coincident
    if r == 0.0:
        continue
"""

from __future__ import annotations

import math

import numba


@numba.njit(cache=True, inline="always")
def pair_offset(x, i, j):
    """``(dx, dy, r2)``: the offset ``r_j - r_i`` [m] of particle j from particle i at
    the positions ``x`` (N, 2) [m], and its squared length [m^2]."""
    dx = x[j, 0] - x[i, 0]
    dy = x[j, 1] - x[i, 1]
    return dx, dy, dx * dx + dy * dy


@numba.njit(cache=True, inline="always")
def pair_within(x, i, j, reach):
    """``(dx, dy, r2, r)``: :func:`pair_offset` and the distance ``r`` [m], or ``r = 0``
    where the pair is not closer than ``reach`` [m] (a kernel's support) or the two
    coincide; the square root only for the pairs inside (the list's skin is not)."""
    dx, dy, r2 = pair_offset(x, i, j)
    if r2 >= reach * reach or r2 == 0.0:
        return dx, dy, r2, 0.0
    return dx, dy, r2, math.sqrt(r2)
