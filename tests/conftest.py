"""Shared fixtures and markers.

* The example system of docs/system-format.md (bundled as double_integrator.toml), in a temporary file.
* Hypothesis runs derandomized by default, so the suite is the same on every run (CI included); set
  ``HYPOTHESIS_PROFILE=explore`` to draw fresh examples on each run while developing.
* ``integration``: the end-to-end modules listed in :data:`INTEGRATION_MODULES` (examples, docs pages,
  README, CLI subprocesses, experiments, theory checks) are marked here, in one place. ``make test`` runs
  everything but ``slow``; ``make test-fast`` (the edit loop) also leaves out ``integration``.
* Every test using the session fixture ``demo_runs_500`` (the six 500-iteration demo runs) is put in one
  xdist group, so the runs are computed once, on one worker.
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

#: test modules that run whole programs (scripts, CLI processes, docs, experiments): marked ``integration``
INTEGRATION_MODULES = frozenset({
    "test_examples", "test_docs", "test_readme", "test_cli", "test_demo", "test_experiments_cli", "test_experiments_quick",
    "test_experiments_supervisors", "test_experiments_sweep", "test_theory_checks", "test_theory_report",
    "test_gym_problem",
})


@pytest.hookimpl(tryfirst=True)  # before xdist reads the groups
def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.module.__name__.rpartition(".")[2] in INTEGRATION_MODULES:
            item.add_marker(pytest.mark.integration)
        if "demo_runs_500" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group("demo"))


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
