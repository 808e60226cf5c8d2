"""The command line: the ``run --json`` contract of docs/cli-json.md, tables, files, errors, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from regretlab.cli import main

RUN_KEYS = {"algorithm", "iterations", "dynamic_regret", "static_regret", "path_variation", "squared_path_variation"}
ITERATION_KEYS = {"n", "theta", "theta_star", "loss", "loss_star", "regret", "alpha", "lambda_hat", "beta_hat"}


def run_json(capsys, *argv):
    assert main(list(argv) + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("algorithm", ["dagger", "ig", "mig"])
def test_run_json_contract(capsys, example_toml, algorithm):
    doc = run_json(capsys, "run", str(example_toml), "--algorithm", algorithm, "--iterations", "7", "--eta", "0.2", "--K", "3")
    assert set(doc) == RUN_KEYS
    assert doc["algorithm"] == algorithm
    assert [it["n"] for it in doc["iterations"]] == list(range(1, 8))
    for it in doc["iterations"]:
        assert set(it) == ITERATION_KEYS
        assert len(it["theta"]) == 2 and len(it["theta_star"]) == 2
        assert it["regret"] == pytest.approx(it["loss"] - it["loss_star"], abs=1e-12)
        assert it["alpha"] == 0.1
    assert doc["iterations"][0]["lambda_hat"] is None
    assert doc["dynamic_regret"] == pytest.approx(sum(it["regret"] for it in doc["iterations"]))
    stars = np.array([it["theta_star"] for it in doc["iterations"]])
    assert doc["path_variation"] == pytest.approx(np.linalg.norm(np.diff(stars, axis=0), axis=1).sum())


def test_run_matches_api_and_is_bit_identical(capsys, example_toml, example_system):
    from regretlab.algorithms import AOR, ImitationGradient
    from regretlab.runner import run

    argv = ["run", str(example_toml), "-a", "ig", "--eta", "0.3", "-n", "25", "--aor", "--aor-t", "0.2"]
    first, second = run_json(capsys, *argv), run_json(capsys, *argv)
    assert first == second
    api = run(example_system, ImitationGradient(0.3), 25, aor=AOR(t=0.2)).to_contract()
    assert json.loads(json.dumps(api)) == first


def test_run_table_plot_and_out(capsys, tmp_path, example_toml):
    from regretlab.results import RunResult

    out, plot = tmp_path / "out", tmp_path / "fig.png"
    assert main(["run", str(example_toml), "-a", "mig", "-n", "30", "--out", str(out), "--plot", str(plot)]) == 0
    text = capsys.readouterr().out
    assert "dynamic regret R_D" in text and "η = 1/γ(f_1)" in text
    assert plot.stat().st_size > 10_000
    result = RunResult.load(out)
    assert result.iterations == 30 and (out / "records.parquet").exists() and (out / "system.json").exists()


def test_bad_system_file_exit_code_2(capsys, tmp_path, example_toml):
    bad = tmp_path / "bad.toml"
    bad.write_text(example_toml.read_text().replace("steps = 60", "steps = 60\ncolour = 1"))
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "unknown key" in err and "colour" in err and "valid keys" in err


def test_aborted_run_saves_completed_iterations(capsys, tmp_path):
    unstable = tmp_path / "unstable.toml"
    unstable.write_text("""
[system]
A = [[3.0]]
B = [[1.0]]
s1 = [1.0]
steps = 400
[supervisor]
K = [[-2.5]]
[learner]
alpha = 0.1
theta1 = [-2.5]
""")
    out = tmp_path / "out"
    assert main(["run", str(unstable), "-a", "ig", "--eta", "50", "-n", "40", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "overflows" in err and "completed iterations are saved" in err
    from regretlab.results import RunResult

    partial = RunResult.load(out)
    assert not partial.completed and partial.iterations >= 1


def test_demo_writes_figure_and_table(capsys, tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--iterations", "120", "--no-progress"]) == 0
    text = capsys.readouterr().out
    for label in ("dagger", "ig+aor", "mig+aor"):
        assert label in text
    assert (tmp_path / "regret.png").stat().st_size > 10_000
    assert (tmp_path / "ig+aor" / "records.csv").exists()


def test_demo_claims_hold():
    """The demo's story, measured: plain IG and MIG chatter, AOR raises α and they settle; DAgger settles."""
    from regretlab.demo import demo_runs
    from regretlab.summary import settles

    runs = demo_runs(500)
    assert settles(runs["dagger"])
    for name in ("ig", "mig"):
        assert not settles(runs[name])
        assert settles(runs[name + "+aor"])
        assert runs[name + "+aor"].alphas[-1] > 3 * runs[name].alphas[-1]
        assert runs[name + "+aor"].dynamic_regret < 0.2 * runs[name].dynamic_regret


def test_every_command_has_help():
    for command in ([], ["run"], ["demo"], ["check"], ["experiment"], ["sweep"]):
        proc = subprocess.run([sys.executable, "-m", "regretlab.cli", *command, "--help"], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        assert "usage:" in proc.stdout and len(proc.stdout) > 300
