"""Quick versions of every experiment of Section 10: structure, determinism (bit-identical), resume."""

from __future__ import annotations

import json

import pytest

from regretlab.experiments.definitions import EXPERIMENTS, Options, run_experiment

QUICK = Options(quick=True)
RUN_FILES = {"config.json", "result.json", "records.parquet", "timing.json", "summary.json"}


def _records(root):
    """Every run's per-iteration arrays and metrics (the JSON text: exact floats)."""
    out = {}
    for d in sorted((root / "runs").iterdir()):
        doc = json.loads((d / "result.json").read_text())
        out[d.name] = json.dumps({"arrays": doc["arrays"], "extras": doc["extras"], "static": doc["static_regret"]})
    return out


@pytest.mark.parametrize("name", sorted(EXPERIMENTS))
def test_quick_experiment_structure_and_determinism(name, tmp_path):
    a = run_experiment(name, tmp_path / "a", QUICK, progress=False)
    b = run_experiment(name, tmp_path / "b", QUICK, progress=False)
    root = tmp_path / "a"
    for f in ("config.json", "table.csv", "summary.json", "figure.png", "figure.pdf"):
        assert (root / f).is_file(), f
    runs = sorted((root / "runs").iterdir())
    assert len(runs) == a["runs"] == len(EXPERIMENTS[name].specs(QUICK)) > 0
    for d in runs:
        assert RUN_FILES <= {p.name for p in d.iterdir()}, d
        summary = json.loads((d / "summary.json").read_text())
        assert summary["iterations"] >= 1 and summary["metric"] in ("angle_sum", "distance")
    assert _records(tmp_path / "a") == _records(tmp_path / "b")  # two runs, bit-identical
    assert [r["dynamic_regret"] for r in a["rows"]] == [r["dynamic_regret"] for r in b["rows"]]


def test_resume_after_interruption(tmp_path):
    root = tmp_path / "cp"
    run_experiment("cartpole", root, QUICK, progress=False)
    before = _records(root)
    victim = sorted((root / "runs").iterdir())[3]
    (victim / "summary.json").unlink()  # as if killed before the run finished
    (victim / "result.json").unlink()
    kept = sorted((root / "runs").iterdir())[0] / "summary.json"
    mtime = kept.stat().st_mtime_ns
    run_experiment("cartpole", root, QUICK, progress=False)
    assert kept.stat().st_mtime_ns == mtime  # finished runs were not redone
    assert _records(root) == before


def test_refuses_a_different_configuration_in_the_same_dir(tmp_path):
    run_experiment("force-sweep", tmp_path, Options(quick=True, algorithms=("dagger",)), progress=False)
    with pytest.raises(ValueError, match="different configuration"):
        run_experiment("force-sweep", tmp_path, Options(quick=True, algorithms=("dagger",), alpha1=0.5), progress=False)


def test_original_preset_switches_every_quirk():
    from regretlab.experiments.definitions import aor_config, make_spec

    orig = Options(original=True)
    mig = make_spec("x", "cartpole", "mig", orig, aor=True, iterations=5)
    assert mig.divide_eta_by_K and mig.aor["prior_ones"] == 10 and mig.aor["t"] == 0.01
    assert aor_config("cartpole", "dagger", orig)["prior_ones"] == 0
    assert aor_config("cartpole", "ig", orig)["every"] == 20
    assert aor_config("walker", "ig", orig)["t"] == 0.01
    assert aor_config("walker", "dagger", orig)["gate"] == [10, 0.98]
    paper = aor_config("walker", "mig", Options())
    assert paper["prior_ones"] == 0 and paper["gate"] is None and paper["t"] == 0.1 and paper["every"] == 10
    assert not make_spec("x", "walker", "mig", Options(), aor=False, iterations=5).divide_eta_by_K
    assert make_spec("x", "walker", "ig", Options(), aor=False, iterations=5).alpha1 == 1.0
