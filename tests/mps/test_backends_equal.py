"""The whole MPS step is the same with the numba kernels as with the NumPy reference
(``fluid.params.kernels``, fsikit_mps.backends), over every option the solver has
(issue 15): sources, gradients and their references, surface conditions, the
compressibility term, collision, shifting, the confined model with inflow and outflow,
periodic images with no-slip walls, a wall_circle body and its force, and solid boundary
particles (surface and density-only backing) with the force they return; a table of
single options plus combinations drawn by hypothesis. Both run the direct PPE solver,
so the paths differ only by the summation order of the pair sums: positions and
pressures agree to round-off amplified over the steps (rtol 1e-7 of the field's scale),
the particle counts (free surface, retired) exactly."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.params import parse_params
from fsikit.scene import load_scene, scene_from_table
from fsikit_mps.solver import MPSSolver

L0 = 0.01
STEPS = 25

COLUMN = [{"type": "tank", "lower": [0.0, 0.0], "upper": [0.2, 0.16]},
          {"type": "fluid_block", "lower": [0.0, 0.0], "upper": [0.08, 0.12]}]

FREE_SURFACE_OPTIONS = [
    {},
    {"source": "standard"},
    {"gradient": "mps"},
    {"gradient": "cmps"},
    {"gradient": "corrected-cmps"},
    {"gradient_reference": "self", "gradient": "mps"},
    {"surface_pressure": "particle"},
    {"surface_gradient": "mirror", "gradient": "mps"},
    {"collision": False},
    {"collision_distance": 0.95, "restitution": 0.5},
    {"shifting": 0.02},
    {"clamp_negative_pressure": False},
    {"background_pressure": 1.0e5},
    {"preset": "koshizuka-oka-1996"},
    {"compressibility": 1.0e-6},
    {"surface_source": "none"},
    {"gradient": "corrected", "gradient_reference": "self"},
    {"gradient": "cmps", "surface_gradient": "mirror"},
    {"surface_pressure": "particle", "gradient": "cmps", "surface_gradient": "mirror"},
    {"collision_passes": 1},
    {"retire_escaped": False},
    {"source_divergence": "density-rate"},
    {"source": "standard", "compressibility": 1.0e-6, "shifting": 0.05,
     "gradient": "corrected-cmps"},
]
# counts that must agree exactly; the body force to round-off
COUNTS = ("fluid_particles", "free_surface_particles", "fluid_retired")


def column_solver(kernels: str, options: dict) -> MPSSolver:
    table = {"scene": {"end_time": 1.0}, "time": {"dt": 1e-3},
             "fluid": {"plugin": "mps", "spacing": L0, "gravity": [0.0, -9.81],
                       "params": {"kernels": kernels, "linear_solver": "direct",
                                  **options}},
             "geometry": COLUMN}
    scene = scene_from_table(table)
    return MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))


def scene_solver(name: str, kernels: str) -> MPSSolver:
    scene = load_scene(name, overrides=[f'fluid.params.kernels="{kernels}"',
                                        'fluid.params.linear_solver="direct"'])
    return MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))


def body_in_channel_solver(kernels: str, **options) -> MPSSolver:
    """A confined channel 0.3 m x 0.12 m, inflow at 0.1 m/s, outflow, and a wall_circle
    body of radius 25 mm in it (cylinder-2d1's geometry, small)."""
    flow = [0.1, 0.0]
    table = {"scene": {"end_time": 1.0}, "time": {"dt": 1e-3},
             "fluid": {"plugin": "mps", "spacing": L0, "density": 1000.0,
                       "kinematic_viscosity": 1.0e-3, "gravity": [0.0, 0.0],
                       "params": {"kernels": kernels, "linear_solver": "direct",
                                  "free_surface": "none", "background_pressure": 1.0e5,
                                  **options}},
             "geometry": [
                 {"type": "inflow", "lower": [-0.04, 0.0], "upper": [0.0, 0.12],
                  "velocity": flow},
                 {"type": "fluid_block", "lower": [0.0, 0.0], "upper": [0.3, 0.12],
                  "velocity": flow},
                 {"type": "outflow", "lower": [0.24, 0.0], "upper": [0.3, 0.12]},
                 {"type": "wall_line", "start": [-0.1, 0.0], "end": [0.36, 0.0],
                  "side": "right"},
                 {"type": "wall_line", "start": [-0.1, 0.12], "end": [0.36, 0.12],
                  "side": "left"},
                 {"type": "wall_circle", "center": [0.1, 0.06], "radius": 0.025}]}
    scene = scene_from_table(table)
    return MPSSolver(scene, parse_params(MPSSolver.Params, scene.fluid.params))


def assert_same_steps(make, steps: int = STEPS, dt: float = 1e-3, solid=None,
                      pressure_scale: float | None = None) -> None:
    """Run ``steps`` steps of ``dt`` [s] with each backend and compare the end states;
    positions to 1e-7 spacings, velocities and pressures to 1e-7 of their largest value
    (or of ``pressure_scale`` [Pa] where the pressure is zero but for round-off)."""
    ends = []
    for kernels in ("numpy", "numba"):
        fluid = make(kernels)
        for k in range(steps):
            if solid is not None:
                fluid.set_solid_boundary(*solid(k * dt))
            fluid.step(k * dt, dt)
        state = fluid.state()
        force = fluid.solid_boundary_force() if solid is not None else np.zeros((0, 2))
        ends.append((state, force, fluid.diagnostics()))
    (a, fa, da), (b, fb, db) = ends
    assert da.keys() == db.keys()
    for name in COUNTS:
        assert db[name].value == da[name].value, name
    if "body_force_x" in da:
        body = [np.array([d["body_force_x"].value, d["body_force_y"].value])
                for d in (da, db)]
        assert np.abs(body[0]).max() > 0.0                # the flow pushes the body
        np.testing.assert_allclose(body[1], body[0], rtol=0,
                                   atol=1e-7 * np.abs(body[0]).max())
    np.testing.assert_array_equal(a.id, b.id)
    np.testing.assert_array_equal(a.kind, b.kind)
    live = np.isfinite(a.position[:, 0])
    np.testing.assert_array_equal(live, np.isfinite(b.position[:, 0]))
    for name, scale in (("position", fluid.l0), ("velocity", None),
                        ("pressure", pressure_scale)):
        got, want = getattr(b, name)[live], getattr(a, name)[live]
        scale = scale if scale is not None else max(np.abs(want).max(), 1e-12)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-7 * scale, err_msg=name)
    if solid is not None:
        assert np.abs(fa).max() > 0.0                     # the paddle pushes the fluid
        np.testing.assert_allclose(fb, fa, rtol=0, atol=1e-7 * np.abs(fa).max())


