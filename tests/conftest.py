"""Shared fixtures: the example system of docs/system-format.md (bundled as double_integrator.toml), in a temporary file.

Hypothesis runs derandomized by default, so the suite is the same on every run (CI included); set
``HYPOTHESIS_PROFILE=explore`` to draw fresh examples on each run while developing.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

settings.register_profile("deterministic", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("explore", deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))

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


@pytest.fixture(scope="session")
def demo_runs_500():
    """The six runs of ``regretlab demo`` (N = 500), computed once for every test that checks the demo."""
    from regretlab.demo import demo_runs

    return demo_runs(500)
