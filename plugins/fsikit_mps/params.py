"""The options of the ``mps`` fluid solver (``[fluid.params]`` in a scene).

Physical constants (spacing, density, viscosity, gravity) come from the scene's
``[fluid]`` table; everything here is a numerical choice with its source.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

from fsikit.params import non_negative, open_unit_interval, param, positive, unit_interval


@dataclass(frozen=True)
class MPSParams:
    """Numerical options of the MPS solver, each with its unit and source."""

    #: ``preset`` tables: the keys a preset sets; explicit ``fluid.params`` keys win.
    #: "koshizuka-oka-1996": the original MPS of Koshizuka and Oka (1996), Nucl. Sci.
    #: Eng. 123: standard number-density source at full strength, eq. 6 gradient with
    #: the neighbours' minimum, P = 0 on the surface particles (n* < 0.97 n0), radii
    #: 2.1 l0 (number density, gradient) and 4.0 l0 (Laplacian), no negative-pressure
    #: clamp, no shifting, no compressibility term (docs/mps.md, "Presets").
    PRESETS: ClassVar[dict[str, dict]] = {
        "koshizuka-oka-1996": {
            "source": "standard", "source_relaxation": 1.0, "gradient": "mps",
            "gradient_reference": "min", "surface_pressure": "particle",
            "surface_gradient": "truncated", "beta": 0.97, "re_number_density": 2.1,
            "re_laplacian": 4.0, "clamp_negative_pressure": False, "compressibility": 0.0,
            "shifting": 0.0},
    }

    preset: Literal["none", "koshizuka-oka-1996"] = param(
        "none", doc="a named set of defaults: 'koshizuka-oka-1996' the original MPS "
                    "(standard source, eq. 6 gradient, P = 0 on surface particles, radii "
                    "2.1 and 4.0 l0; MPSParams.PRESETS lists its keys); keys given in "
                    "fluid.params override it")
    re_number_density: float = param(
        2.1, unit="l0", check=positive,
        doc="radius of number density and gradient, in spacings (Koshizuka and Oka 1996)")
    re_laplacian: float = param(
        3.1, unit="l0", check=positive,
        doc="radius of the Laplacian (viscosity and PPE), in spacings (4.0 is common)")
    gradient_reference: Literal["min", "self"] = param(
        "min", doc="phi'_i of eq. 6: the neighbours' minimum (repulsive, paper 2.2) or "
                   "phi_i itself")
    gradient: Literal["mps", "cmps", "corrected", "corrected-cmps"] = param(
        "corrected",
        doc="pressure gradient: 'mps' eq. 6; 'cmps' the momentum-conserving "
            "(P_i + P_j) - (P'_i + P'_j) of Khayyer and Gotoh 2008; 'corrected' eq. 6 "
            "times the corrective matrix C_i (first-order consistent, Randles and "
            "Libersky 1996, Khayyer and Gotoh 2011); 'corrected-cmps' both. "
            "'corrected' gives the hydrostatic profile rho g's slope, 'mps' a slope "
            "about 3 % too steep (docs/mps.md, 'Gradient variants', 'Time average "
            "over steps')")
    correction_floor: float = param(
        0.35, check=positive,
        doc="C_i = I (plain eq. 6) where the smaller eigenvalue of C_i^-1 is below this "
            "(1 on a full lattice, 0.5 on a half plane, 0.352 at a quarter-plane corner: "
            "the free-surface row is corrected, the corner of a block only while "
            "undisturbed, spray and one-sided surge-front particles not). With 0.2 the "
            "dam break threw front particles out of the domain at Courant 0.1-0.15 and "
            "0.3; with 0.35 it finishes at 0.1-0.3 at l0 = 7.3 mm (at 5.2 mm one spray "
            "particle still escapes at 0.1; docs/mps.md)")
    clamp_negative_pressure: bool = param(
        True, doc="use max(P, 0) in the pressure gradient only (the PPE keeps P); "
                  "avoids tensile attraction (common MPS practice); with "
                  "background_pressure > 0 only near free surfaces")
    background_pressure: float = param(
        0.0, unit="Pa", check=non_negative,
        doc="ambient pressure P_b at free surfaces and outflows: where the clamp is "
            "on, particles within re of a free surface use max(P, 0), all others "
            "max(P, -P_b) (absolute pressure P + P_b >= 0), so suction in a confined "
            "or continuous flow is kept. 0 = max(P, 0) everywhere (free-surface "
            "scenes); confined scenes set 1.0e5 (about 1 atm; any value above the "
            "flow's suction acts the same). fsikit_mps.pressure_floor, docs/mps.md")
    free_surface: Literal["detect", "none"] = param(
        "detect",
        doc="'detect': particles with n* < beta n0 are free-surface particles at P = 0 "
            "(eq. 4); 'none': a fluid with no free surface (closed tube, channel with "
            "open boundaries, periodic channel): no particle is released to P = 0, "
            "outflow-buffer particles hold the ambient P = 0, and a domain without "
            "them gets a mean-free source and one pinned particle "
            "(fsikit_mps.confined, docs/mps.md 'Confined and open flows')")
    beta: float = param(0.97, check=open_unit_interval,
                        doc="free surface where n* < beta n0 (Koshizuka and Oka 1996)")
    surface_pressure: Literal["particle", "extrapolated"] = param(
        "extrapolated",
        doc="where the free surface has P = 0: on the surface particles (Dirichlet, "
            "Koshizuka and Oka 1996; the column's pressure is then rho g l0/2 low) or "
            "half a spacing outside them (a Robin row after Tsuruta et al. 2015; "
            "fsikit_mps.surface). With gradient = 'corrected' the hydrostatic errors "
            "drop from 2.6 % to 0.1-0.3 % (docs/mps.md, 'Time average over steps')")
    surface_source: Literal["none", "compressive"] = param(
        "compressive",
        doc="source of the free-surface rows with surface_pressure = 'extrapolated': "
            "'none' (no incompressibility on the surface), or 'compressive' (their own "
            "source where it is positive: the surface may open but is not compressed, "
            "and a dry wall particle stays impermeable to fluid running into it; "
            "without it the surge front at 5.2 mm was pushed into the far wall's "
            "surface rows and thrown back at 18 m/s; "
            "fsikit_mps.surface.extrapolated_rows, docs/mps.md 'Violent flow')")
    surface_gradient: Literal["truncated", "mirror"] = param(
        "truncated", doc="pressure gradient of free-surface particles: over the real "
                         "neighbours only (eq. 6) or also over their mirror images in "
                         "the surface plane with pressure -P_j (fsikit_mps.surface); "
                         "for gradient 'mps' or 'cmps' (the corrected ones are exact "
                         "there already)")
    boundary_gravity: Literal["neumann", "divergence"] = param(
        "neumann",
        doc="how gravity reaches the PPE at walls and bodies with the mixed source: "
            "'neumann' the wall's hydrostatic condition dP/dn = rho g.n (density-only "
            "particles take P_i + rho g.(r_d - r_i) in the Laplacian, gravity's share of "
            "the divergence against boundary particles removed), under which a fluid at "
            "rest next to a wall or a submerged body is an exact discrete solution; "
            "'divergence' gravity only through the divergence of u* against the boundary "
            "(the first fluid row then closes in on a floor, and hangs away from a "
            "body's bottom face, by about 0.08 l0; fsikit_mps.wall_gravity)")
    source: Literal["standard", "mixed"] = param(
        "mixed", doc="PPE source: 'standard' (n*-n0)/n0 or 'mixed' (Tanaka and Masunaga "
                     "2010); see fsikit_mps.sources")
    source_relaxation: float = param(
        0.2, check=unit_interval,
        doc="factor gamma on the standard source: 0.2 as in Koshizuka's MPS sample code "
            "(1 = the full correction of Koshizuka and Oka 1996, which diverges in the "
            "hydrostatic column at H/l0 = 20 and 40; docs/mps.md)")
    source_divergence: Literal["mps", "density-rate"] = param(
        "mps",
        doc="velocity divergence of the mixed source: 'mps' d/n0 sum_j w (u_ij.r_ij)/r^2 "
            "(Tanaka and Masunaga 2010) or 'density-rate' the same sum with w replaced by "
            "-r w'(r) = re/r (normalised on the lattice), which is -dn_i/dt over n0's "
            "pairs: a velocity it zeroes leaves the number density unchanged, where "
            "the MPS form leaves a drift the density term must undo with a pressure "
            "of order rho eps / dt (fsikit_mps.kernels_density_rate; docs/mps.md, "
            "'The cylinder in a channel')")
    mixed_density_weight: float = param(
        0.01, check=unit_interval,
        doc="gamma of the mixed source's density term (Tanaka and Masunaga 2010: 0.01-0.05)")
    compressibility: float = param(
        0.0, unit="1/Pa", check=non_negative,
        doc="alpha of the diagonal term alpha rho / dt^2 (Ikeda et al. 2001); 0 = off")
    linear_solver: Literal["direct", "cg", "amg"] = param(
        "amg", doc="PPE solver: sparse LU, preconditioned CG, or CG with pyamg smoothed "
                   "aggregation")
    preconditioner: Literal["jacobi", "ilu"] = param(
        "jacobi", doc="preconditioner of linear_solver = 'cg'")
    tolerance: float = param(1e-8, check=positive,
                             doc="relative residual of the iterative PPE solvers")
    max_iterations: int = param(2000, check=positive, doc="iteration cap of CG")
    warm_start: bool = param(True, doc="start CG from the last step's pressure")
    collision: bool = param(
        True, doc="collision model for close pairs (Lee et al. 2011): free-surface "
                  "particles carry no incompressibility (P = 0 or no source), so nothing "
                  "else keeps two of them apart; without it a spray pair closes to 0.4 "
                  "l0 and, once inside the fluid, gets a pressure impulse that throws it "
                  "out (docs/mps.md, 'Violent flow')")
    collision_distance: float = param(
        0.8, unit="l0", check=positive,
        doc="pairs closer than this (in spacings) that approach are collided; 0.8 as in "
            "every bundled scene since the first round (0.5, the sample code's value, "
            "let MPS-Basic's dam break blow up at 0.35 s; docs/mps.md)")
    collision_passes: int = param(
        4, check=positive,
        doc="passes of the collision model per step, each on the velocities the last "
            "left (fsikit_mps.collision.collide_passes); 1 is the single simultaneous "
            "pass, which leaves a chain (wall, stopped front particle, the one behind "
            "it) approaching: at 7.3 mm, C = 0.3 that pair got 100 kPa next step and "
            "its front particle went through the wall (docs/mps.md, 'Violent flow', "
            "mechanism 3); stops early when nothing approaches")
    restitution: float = param(0.2, check=(lambda v: 0 <= v <= 1, "in [0, 1]"),
                               doc="restitution coefficient of the collision model")
    shifting: float = param(
        0.0, check=non_negative,
        doc="coefficient A of Fickian particle shifting, dr = -A l0^2 grad C (Lind et "
            "al. 2012), not on or next to the free surface; positions only, "
            "velocities unchanged; 0 = off (fsikit_mps.shifting)")
    retire_escaped: bool = param(
        True, doc="retire fluid particles that leave the domain, or that have no "
                  "neighbour within re for longer than spray_time, as the outflow "
                  "retires particles (counted in fluid_retired; fsikit_mps.escape)")
    spray_time: float | None = param(
        None, unit="s", check=positive,
        doc="how long an isolated particle (no neighbour within re) may fly before it "
            "is retired; default 2 sqrt(2 H / |g|), H the domain height: the flight "
            "of a droplet thrown to the top of the domain and back")
    courant: float = param(0.2, check=positive,
                           doc="Courant number used when the scene gives time.dt "
                               "(time.courant overrides it)")
    gravity_number: float = param(
        0.045, check=positive,
        doc="gravity limit dt <= gravity_number sqrt(l0 / |g|) (the fall from rest in "
            "one step is gravity_number^2 l0 / 2): 1.44 ms at l0 = 1 cm, 1.02 ms at "
            "5 mm. The hydrostatic column diverges at 0.089 (2 ms, l0 = 5 mm) and "
            "settles within the targets at 0.044 (docs/mps.md, 'Hydrostatic stability: "
            "root cause'); Koshizuka's sample code runs at 0.02")
    viscous_number: float = param(0.2, check=positive,
                                  doc="viscous limit dt <= viscous_number l0^2 / nu")
    neighbour_skin: float = param(
        0.3, unit="l0", check=non_negative,
        doc="extra search radius; the pair list is reused while particles move less "
            "than half of it")
    # -- performance options (issue 8); the defaults are the fast paths ---------------
    amg_rebuild_every: int = param(
        20, unit="steps", check=non_negative,
        doc="linear_solver 'amg': reuse the multigrid hierarchy as CG preconditioner for "
            "up to this many steps (fsikit_mps.ppe_amg); 0 = rebuild every step")
    kernels: Literal["numba", "numpy"] = param(
        "numba", doc="pair kernels: fused numba passes with a cell-list neighbour search "
                     "(fsikit_mps.backend_numba) or the NumPy reference operators "
                     "(fsikit_mps.backend_numpy), under one step (fsikit_mps.backends)")
