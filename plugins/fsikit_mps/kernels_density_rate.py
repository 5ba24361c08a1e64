r"""The pair factor of the velocity divergence in its two forms (``source_divergence``
in :class:`fsikit_mps.params.MPSParams`), as a compiled function the numba kernels
inline; :func:`fsikit_mps.operators.divergence_factors` is its NumPy reference.

Both forms are :math:`\langle\nabla\cdot u\rangle_i = \frac{d}{N_f}\sum_j f(r_{ij})
\frac{(u_j - u_i)\cdot r_{ij}}{r_{ij}^2}` with :math:`N_f = \sum_j f(r_{ij})` on the
full square lattice, so both are exact for a linear field there:

- ``"mps"`` (Tanaka and Masunaga 2010): :math:`f = w = r_e/r - 1`, :math:`N_f = n^0`;
- ``"density-rate"``: :math:`f = -r\, w'(r) = r_e / r`, so that
  :math:`\sum_j f (u_{ij}\cdot r_{ij})/r_{ij}^2 = -\sum_j w'(r_{ij})\, (r_{ij}\cdot
  u_{ij})/r_{ij} = -Dn_i/Dt`: the divergence is the rate of change of the number
  density :math:`n_i = \sum_j w(r_{ij})` itself, :math:`Dn_i/Dt = -(N_f/d)
  \langle\nabla\cdot u\rangle_i` (over the pairs it is summed on). A velocity field
  the PPE makes divergence-free then leaves :math:`n_i` unchanged to first order in
  dt, where the MPS form leaves a drift that the density term has to undo
  (docs/mps.md, "The cylinder in a channel").

The factor returned is :math:`f(r)/r^2` [1/m^2]; the caller multiplies by
:math:`d/N_f` (:func:`fsikit_mps.operators.divergence_normalisation`).
"""

from __future__ import annotations

import numba


@numba.njit(cache=True, inline="always")
def divergence_factor(r: float, re: float, rate: bool) -> float:
    """f(r)/r^2 [1/m^2] of a pair at distance ``r`` [m], 0 < r < re [m] (checked by the
    caller): (re/r - 1)/r^2 (MPS) or, with ``rate``, re/r^3 (density rate)."""
    if rate:
        return re / (r * r * r)
    return (re / r - 1.0) / (r * r)
