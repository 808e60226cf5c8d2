"""Θ (Section 3): projections, membership and diameters against their definitions, vertices, the TOML form.

Written after mutation testing (`make mutants`) found these behaviours untested: each assertion here
fails for a mutant that survived the rest of the suite.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from regretlab.errors import ConfigError
from regretlab.sets import Ball, Box, Free, theta_set_from_dict


@pytest.mark.parametrize("theta_set", [Box([-1.0, 0.0, 2.0], [1.0, 0.5, 3.0]), Ball([0.5, -1.0], 0.25), Free(3)],
                         ids=["box", "ball", "free"])
def test_the_toml_form_round_trips(theta_set):
    """to_dict is the system file's ``theta_set`` table (docs/system-format.md): read back, the same set."""
    spec = theta_set.to_dict()
    assert set(spec) == {"box": {"kind", "lower", "upper"}, "ball": {"kind", "center", "radius"},
                         "free": {"kind"}}[spec["kind"]]
    assert theta_set_from_dict(spec, theta_set.dim) == theta_set


def test_the_toml_form_refuses_unknown_kinds_keys_and_dimensions():
    with pytest.raises(ConfigError, match="kind must be one of"):
        theta_set_from_dict({"kind": "simplex"}, 2)
    with pytest.raises(ConfigError, match="unknown keys"):
        theta_set_from_dict({"kind": "free", "radius": 1.0}, 2)
    with pytest.raises(ConfigError, match="missing keys"):
        theta_set_from_dict({"kind": "ball", "center": [0.0, 0.0]}, 2)
    with pytest.raises(ConfigError, match="dimension 3"):
        theta_set_from_dict({"kind": "ball", "center": [0.0, 0.0, 0.0], "radius": 1.0}, 2)
    assert theta_set_from_dict({"kind": "free"}, 4) == Free(4)


def test_box_vertices_are_every_corner():
    box = Box([-1.0, 0.0, 2.0], [1.0, 0.5, 3.0])
    corners = {tuple(v) for v in itertools.product(*zip(box.lower, box.upper))}
    V = box.vertices()
    assert V.shape == (8, 3) and {tuple(v) for v in V} == corners


def test_ball_projection_and_membership_on_and_off_the_sphere():
    ball = Ball([1.0, -2.0], 0.5)
    on = np.array([1.3, -2.4])  # ‖on − c‖ = 0.5: on the sphere, its own projection
    np.testing.assert_array_equal(ball.project(on), on)
    assert ball.contains(on) and not ball.contains([1.0, -2.6])
    far = np.array([4.0, 2.0])  # c + 5·(0.6, 0.8)
    np.testing.assert_allclose(ball.project(far), [1.3, -1.6], rtol=0, atol=1e-15)
    assert ball.diameter == 1.0
    assert Box([0.0, 0.0], [3.0, 4.0]).diameter == 5.0 and Free(2).diameter == float("inf")


def test_a_set_cannot_be_changed_after_it_is_made():
    """Sets are values (==, hash): their arrays are read-only, so a set in a dict key or a result stays put."""
    box, ball = Box([0.0, 0.0], [1.0, 1.0]), Ball([0.0, 0.0], 1.0)
    for array in (box.lower, box.upper, ball.center):
        with pytest.raises(ValueError):
            array[0] = 5.0
    assert len({box, Box([0.0, 0.0], [1.0, 1.0]), Box([0.0, 0.0], [1.0, 2.0])}) == 2
