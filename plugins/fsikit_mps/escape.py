"""Escaping particles: fluid that left the domain or flies off as isolated spray.

A fluid particle is retired (its id is never reused, its output slot turns NaN, as the
outflow retires particles) when, after a step,

- it lies outside the solver's domain box (the tank or open-boundary boxes plus one
  spacing; above an open tank the box has no ceiling: spray there falls back), or
- it has had no neighbour at all within the number-density radius ``re`` (``n*_i = 0``:
  an isolated droplet, which the particle method cannot resolve) for longer than the
  spray time ``T_s``. The default ``T_s = 2 sqrt(2 H / |g|)``, ``H`` the domain height,
  is the flight time of a ballistic droplet thrown up to the top of the domain and
  falling back: an isolated droplet that stays in the domain meets fluid or a wall
  again within ``T_s``.

Neither is a divergence: the scheduler counts them (``fluid_retired``) and stops the run
only when the retired fraction or the kinetic energy show the fluid as a whole failing
(:mod:`fsikit.guards`).

Typical use (``MPSSolver._finish`` does this)::

    clock = SprayClock()
    gone = clock.escaped(store.position, store.kind, store.id, n_star, dt, lower, upper,
                         spray_time)
    store.retire(gone)
"""

from __future__ import annotations

import math

import numpy as np

from fsikit.state import ParticleKind


def spray_time(height: float, gravity: float) -> float:
    """``2 sqrt(2 H / g)`` [s]: up and down through the domain height ``H`` [m] at
    gravity ``g`` [m/s^2]; infinite without gravity (no isolated droplet is retired)."""
    return 2.0 * math.sqrt(2.0 * height / gravity) if gravity > 0 else math.inf


class SprayClock:
    """Seconds each particle (by stable id) has spent with no neighbour within re."""

    def __init__(self) -> None:
        self.alone = np.zeros(0)

    def escaped(self, position: np.ndarray, kind: np.ndarray, ids: np.ndarray,
                n_star: np.ndarray, dt: float, lower: np.ndarray, upper: np.ndarray,
                limit: float) -> np.ndarray:
        """(N,) bool: fluid particles outside [lower, upper] [m], or isolated
        (``n_star == 0``) for more than ``limit`` [s] after this step of ``dt`` [s]."""
        largest = int(ids.max(initial=-1))
        if len(self.alone) <= largest:
            # grown by an eighth at least (new ids come in batches from an inflow): a
            # copy now and then, not twice the ids held for good (memory)
            grown = np.zeros(max(largest + 1, len(self.alone) + len(self.alone) // 8))
            grown[:len(self.alone)] = self.alone
            self.alone = grown
        fluid = kind == ParticleKind.FLUID
        isolated = fluid & (n_star <= 0.0)
        alone = self.alone[ids]
        alone += dt
        alone[~isolated] = 0.0
        self.alone[ids] = alone
        np.take(self.alone, ids, out=alone)     # read back: an image shares its id
        outside = ((position < lower) | (position > upper)).any(axis=1)
        return fluid & (outside | (alone > limit))
