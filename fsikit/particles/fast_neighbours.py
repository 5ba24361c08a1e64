"""Neighbour search by a cell list (numba): the fast twin of ``PairList.build``.

Particles are binned into square cells of side ``radius`` (a counting sort by cell);
each particle then tests the particles of its own and the eight surrounding cells, once
to count its pairs (the row offsets ``start``) and once to write them (serial: on a
shared 2-core machine the threaded version was slower; the list is rebuilt only when
the skin is used up). The pairs come out by rows (``PairList``: ``a`` ascending, then
``b``), with ``a < b``, ``b`` as uint32: the order a CSR assembly needs to write sorted
rows in one pass (the MPS plugin's ``assemble_csr``), a quarter of the memory of two
int64 indices, and unsigned, so that numba kernels index with them without testing for
negative indices (20-35 % faster MPS kernels at 20k particles). uint32 limits a list to
fewer than 2^32 particles (a ValueError beyond).

Typical use::

    pairs = build_pairs(position, radius)      # a PairList, same pairs as PairList.build
"""

from __future__ import annotations

import numba
import numpy as np

from fsikit.particles.neighbours import PairList


@numba.njit(cache=True)
def _bin(position: np.ndarray, radius: float):
    """Counting sort of the particles by cell: (cell of each particle, first slot of
    each cell in ``order`` (cells + 1), ``order``, cells along x, cells along y)."""
    n = position.shape[0]
    x0 = position[:, 0].min()
    y0 = position[:, 1].min()
    nx = int((position[:, 0].max() - x0) / radius) + 1
    ny = int((position[:, 1].max() - y0) / radius) + 1
    cell = np.empty(n, np.int64)
    start = np.zeros(nx * ny + 1, np.int64)
    for i in range(n):
        cx = int((position[i, 0] - x0) / radius)
        cy = int((position[i, 1] - y0) / radius)
        cell[i] = cx * ny + cy
        start[cell[i] + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return cell, start, order, nx, ny


@numba.njit(cache=True)
def _partners(i, position, r2, cell, start, order, nx, ny, out, first, write):
    """How many j > i lie within sqrt(r2) of particle i (own and eight adjacent
    cells); with ``write``, they are also stored in ``out[first:]``."""
    cx, cy = cell[i] // ny, cell[i] % ny
    found = 0
    for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
        for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
            c = gx * ny + gy
            for s in range(start[c], start[c + 1]):
                j = order[s]
                if j > i:
                    dx = position[j, 0] - position[i, 0]
                    dy = position[j, 1] - position[i, 1]
                    if dx * dx + dy * dy < r2:
                        if write:
                            out[first + found] = j
                        found += 1
    return found


@numba.njit(cache=True)
def _cell_pairs(position: np.ndarray, radius: float):
    n = position.shape[0]
    cell, start, order, nx, ny = _bin(position, radius)
    r2 = radius * radius
    count = np.zeros(n + 1, np.int64)
    none = np.empty(0, np.uint32)
    for i in range(n):
        count[i + 1] = count[i] + _partners(i, position, r2, cell, start, order, nx, ny,
                                            none, 0, False)
    b = np.empty(count[n], np.uint32)
    for i in range(n):
        _partners(i, position, r2, cell, start, order, nx, ny, b, count[i], True)
        b[count[i]:count[i + 1]].sort()
    return count, b


def build_pairs(position: np.ndarray, radius: float) -> PairList:
    """All pairs closer than ``radius`` [m], lexicographically sorted uint32 (see module).

    Raises ValueError on non-finite positions (as the cKDTree does); particles spread
    over far more cells than there are particles go to ``PairList.build`` instead, whose
    pairs are then sorted and cast the same way (the order and dtype hold either way).
    """
    if len(position) >= 2**32:
        raise ValueError(f"{len(position)} particles: the pair list's uint32 indices "
                         "hold fewer than 2^32")
    position = np.ascontiguousarray(position, dtype=float)
    if len(position) < 2:
        empty = np.zeros(0, dtype=np.int64)
        return PairList.from_pairs(empty, empty, radius, position.copy(), np.uint32)
    if not np.isfinite(position).all():
        raise ValueError("particle positions must be finite (nan or inf found)")
    cells = np.prod(np.ptp(position, axis=0) / radius + 1.0)
    if cells > 4.0 * len(position) + 1e4:     # scattered far apart: the tree is leaner
        tree = PairList.build(position, radius)
        return PairList(tree.start, tree.b.astype(np.uint32), radius, tree.origin)
    start, b = _cell_pairs(position, float(radius))
    return PairList(start, b, radius, position.copy())
