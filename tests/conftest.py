"""Shared fixtures: the DESIGN §2 example system, written to a TOML file."""

from __future__ import annotations

import textwrap

import pytest

EXAMPLE_TOML = textwrap.dedent("""\
    [system]
    A = [[1.0, 0.1], [0.0, 1.0]]
    B = [[0.0], [0.1]]
    s1 = [1.0, 0.0]
    steps = 60

    [supervisor]
    K = [[-3.0, -2.5]]
    k = [0.1]

    [learner]
    alpha = 0.1
    reduction = "mean"
    theta1 = [-1.0, -1.0]
    theta_set = { kind = "box", lower = [-5.0, -5.0], upper = [-0.5, -0.5] }
    """)


@pytest.fixture
def example_toml(tmp_path):
    path = tmp_path / "system.toml"
    path.write_text(EXAMPLE_TOML)
    return path


@pytest.fixture
def example_system(example_toml):
    from regretlab.config import load_system

    return load_system(example_toml)
