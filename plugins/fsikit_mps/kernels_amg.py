"""Numba kernels of one multigrid level visit (:mod:`fsikit_mps.ppe_amg`), on CSR arrays.

A level visit of the cycle is: symmetric Gauss-Seidel (a forward and a backward sweep)
from a zero guess, the residual restricted by ``P^T``, the coarse correction prolonged
by ``P``, symmetric Gauss-Seidel again. The forward sweep from zero adds nothing for the
entries right of the diagonal (they multiply zeros), the restriction scatters each
residual through the row of ``P`` (no transpose of ``P`` is stored), and each kernel is
one pass over its matrix.

The index arrays may be any integer type; unsigned ones (int32 viewed as uint32) spare
numba its test for negative indices, which halves the time of these loops. ``P`` is
given by its rows' first and past-the-end entries (``p_start``, ``p_stop``) rather than
by ``indptr``, so that the finest level's ``P``, whose rows are those of an older
matrix's unknowns, is read in place through two row arrays instead of being copied
(``fsikit_mps.ppe_amg``; 23 MB at 320k particles, each step).

Typical use (``a = (indptr, indices, data)`` of a CSR matrix ``A``,
``p = (indptr[:-1], indptr[1:], indices, data)`` of ``P``, ``b`` (n,), ``coarse`` (m,))::

    x = forward_sweep_from_zero(*a, b)
    sweep(*a, b, x, True)                          # symmetric Gauss-Seidel
    r_coarse = restricted_residual(*a, *p, P.shape[1], x, b)
    prolong_add(*p, coarse, x)
"""

from __future__ import annotations

import numba
import numpy as np

jit = numba.njit(cache=True)


@jit
def forward_sweep_from_zero(indptr, indices, data, b):
    """``x`` (n,) after one forward Gauss-Seidel sweep on ``A x = b`` from ``x = 0``."""
    n = b.shape[0]
    x = np.zeros(n)
    for i in range(n):
        s = b[i]
        diagonal = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j < i:
                s -= data[k] * x[j]
            elif j == i:
                diagonal = data[k]
        x[i] = s / diagonal
    return x


@jit
def sweep(indptr, indices, data, b, x, backward):
    """One Gauss-Seidel sweep on ``A x = b``, in place on ``x``: rows in ascending
    order, or descending with ``backward``."""
    n = b.shape[0]
    for step in range(n):
        i = n - 1 - step if backward else step
        s = b[i]
        diagonal = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j == i:
                diagonal = data[k]
            else:
                s -= data[k] * x[j]
        x[i] = s / diagonal


@jit
def restricted_residual(indptr, indices, data, p_start, p_stop, p_indices, p_data,
                        p_columns, x, b):
    """``P^T (b - A x)`` (p_columns,), from the CSR arrays of ``A`` and the rows of
    ``P`` (row i: entries ``p_start[i]:p_stop[i]`` of ``p_indices``, ``p_data``)."""
    out = np.zeros(p_columns)
    for i in range(b.shape[0]):
        r = b[i]
        for k in range(indptr[i], indptr[i + 1]):
            r -= data[k] * x[indices[k]]
        for k in range(p_start[i], p_stop[i]):
            out[p_indices[k]] += p_data[k] * r
    return out


@jit
def prolong_add(p_start, p_stop, p_indices, p_data, coarse, x):
    """``x += P coarse``, in place (the rows of ``P`` as in :func:`restricted_residual`)."""
    for i in range(x.shape[0]):
        s = 0.0
        for k in range(p_start[i], p_stop[i]):
            s += p_data[k] * coarse[p_indices[k]]
        x[i] += s


@jit
def residual(indptr, indices, data, x, b):
    """``b - A x`` (n,)."""
    out = np.empty(b.shape[0])
    for i in range(b.shape[0]):
        r = b[i]
        for k in range(indptr[i], indptr[i + 1]):
            r -= data[k] * x[indices[k]]
        out[i] = r
    return out


@jit
def cg_update(x, r, d, q, alpha):
    """``x += alpha d`` and ``r -= alpha q``, in place (a CG step without temporaries)."""
    for i in range(x.shape[0]):
        x[i] += alpha * d[i]
        r[i] -= alpha * q[i]


@jit
def jacobi_smoothed(indptr, indices, data, scale, t_indptr, t_indices, t_data):
    """``T - diag(scale) (A T)`` in place on the CSR arrays of ``A T`` (the Jacobi-smoothed
    prolongator), ``T`` given by its CSR arrays, whose entries ``A T`` has at the same
    places (its diagonal makes them nonzero): each entry ``t - s at``, the operations of
    scipy's ``T - (scale * A T)``, so the same bits. Returns False, with ``data``
    untouched, where a row of ``A T`` lacks an entry of ``T`` (an exact cancellation,
    which scipy's product drops)."""
    place = np.empty(t_indices.shape[0], np.int64)
    for i in range(scale.shape[0]):
        for t in range(t_indptr[i], t_indptr[i + 1]):
            k = indptr[i]
            while k < indptr[i + 1] and indices[k] != t_indices[t]:
                k += 1
            if k == indptr[i + 1]:
                return False
            place[t] = k
    for i in range(scale.shape[0]):
        for k in range(indptr[i], indptr[i + 1]):
            data[k] = -(data[k] * scale[i])
        for t in range(t_indptr[i], t_indptr[i + 1]):
            data[place[t]] += t_data[t]
    return True


@jit
def naive_aggregates(indptr, indices, n):
    """``(aggregate of each row (n,), number of aggregates)`` of the graph of an n x n
    CSR matrix, by naive aggregation: each row not yet aggregated, in order, opens an
    aggregate with every neighbour not yet aggregated (pyamg's ``naive_aggregation``,
    the same aggregates)."""
    aggregate = np.full(n, -1, np.int64)
    count = 0
    for i in range(n):
        if aggregate[i] >= 0:
            continue
        aggregate[i] = count
        for k in range(indptr[i], indptr[i + 1]):
            if aggregate[indices[k]] < 0:
                aggregate[indices[k]] = count
        count += 1
    return aggregate, count


@jit
def fitted_candidate(aggregate, count, candidate):
    """``(T values (n,), coarse candidate (count,))`` of the tentative prolongator for
    one candidate B: ``T_i = B_i / |B|_a`` on row i of aggregate a and ``B_c,a = |B|_a``,
    zero for an aggregate where B vanishes (pyamg's ``fit_candidates`` with one
    candidate and its tolerance 1e-10: the same operations, so the same bits)."""
    squares = np.zeros(count)
    for i in range(aggregate.shape[0]):
        squares[aggregate[i]] += candidate[i] * candidate[i]
    coarse = np.zeros(count)
    scale = np.zeros(count)
    for a in range(count):
        norm = np.sqrt(squares[a])
        if norm > 1e-10 * norm:
            scale[a] = 1.0 / norm
            coarse[a] = norm
    values = np.empty(aggregate.shape[0])
    for i in range(aggregate.shape[0]):
        values[i] = candidate[i] * scale[aggregate[i]]
    return values, coarse
