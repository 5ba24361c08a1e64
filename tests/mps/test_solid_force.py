"""The pressure on a solid's face (fsikit_mps.solid_force): the numba twin equals the
NumPy reference, a linear pressure is carried to the face exactly, only the fluid in front
of a face is sampled, and the wetted faces are the ones that get a pressure."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.testing.strategies import jittered_sets
from fsikit_mps import kernels_face
from fsikit.particles import build_pairs
from fsikit_mps.solid_force import face_pressure, wetted_faces

L0 = 0.01
RE = 2.1 * L0
SETTINGS = settings(max_examples=40, deadline=None)


def sample(x, seed, linear=None):
    rng = np.random.default_rng(seed)
    kind = rng.choice(3, size=len(x), p=[0.7, 0.1, 0.2])      # fluid, wall, solid
    fluid, has_face = kind == 0, kind == 2
    face = x + rng.uniform(-0.7, 0.7, x.shape) * L0
    angle = rng.uniform(0, 2 * np.pi, len(x))
    area = np.where(has_face[:, None], np.column_stack([np.cos(angle), np.sin(angle)])
                    * rng.uniform(0.5, 1.5, (len(x), 1)) * L0, 0.0)
    if linear is None:
        pressure = rng.normal(1e3, 5e2, len(x))
        accel = rng.normal(0, 5, x.shape)
    else:
        p0, grad = linear
        pressure = p0 + x @ grad
        accel = np.tile(-grad / 1000.0, (len(x), 1))     # a = -grad P / rho
    pairs = build_pairs(x, 3.4 * L0)
    return pairs, pressure, accel, fluid, face, area


@SETTINGS
@given(jittered_sets(half_width=5, jitter=0.45, spacing=L0), st.integers(0, 2**32 - 1))
def test_numba_face_pressure_equals_numpy_reference(x, seed):
    pairs, pressure, accel, fluid, face, area = sample(x, seed)
    args = (x, pressure, accel, fluid, face, area, RE, 1000.0)
    want = face_pressure(pairs.a, pairs.b, *args)
    np.testing.assert_allclose(kernels_face.face_pressure(pairs.start, pairs.b, *args),
                               want, rtol=1e-12, atol=1e-9)
    assert np.all(want[~area.any(axis=1)] == 0.0)


@SETTINGS
@given(jittered_sets(half_width=5, jitter=0.45, spacing=L0), st.integers(0, 2**32 - 1),
       st.floats(-1e4, 1e4), st.floats(-1e4, 1e4), st.floats(-1e4, 1e4))
def test_a_linear_pressure_is_carried_to_the_face_exactly(x, seed, p0, gx, gy):
    grad = np.array([gx, gy])
    pairs, pressure, accel, fluid, face, area = sample(x, seed, (p0, grad))
    got = face_pressure(pairs.a, pairs.b, x, pressure, accel, fluid, face, area, RE,
                        1000.0)
    near = got != 0.0
    scale = 1.0 + abs(p0) + np.abs(grad).sum() * np.abs(x).max()
    np.testing.assert_allclose(got[near], (p0 + face @ grad)[near], rtol=0,
                               atol=1e-9 * scale)


@SETTINGS
@given(jittered_sets(half_width=5, jitter=0.45, spacing=L0), st.integers(0, 2**32 - 1))
def test_the_wetted_faces_are_those_that_sample_a_pressure(x, seed):
    pairs, _, accel, fluid, face, area = sample(x, seed)
    pressure = np.full(len(x), 1e3)                    # > 0 everywhere, no gradient
    got = face_pressure(pairs.a, pairs.b, x, pressure, 0.0 * accel, fluid, face, area,
                        RE, 1000.0)
    wet = wetted_faces(pairs.a, pairs.b, x, fluid, face, area, RE)
    np.testing.assert_array_equal(wet, got > 0.0)


def test_a_face_does_not_sample_the_fluid_behind_it():
    """A thin plate's two faces: water below the plate, none above. The upper (dry)
    face gets no pressure and is not wetted although the water is within re of it."""
    xs = np.arange(-5, 6) * L0
    water = np.array([(xi, -k * L0) for xi in xs for k in range(1, 4)])
    plate = np.array([(0.0, 0.0), (0.0, 0.5 * L0)])   # lower and upper face's particle
    x = np.vstack([water, plate])
    fluid = np.r_[np.ones(len(water), bool), False, False]
    face = x.copy()
    face[-2:] = [(0.0, -0.25 * L0), (0.0, 0.75 * L0)]
    area = np.zeros_like(x)
    area[-2:] = [(0.0, -L0), (0.0, L0)]                 # pointing into the water / air
    pairs = build_pairs(x, 3.4 * L0)
    pressure = np.where(fluid, 1e3, 0.0)
    got = face_pressure(pairs.a, pairs.b, x, pressure, np.zeros_like(x), fluid, face,
                        area, RE, 1000.0)
    wet = wetted_faces(pairs.a, pairs.b, x, fluid, face, area, RE)
    assert got[-2] == pytest.approx(1e3) and wet[-2]
    assert got[-1] == 0.0 and not wet[-1]
    numba_got = kernels_face.face_pressure(pairs.start, pairs.b, x, pressure, np.zeros_like(x),
                                           fluid, face, area, RE, 1000.0)
    np.testing.assert_array_equal(numba_got, got)
