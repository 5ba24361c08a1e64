"""The compiled step with unsigned spring ends (kernels.NumbaKernels.ends) is the step
with the network's int64 ends bit for bit: only numba's index checks differ."""

import numpy as np
import pytest

from fsikit.params import parse_params
from fsikit_massspring import kernels
from fsikit_massspring.model import MassSpringSolid


class Scene:
    gravity = (0.0, -9.81)

    class meta:
        gravity_ramp_time = 0.0


@pytest.mark.parametrize("damping", [{}, {"damping": 0.3},
                                     {"damping": 0.3, "damping_model": "axial"}])
def test_unsigned_ends_change_no_bit(damping):
    table = {"lattice": {"nx": 7, "ny": 5, "spacing": 0.1}, "mass": 0.1,
             "stiffness": 80.0, "jitter": 0.02, "seed": 5, "fixed": {"select": "left"},
             **damping}
    solid = MassSpringSolid(Scene, parse_params(MassSpringSolid.Params, table,
                                                key_prefix="solid.params"))
    fast, net = solid.kernels, solid.kernels.net
    assert fast.ends.dtype == np.uint32
    rng = np.random.default_rng(2)
    x = solid.position + rng.normal(0.0, 0.01, solid.position.shape)
    v = rng.normal(0.0, 0.1, x.shape)
    f, load, g = fast.internal(x), rng.normal(0.0, 0.5, x.shape), np.array([0.0, -9.81])
    outputs = []
    for ends in (net.springs, fast.ends):
        out = [np.empty_like(x) for _ in range(3)]
        kernels._step(x, v, f, load, load, g, g, load, ends, net.k, net.rest, net.b,
                      net.mass, net.inv_mass, net.damping, 1e-3, *out)
        outputs.append(out)
    for signed, unsigned in zip(*outputs):
        np.testing.assert_array_equal(signed, unsigned)
