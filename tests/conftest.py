"""Shared fixtures: the DESIGN §2 example system (bundled as double_integrator.toml), in a temporary file."""

from __future__ import annotations

import pytest

from regretlab.demo import bundled_system_path

EXAMPLE_TOML = bundled_system_path("double_integrator.toml").read_text()


@pytest.fixture
def example_toml(tmp_path):
    path = tmp_path / "system.toml"
    path.write_text(EXAMPLE_TOML)
    return path


@pytest.fixture
def example_system(example_toml):
    from regretlab.config import load_system

    return load_system(example_toml)
