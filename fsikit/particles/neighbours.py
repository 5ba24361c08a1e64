"""Neighbour search: one pair list per step, shared by every operator.

Pairs are unordered (``a < b``) and found with :class:`scipy.spatial.cKDTree` within a
search radius ``re_max + skin``. Operators take the pair list with the distances at the
positions they need (``r^k`` for the explicit step, ``r*`` for the pressure step) and
keep the pairs inside their own radius, so one tree query serves the whole step as long
as no particle moved more than ``skin / 2`` since the list was built (the classic Verlet
list argument: two particles then approach by at most ``skin``).

The list is stored by rows, as a CSR graph: the pairs of particle ``i`` are
``(i, b[k])`` for ``k`` in ``start[i]:start[i + 1]``, sorted by ``i`` then ``b[k]``: one
index per pair and N + 1 row offsets, half the memory of both indices (at 320k particles
and ~18 pairs each: 24 MB less with uint32 indices). Compiled kernels loop over the rows;
``a``, the first index of every pair, is built on first use (and then kept) for NumPy
code that gathers over the pairs.

Typical use::

    pairs = PairList.build(position, radius)
    rij, dist = pairs.geometry(position)       # (M, 2) r_b - r_a [m], (M,) |r_ab| [m]
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class PairList:
    """Unordered particle pairs ``(a, b)``, ``a < b``, within ``radius`` [m] of
    ``origin`` (the positions [m] they were found at), by rows (module docstring):
    ``start`` (N + 1,) int64 offsets into ``b`` (M,)."""

    start: np.ndarray
    b: np.ndarray
    radius: float
    origin: np.ndarray

    @classmethod
    def from_pairs(cls, a: np.ndarray, b: np.ndarray, radius: float,
                   origin: np.ndarray, dtype=np.int64) -> "PairList":
        """The list of the pairs ``a[k] < b[k]`` in any order: sorted by rows, ``b`` cast
        to ``dtype``."""
        order = np.lexsort((b, a))
        start = np.zeros(len(origin) + 1, np.int64)
        np.cumsum(np.bincount(a, minlength=len(origin)), out=start[1:])
        return cls(start, b[order].astype(dtype), radius, origin)

    @classmethod
    def build(cls, position: np.ndarray, radius: float) -> "PairList":
        """All pairs closer than ``radius`` [m] (one cKDTree query, vectorised)."""
        position = np.ascontiguousarray(position, dtype=float)
        if len(position) < 2:
            empty = np.zeros(0, dtype=np.int64)
            return cls.from_pairs(empty, empty, radius, position.copy())
        from scipy.spatial import cKDTree     # here: the numba cell list needs no scipy

        found = cKDTree(position).query_pairs(radius, output_type="ndarray")
        found = found.astype(np.int64, copy=False)
        return cls.from_pairs(found[:, 0], found[:, 1], radius, position.copy())

    @cached_property
    def a(self) -> np.ndarray:
        """(M,) the first index of every pair (of ``b``'s dtype), built on first use."""
        rows = np.arange(len(self.start) - 1, dtype=self.b.dtype)
        return np.repeat(rows, np.diff(self.start))

    def geometry(self, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(rij, dist)``: ``rij = r_b - r_a`` (M, 2) [m] and ``|rij|`` (M,) [m]."""
        rij = position[self.b] - position[self.a]
        return rij, np.sqrt(np.einsum("ij,ij->i", rij, rij))

    def still_valid(self, position: np.ndarray, reach: float) -> bool:
        """True while every pair closer than ``reach`` [m] is still in the list, i.e. no
        particle moved more than ``(radius - reach) / 2`` since the build.

        ``position`` must be the same slots the list was built for: adding or retiring
        particles invalidates the list explicitly (``ParticleStore.pairs``); a different
        particle count here is a missed invalidation, a ValueError."""
        if position.shape != self.origin.shape:
            raise ValueError(f"stale pair list: built for {len(self.origin)} particles, "
                             f"used for {len(position)} (invalidate it when particles "
                             "are added or retired)")
        moved = position - self.origin
        step = np.sqrt(np.einsum("ij,ij->i", moved, moved)).max(initial=0.0)
        return 2.0 * step <= self.radius - reach
