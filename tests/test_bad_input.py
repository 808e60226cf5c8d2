"""Bad input gets a clear error (wrong shapes, non-finite values, empty Θ, θ_1 ∉ Θ, α ≤ 0 with a
singular Gram matrix, unknown/missing TOML keys, malformed TOML, overflowing rollouts)."""

from __future__ import annotations

import numpy as np
import pytest

from regretlab.algorithms import DAgger
from regretlab.config import load_system
from regretlab.errors import ConfigError, EmptySetError, InputError, NotStronglyConvexError, RunAborted
from regretlab.problems import LinearSystem
from regretlab.runner import run
from regretlab.sets import Ball, Box

from conftest import EXAMPLE_TOML


def write(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("old,new,message", [
    ("B = [[0.0], [0.1]]", "B = [[0.0], [0.1], [0.2]]", "B must be m × p"),
    ("K = [[-3.0, -2.5]]", "K = [[-3.0, -2.5, 1.0]]", "K must be p × m"),
    ("s1 = [1.0, 0.0]", "s1 = [1.0]", "s1 must have shape"),
    ("A = [[1.0, 0.1], [0.0, 1.0]]", "A = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0]]", "A must be square"),
    ("alpha = 0.1", "alpha = nan", "non-finite"),
    ("s1 = [1.0, 0.0]", "s1 = [inf, 0.0]", "non-finite"),
    ("lower = [-5.0, -5.0], upper = [-0.5, -0.5]", "lower = [-5.0, 1.0], upper = [-0.5, -0.5]", "empty box"),
    ('theta_set = { kind = "box", lower = [-5.0, -5.0], upper = [-0.5, -0.5] }',
     'theta_set = { kind = "ball", center = [0.0, 0.0], radius = 0.0 }', "radius > 0"),
    ("theta1 = [-1.0, -1.0]", "theta1 = [1.0, -1.0]", "outside Θ"),
    ("steps = 60", "steps = 0", "positive integer"),
    ("alpha = 0.1", "alpha = -0.1", "alpha must be ≥ 0"),
    ('reduction = "mean"', 'reduction = "median"', "reduction must be one of"),
    ("steps = 60", "steps = 60\nsteps_typo = 3", "unknown key"),
    ("k = [0.1]\n", "k = [0.1]\ngain = 2\n", "valid keys"),
    ("steps = 60\n", "", "missing key"),
    ('theta_set = { kind = "box", lower = [-5.0, -5.0], upper = [-0.5, -0.5] }',
     'theta_set = { kind = "simplex" }', "theta_set.kind must be one of"),
    ('theta_set = { kind = "box", lower = [-5.0, -5.0], upper = [-0.5, -0.5] }',
     'theta_set = { kind = "box", lower = [-5.0], upper = [-0.5] }', "dimension"),
    ("[learner]", "[learner]\n[extra]", "unknown table"),
    ("A = [[1.0, 0.1], [0.0, 1.0]]", "A = [[1.0, 0.1], [0.0, 1.0]", "not valid TOML"),
    ("A = [[1.0, 0.1], [0.0, 1.0]]", 'A = "identity"', "numeric"),
])
def test_malformed_system_files(tmp_path, old, new, message):
    assert old in EXAMPLE_TOML
    with pytest.raises(ConfigError, match=message):
        load_system(write(tmp_path, EXAMPLE_TOML.replace(old, new)))


def test_missing_table_and_missing_file(tmp_path):
    text = EXAMPLE_TOML.split("[supervisor]")[0]
    with pytest.raises(ConfigError, match=r"missing table \[supervisor\]"):
        load_system(write(tmp_path, text))
    with pytest.raises(ConfigError, match="cannot read"):
        load_system(tmp_path / "nope.toml")


def test_empty_sets():
    with pytest.raises(EmptySetError):
        Box([0.0, 1.0], [1.0, 0.0])
    with pytest.raises(EmptySetError):
        Ball([0.0], -1.0)
    with pytest.raises(InputError):
        Box([0.0], [1.0, 2.0])


def test_zero_alpha_with_singular_gram_is_not_strongly_convex():
    # s1 = 0: every visited state is 0, the Gram matrix is 0, and α = 0 leaves f flat
    sys = LinearSystem([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], [[-1.0, -1.0]], [0.0, 0.0], 10, alpha=0.0)
    with pytest.raises(RunAborted) as info:
        run(sys, DAgger(), 3)
    assert isinstance(info.value.__cause__, NotStronglyConvexError)
    assert "alpha > 0" in str(info.value)


def test_wrong_theta_shape_in_api(example_system):
    with pytest.raises(InputError, match="length"):
        example_system.loss_at(np.zeros(3))
    with pytest.raises(InputError, match="outside"):
        run(example_system, DAgger(), 3, theta1=[0.0, 0.0])
    with pytest.raises(InputError, match="iterations"):
        run(example_system, DAgger(), 0)


def test_statespace_must_be_discrete():
    import control

    with pytest.raises(InputError, match="discrete"):
        LinearSystem.from_statespace(control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]]), [[-1.0]], [1.0], 10)
