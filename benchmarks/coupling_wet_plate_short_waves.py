"""The light-plate instability of the wet-plate case (docs/coupling.md, section 12):
the plate's short waves, and the one-mode analysis of the coupled step that explains them.

**Runs.** The ``wet-plate`` scene with a plate of density ``--density`` (default the
water's, 1000 kg/m^3) and the iterative coupling at each fluid step of ``--dts`` and each
``coupling.params.force_in_step`` of ``--forces`` (each run is kept in ``--cache`` as its
run file and reused; ``--set`` adds scene overrides, part of the cached name), projects the wetted row's displacement on the clamped span's
sine series, w(x, t) = sum_n a_n(t) sin(n pi x / L), prints a_n at the last frame (and
with ``--steps`` at every frame) and draws |a_n(t)| for the long waves n = 1, 2 and the
short ones n = 7 ... 12::

    python benchmarks/coupling_wet_plate_short_waves.py --forces constant \\
        --figure docs/figures/coupling-wet-plate-short-waves.png
    python benchmarks/coupling_wet_plate_short_waves.py --density 100 --dts 1e-3 \\
        --forces constant auto --interval 1e-3 \\
        --figure docs/figures/coupling-wet-plate-light-ramp.png
    python benchmarks/coupling_wet_plate_short_waves.py --density 100 --dts 1e-3 \\
        --end 0.004 --interval 1e-3 --steps --set 'coupling.params.boundary_velocity="mean"'

**One mode** (``--one-mode``): a plate mode of dry mass m and frequency omega, sub-cycled
exactly within the fluid step dt under the interface force held at F^{n+1} or ramped
from F^n to F^{n+1}, and a fluid that answers the boundary velocity V it is handed (the
last sub-step's, ``end``, or the step's mean (u^{n+1} - u^n) / dt, ``mean``) as an added
mass m_a with a volume spring K_f::

    F^{n+1} = -m_a (V^{n+1} - V^n) / dt - K_f u^{n+1}

Prints the spectral radius of the converged coupled step (the interface fixed point
solved exactly) against omega dt for each of the four combinations.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import xarray as xr
from coupling_added_mass_map import save_figure

MODES = np.arange(1, 13)
SCHEMES = {"held, end": (False, False), "linear, end": (True, False),
           "held, mean": (False, True), "linear, mean": (True, True)}


def run_file(cache: Path, density: float, dt: float, force: str, end: float,
             interval: float, overrides: list[str]) -> Path:
    """The run file of the plate of ``density`` [kg/m^3] at fluid step ``dt`` [s] with
    force_in_step = ``force`` to ``end`` [s], frames every ``interval`` [s], with the
    scene ``overrides``."""
    from fsikit.errors import FsikitError
    from fsikit.scene import load_scene
    from fsikit.scheduler import run_scene

    tag = "".join(f"-{o.split('.')[-1]}" for o in overrides).replace('"', "")
    out = cache / (f"wet-plate-rho{density:g}-dt{dt:g}-{force}-end{end:g}-out{interval:g}"
                   f"{tag}.nc")
    if not out.exists():
        cache.mkdir(parents=True, exist_ok=True)
        scene = load_scene("wet-plate", [
            f"solid.params.material.density={density}", 'coupling.plugin="iterative"',
            f"time.dt={dt}", f'coupling.params.force_in_step="{force}"',
            f"scene.end_time={end}", f"scene.output_interval={interval}", *overrides])
        try:
            run_scene(scene, out=out)
        except FsikitError as err:          # the unstable run stops; its frames are kept
            print(f"dt = {dt:g} s, {force}: {str(err).splitlines()[0]}")
    return out


def sine_amplitudes(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """(t [s], a_n(t) [m] of shape (frames, len(MODES))) of the wetted row."""
    rest = ds.solid_position.values[0]
    wet = np.flatnonzero(np.abs(rest[:, 1] - rest[:, 1].min()) < 1e-9)
    x = rest[wet, 0] - rest[wet, 0].min()
    span = x.max()
    w = ds.solid_position.values[:, wet, 1] - rest[wet, 1]
    basis = np.sin(np.outer(MODES, np.pi * x / span))          # (modes, nodes)
    return ds.time.values, w @ basis.T * 2 / (len(x) - 1)


def one_mode_end(u: float, v: float, f0: float, f1: float, omega_dt: float,
                 linear: bool) -> tuple[float, float]:
    """(u, v) at the step's end of m u'' + K u = F(t), m = dt = 1, K = omega^2, exactly:
    F = f1 held, or the ramp f0 + (f1 - f0) t (particular solution F(t) / K)."""
    w = omega_dt
    k = w * w
    start = f0 if linear else f1
    slope = (f1 - start) / k
    a, b = u - start / k, (v - slope) / w
    c, s = np.cos(w), np.sin(w)
    return f1 / k + a * c + b * s, slope - a * w * s + b * w * c


def one_mode_radius(omega_dt: float, added: float, spring: float, linear: bool,
                    mean: bool) -> float:
    """Spectral radius of the converged coupled step of :func:`one_mode_end` with the
    fluid answer F^{n+1} = -m_a (V^{n+1} - V^n) - K_f u^{n+1}; ``added`` = m_a / m,
    ``spring`` = K_f / K. The state is (u, v, F^n, V^n); F^{n+1} is linear in itself,
    so the fixed point is one division."""
    k = omega_dt ** 2
    columns = []
    for u, v, f0, v0 in np.eye(4):
        def answer(f1):
            u1, v1 = one_mode_end(u, v, f0, f1, omega_dt, linear)
            return -added * ((u1 - u if mean else v1) - v0) - spring * k * u1
        free = answer(0.0)
        f1 = free / (1.0 - (answer(1.0) - free))
        u1, v1 = one_mode_end(u, v, f0, f1, omega_dt, linear)
        columns.append([u1, v1, f1, u1 - u if mean else v1])
    return float(np.abs(np.linalg.eigvals(np.array(columns).T)).max())


def one_mode_table() -> None:
    cases = [(18.0, 0.0), (70.0, 0.0), (1.8, 0.0), (1.8, 10.0), (10.0, 100.0)]
    for added, spring in cases:
        print(f"m_a / m = {added:g}, K_f / K = {spring:g}: spectral radius, "
              + ", ".join(SCHEMES))
        for omega_dt in (0.5, 1.0, 2.0, 3.0, 3.5, 4.0, 5.0, 7.0):
            radii = [one_mode_radius(omega_dt, added, spring, *flags)
                     for flags in SCHEMES.values()]
            print(f"  omega dt = {omega_dt:3.1f}: " + "  ".join(f"{r:7.3f}" for r in radii))


def figure(runs: dict[tuple[float, str], Path], density: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 3.3), sharey=True)
    for ax, ((dt, force), file) in zip(np.atleast_1d(axes), runs.items()):
        with xr.open_dataset(file) as ds:
            t, a = sine_amplitudes(ds)
        for j, n in enumerate(MODES):
            if n <= 2 or n >= 7:
                ax.semilogy(t, np.abs(a[:, j]) * 1e6 + 1e-3, lw=1.6 if n <= 2 else 1,
                            ls="-" if n % 2 else "--", label=f"n = {n}")
        ax.set_title(f"dt = {dt * 1e3:g} ms, force {force} (reached t = {t[-1]:.3f} s)",
                     fontsize=9)
        ax.set_xlabel("t [s]")
        ax.set_ylim(0.1, 1e3)
    np.atleast_1d(axes)[0].set_ylabel("|a_n| [um] (sine series of the wetted row)")
    np.atleast_1d(axes)[-1].legend(fontsize=6, ncol=2)
    fig.suptitle(f"wet-plate, rho_s = {density:g} kg/m^3, iterative (IQN-ILS): solid "
                 "lines odd n (volume-changing), dashed even n", fontsize=8)
    save_figure(fig, path, dpi=100)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--density", type=float, default=1000.0, help="plate [kg/m^3]")
    parser.add_argument("--dts", type=float, nargs="+", default=[1e-3, 5e-4])
    parser.add_argument("--forces", nargs="+", default=["auto"],
                        choices=["auto", "linear", "constant"], help="force_in_step")
    parser.add_argument("--end", type=float, default=0.1, help="end time [s]")
    parser.add_argument("--interval", type=float, default=0.002, help="frames [s]")
    parser.add_argument("--set", action="append", default=[], dest="overrides",
                        metavar="KEY=VALUE", help="scene override (repeatable)")
    parser.add_argument("--steps", action="store_true", help="print every frame")
    parser.add_argument("--one-mode", action="store_true",
                        help="print the one-mode analysis and stop")
    parser.add_argument("--cache", type=Path, default=Path("results/wet-plate-short-waves"))
    parser.add_argument("--figure", type=Path, default=None)
    args = parser.parse_args()
    if args.one_mode:
        one_mode_table()
        return
    runs = {(dt, force): run_file(args.cache, args.density, dt, force, args.end,
                                  args.interval, args.overrides)
            for dt in args.dts for force in args.forces}
    for (dt, force), file in runs.items():
        with xr.open_dataset(file) as ds:
            t, a = sine_amplitudes(ds)
        for k in range(len(t)) if args.steps else [len(t) - 1]:
            print(f"dt = {dt:g} s, {force}, t = {t[k]:.4f} s: a_n [um] n = 1..12: "
                  + " ".join(f"{v * 1e6:.1f}" for v in a[k]))
    if args.figure is not None:
        figure(runs, args.density, args.figure)


if __name__ == "__main__":
    main()
