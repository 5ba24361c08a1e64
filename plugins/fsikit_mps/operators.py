"""MPS particle interaction models as pure functions of pair lists (paper section 2.2).

Every operator takes unordered pairs ``a, b`` (index arrays, ``a != b``), the pair vector
``rij = r_b - r_a`` [m] and distance ``dist`` [m] (from
:meth:`fsikit.particles.PairList.geometry`, filtered by the caller to the pairs that
may interact), a field on the particles and the particle count. Pairs outside the
radius ``re`` carry zero weight, so callers may pass a list built for a larger radius.
Sums over neighbours are two ``np.bincount`` scatters, one per pair direction.

Typical use::

    n = number_density(a, b, dist, re, count)                       # eq. 5
    grad = gradient(a, b, rij, dist, p, re, n0, count)             # eq. 6, phi' = min
    lap = laplacian(a, b, dist, u, re, n0_lap, lam, count)         # Laplacian model
    force = reaction(a, b, to_a, to_b, fluid, solid, count, mass)  # on a solid [N/m]
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from fsikit_mps.kernels import lattice_offsets, weight
from fsikit_mps.params import MPSParams

DIMENSIONS = 2
Reference = Literal["min", "self"]
Form = Literal["mps", "cmps", "corrected", "corrected-cmps"]
# form -> (symmetric pair term of Khayyer and Gotoh 2008, corrective matrix C_i)
FORMS: dict[str, tuple[bool, bool]] = {
    "mps": (False, False), "cmps": (True, False),
    "corrected": (False, True), "corrected-cmps": (True, True)}


def scatter(a: np.ndarray, b: np.ndarray, to_a: np.ndarray, to_b: np.ndarray,
            count: int) -> np.ndarray:
    """Per-particle sums of pair terms: ``out[a] += to_a``, ``out[b] += to_b``.

    ``to_a``/``to_b`` are (M,) or (M, k); the result is (count,) or (count, k).
    """
    if to_a.ndim == 1:
        return (np.bincount(a, to_a, minlength=count)
                + np.bincount(b, to_b, minlength=count))
    return np.stack([scatter(a, b, to_a[:, c], to_b[:, c], count)
                     for c in range(to_a.shape[1])], axis=1)


def number_density(a: np.ndarray, b: np.ndarray, dist: np.ndarray, re: float,
                   count: int) -> np.ndarray:
    r"""Particle number density :math:`n_i = \sum_{j \ne i} w(|r_j - r_i|)` (eq. 5), (count,)."""
    w = weight(dist, re)
    return scatter(a, b, w, w, count)


def reference_values(a: np.ndarray, b: np.ndarray, dist: np.ndarray, phi: np.ndarray,
                     re: float, mode: Reference) -> np.ndarray:
    r"""The value :math:`\phi'_i` of eq. 6, (count,).

    ``"min"``: :math:`\min_j \phi_j` over the neighbours with :math:`w \ne 0` (paper
    section 2.2, Koshizuka and Oka 1996), which makes every pair force repulsive; a
    particle without neighbours keeps its own value. ``"self"``: :math:`\phi_i`.
    """
    ref = np.array(phi, dtype=float, copy=True)
    if mode == "self":
        return ref
    inside = dist < re
    a, b = a[inside], b[inside]
    lowest = np.full(len(phi), np.inf)
    np.minimum.at(lowest, a, phi[b])
    np.minimum.at(lowest, b, phi[a])
    has = np.isfinite(lowest)
    ref[has] = lowest[has]
    return ref


def gradient_pair_terms(a: np.ndarray, b: np.ndarray, rij: np.ndarray, dist: np.ndarray,
                        phi: np.ndarray, ref: np.ndarray, re: float, n0: float,
                        symmetric: bool = False,
                        correction: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray]:
    r"""Pair contributions to the gradient, eq. 6: ``(of b to a, of a to b)``, each (M, 2).

    .. math:: \frac{d}{n^0} \frac{\phi_j - \phi'_i}{|r_{ij}|^2} (r_j - r_i) w(|r_{ij}|)

    ``symmetric``: the momentum-conserving form of Khayyer and Gotoh (2008, CMPS),
    :math:`(\phi_i + \phi_j) - (\phi'_i + \phi'_j)` in place of
    :math:`\phi_j - \phi'_i`, so the two terms of a pair are opposite. ``correction``:
    (count, 2, 2) matrices :math:`C_i` (:func:`correction_matrices`) applied to the
    term on i (Khayyer and Gotoh 2011; Randles and Libersky 1996).
    """
    g = (DIMENSIONS / n0) * weight(dist, re) / dist**2     # (M,)  d w / (n0 r^2)
    if symmetric:
        on_a = phi[a] + phi[b] - ref[a] - ref[b]
        on_b = on_a
    else:
        on_a, on_b = phi[b] - ref[a], phi[a] - ref[b]
    to_a = (on_a * g)[:, None] * rij                        # r_j - r_i = +rij for i = a
    to_b = (on_b * g)[:, None] * -rij
    if correction is not None:
        to_a = np.einsum("mij,mj->mi", correction[a], to_a)
        to_b = np.einsum("mij,mj->mi", correction[b], to_b)
    return to_a, to_b


def correction_matrices(a: np.ndarray, b: np.ndarray, rij: np.ndarray, dist: np.ndarray,
                        re: float, n0: float, count: int, floor: float) -> np.ndarray:
    r"""(count, 2, 2) corrective matrices :math:`C_i = A_i^{-1}` of the first-order
    consistent gradient (Randles and Libersky 1996; Khayyer and Gotoh 2011), with

    .. math:: A_i = \frac{d}{n^0} \sum_j w(|r_{ij}|) \frac{r_{ij} \otimes r_{ij}}{|r_{ij}|^2}

    over the same pairs as the gradient (so :math:`A_i = I` on a full square lattice
    and the corrected eq. 6 with :math:`\phi'_i = \phi_i` is exact for linear fields on
    any neighbourhood). Where the smaller eigenvalue of :math:`A_i` is below ``floor``
    (isolated or nearly one-dimensional neighbourhoods, e.g. spray) :math:`C_i = I`:
    the plain eq. 6 there, since the inverse would amplify the noise without bound.
    """
    g = (DIMENSIONS / n0) * weight(dist, re) / dist**2
    outer = (g[:, None, None] * rij[:, :, None] * rij[:, None, :]).reshape(-1, 4)
    matrix = scatter(a, b, outer, outer, count).reshape(count, 2, 2)
    return invert_or_identity(matrix, floor)


def invert_or_identity(matrix: np.ndarray, floor: float) -> np.ndarray:
    """Inverses of symmetric (count, 2, 2) matrices; the identity where the smaller
    eigenvalue is below ``floor``."""
    xx, xy, yy = matrix[:, 0, 0], matrix[:, 0, 1], matrix[:, 1, 1]
    smallest = 0.5 * (xx + yy) - np.sqrt(0.25 * (xx - yy) ** 2 + xy**2)
    good = smallest >= floor
    out = np.broadcast_to(np.eye(2), matrix.shape).copy()
    det = xx[good] * yy[good] - xy[good] ** 2
    out[good, 0, 0] = yy[good] / det
    out[good, 1, 1] = xx[good] / det
    out[good, 0, 1] = out[good, 1, 0] = -xy[good] / det
    return out


def variant_pair_terms(a: np.ndarray, b: np.ndarray, rij: np.ndarray, dist: np.ndarray,
                       phi: np.ndarray, re: float, n0: float, count: int,
                       mode: Reference = "min", form: Form = "mps",
                       floor: float = MPSParams.correction_floor
                       ) -> tuple[np.ndarray, np.ndarray]:
    r"""The pair terms ``(of b to a, of a to b)``, each (M, 2), of :func:`gradient`: eq. 6
    with :math:`\phi'_i` of ``mode`` (:func:`reference_values`) in the variant ``form``
    (:data:`FORMS`; ``floor`` the conditioning limit of :func:`correction_matrices`)."""
    ref = reference_values(a, b, dist, phi, re, mode)
    symmetric, corrected = FORMS[form]
    matrices = correction_matrices(a, b, rij, dist, re, n0, count, floor) \
        if corrected else None
    return gradient_pair_terms(a, b, rij, dist, phi, ref, re, n0, symmetric, matrices)


def gradient(a: np.ndarray, b: np.ndarray, rij: np.ndarray, dist: np.ndarray,
             phi: np.ndarray, re: float, n0: float, count: int,
             mode: Reference = "min", form: Form = "mps",
             floor: float = MPSParams.correction_floor) -> np.ndarray:
    r"""MPS gradient :math:`\langle \nabla \phi \rangle_i` (eq. 6), (count, 2), units of
    ``phi`` per metre; ``mode`` chooses :math:`\phi'_i` (:func:`reference_values`),
    ``form`` the variant (:data:`FORMS`), ``floor`` the conditioning limit of
    :func:`correction_matrices`."""
    to_a, to_b = variant_pair_terms(a, b, rij, dist, phi, re, n0, count, mode, form,
                                    floor)
    return scatter(a, b, to_a, to_b, count)


def laplacian_pair_terms(a: np.ndarray, b: np.ndarray, dist: np.ndarray, phi: np.ndarray,
                         re: float, n0: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    r"""Pair contributions to the Laplacian model: ``(of b to a, of a to b)``.

    .. math:: \frac{2d}{\lambda n^0} (\phi_j - \phi_i) w(|r_{ij}|)

    ``n0`` and ``lam`` [m^2] must be those of the same radius ``re`` (Laplacian radius).
    """
    c = (2.0 * DIMENSIONS / (lam * n0)) * weight(dist, re)
    diff = phi[b] - phi[a]
    if diff.ndim > 1:
        c = c[:, None]
    return c * diff, -c * diff


def laplacian(a: np.ndarray, b: np.ndarray, dist: np.ndarray, phi: np.ndarray, re: float,
              n0: float, lam: float, count: int) -> np.ndarray:
    r"""MPS Laplacian :math:`\langle \nabla^2 \phi \rangle_i` (paper section 2.2); ``phi``
    (count,) or (count, k); units of ``phi`` per m^2."""
    to_a, to_b = laplacian_pair_terms(a, b, dist, phi, re, n0, lam)
    return scatter(a, b, to_a, to_b, count)


def divergence_factors(dist: np.ndarray, re: float, rate: bool = False) -> np.ndarray:
    r"""(M,) [1/m^2] pair factors :math:`f(r)/r^2` of the divergence, 0 beyond ``re``:
    :math:`f = w` (MPS) or, with ``rate``, :math:`f = -r w'(r) = r_e/r` (the number
    density's rate; :mod:`fsikit_mps.kernels_density_rate`)."""
    with np.errstate(divide="ignore", invalid="ignore"):   # r = 0: inf, as weight()
        f = re / dist if rate else weight(dist, re)
        return np.where(dist < re, f / dist**2, 0.0)


def divergence_normalisation(re: float, l0: float, rate: bool = False) -> float:
    r""":math:`N_f = \sum_j f(|r_{ij}|)` [1] on the full square lattice of spacing ``l0``
    [m]: :math:`n^0` for the MPS form, :math:`\sum_j r_e/r` for the density rate (18.54
    at :math:`r_e = 2.1 l_0`), so that :math:`\frac{d}{N_f}\sum_j f\,
    r_{ij}\otimes r_{ij}/r_{ij}^2 = I` there and the divergence of a linear field is
    exact."""
    offsets = lattice_offsets(re, l0)
    dist = np.hypot(offsets[:, 0], offsets[:, 1])
    return float((divergence_factors(dist, re, rate) * dist**2).sum())


def divergence(a: np.ndarray, b: np.ndarray, rij: np.ndarray, dist: np.ndarray,
               u: np.ndarray, re: float, n0: float, count: int,
               rate: bool = False) -> np.ndarray:
    r"""Divergence :math:`\frac{d}{N_f}\sum_j f(r_{ij}) \frac{(u_j - u_i)\cdot
    (r_j - r_i)}{|r_{ij}|^2}` [1/s] of a (count, 2) velocity field: the MPS form
    :math:`f = w` (Tanaka and Masunaga 2010) or, with ``rate``, the number density's
    rate :math:`f = -r w'` (:mod:`fsikit_mps.kernels_density_rate`); ``n0`` is the
    form's :math:`N_f` (:func:`divergence_normalisation`)."""
    g = (DIMENSIONS / n0) * divergence_factors(dist, re, rate)
    flux = np.einsum("ij,ij->i", u[b] - u[a], rij) * g
    return scatter(a, b, flux, flux, count)


def reaction(a: np.ndarray, b: np.ndarray, to_a: np.ndarray, to_b: np.ndarray,
             fluid: np.ndarray, target: np.ndarray, count: int, mass: float) -> np.ndarray:
    """(count, 2) [N/m]: ``-sum_i m a_ij`` over the fluid particles i at each ``target``
    particle j (the viscous force on a solid), from the pair accelerations [m/s^2]
    (``to_a``: of b on a, ``to_b``: of a on b) and the particle mass [kg/m]."""
    on_b = fluid[a] & target[b]
    on_a = fluid[b] & target[a]
    where = np.concatenate([b[on_b], a[on_a]])
    value = np.concatenate([to_a[on_b], to_b[on_a]])
    return -mass * np.stack([np.bincount(where, value[:, c], minlength=count)
                             for c in range(2)], axis=1)