@pytest.mark.parametrize("options", FREE_SURFACE_OPTIONS,
                         ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "defaults")
def test_free_surface_column_steps_equal(options):
    assert_same_steps(lambda kernels: column_solver(kernels, options))


# combinations of the options that change what the kernels sum (the rejected pairs,
# cmps with phi'_i = phi_i and the mirror with a corrected gradient, left out)
COMBINATIONS = st.fixed_dictionaries({
    "source": st.sampled_from(["standard", "mixed"]),
    "gradient": st.sampled_from(["mps", "cmps", "corrected", "corrected-cmps"]),
    "gradient_reference": st.sampled_from(["min", "self"]),
    "surface_pressure": st.sampled_from(["particle", "extrapolated"]),
    "surface_gradient": st.sampled_from(["truncated", "mirror"]),
    "clamp_negative_pressure": st.booleans(),
    "collision": st.booleans(),
    "shifting": st.sampled_from([0.0, 0.05]),
    "compressibility": st.sampled_from([0.0, 1.0e-6]),
}).filter(lambda o: not (o["gradient"] in ("cmps", "corrected-cmps")
                         and o["gradient_reference"] == "self")
          and not (o["gradient"].startswith("corrected")
                   and o["surface_gradient"] == "mirror"))


@settings(max_examples=8, deadline=None)
@given(options=COMBINATIONS)
def test_combined_options_steps_equal(options):
    assert_same_steps(lambda kernels: column_solver(kernels, options), steps=15)


def test_confined_channel_with_inflow_and_outflow_steps_equal():
    assert_same_steps(lambda kernels: scene_solver("channel-flow", kernels), steps=15)


def test_periodic_channel_with_no_slip_walls_steps_equal():
    """poiseuille-transient: periodic images, the walls' share of the viscous term and
    the slip-free divergence (free_surface = "none"). The body force F = 2e-4 m/s^2
    drives the flow along the period, so the pressure is zero but for round-off
    (4e-10 Pa); its scale is the hydrostatic rho F H = 2e-4 Pa over the gap H = 1 mm."""
    assert_same_steps(lambda kernels: scene_solver("poiseuille-transient", kernels),
                      steps=10, dt=5e-4, pressure_scale=1000.0 * 2.0e-4 * 1.0e-3)


@pytest.mark.parametrize("divergence", ["mps", "density-rate"])
def test_wall_circle_body_in_a_channel_steps_equal(divergence):
    """The force of the flow on a wall_circle body (viscous reactions on its wall and
    dummy particles, pressure on its wall ring) is the same too, with either form of
    the source's divergence (with the walls' slip removed)."""
    assert_same_steps(lambda kernels: body_in_channel_solver(
        kernels, source_divergence=divergence), steps=15)


@pytest.mark.parametrize("backing", [False, True], ids=["surface", "with-backing"])
@pytest.mark.parametrize("collision", [False, True])
def test_moving_solid_boundary_particles_steps_equal(collision, backing):
    """A row of boundary particles moving into the column (a paddle at x = 0.085 m):
    the fluid's response and the force it returns to the solid (with the collision
    model: its impulse on the paddle's particles too; ``backing``: every third particle
    density-only, SOLID_DUMMY)."""
    y = np.arange(0.5, 12.5) * L0
    rest = np.column_stack([np.full_like(y, 0.085), y])
    density_only = (np.arange(len(y)) % 3 == 0) if backing else None

    def paddle(t):
        velocity = np.tile([-0.05, 0.0], (len(y), 1))
        position = rest + t * velocity
        area = np.tile([-L0, 0.0], (len(y), 1))           # faces the fluid at its left
        return position, velocity, density_only, position - [0.5 * L0, 0.0], area

    def make(kernels):
        return column_solver(kernels, {"collision": collision, "collision_distance": 0.95})

    assert_same_steps(make, solid=paddle)
