"""The command line: the ``run --json`` contract of docs/cli-json.md, tables, files, errors, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest

from regretlab.cli import main

CONTRACT_KEYS = {"algorithm", "iterations", "dynamic_regret", "static_regret", "path_variation", "squared_path_variation"}
RUN_KEYS = CONTRACT_KEYS | {"completed", "error"}
ITERATION_KEYS = {"n", "theta", "theta_star", "loss", "loss_star", "regret", "alpha", "lambda_hat", "beta_hat"}


def run_json(capsys, *argv):
    assert main(list(argv) + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("algorithm,options", [("dagger", []), ("ig", ["--eta", "0.2"]),
                                               ("mig", ["--eta", "0.2", "--K", "3"])])
def test_run_json_contract(capsys, example_toml, algorithm, options):
    doc = run_json(capsys, "run", str(example_toml), "--algorithm", algorithm, "--iterations", "7", *options)
    assert set(doc) == RUN_KEYS
    assert doc["completed"] is True and doc["error"] is None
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
    assert json.loads(json.dumps(api)) == {k: v for k, v in first.items() if k in CONTRACT_KEYS}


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


def test_every_command_has_help():
    for command in ([], ["run"], ["demo"], ["check"], ["experiment"], ["sweep"]):
        proc = subprocess.run([sys.executable, "-m", "regretlab.cli", *command, "--help"], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        assert "usage:" in proc.stdout and len(proc.stdout) > 300


# -- the exit-status contract (README "Exit status"): never a traceback ------------------------------------
def strict_loads(text):
    """json.loads that refuses NaN and Infinity (which json.dumps writes by default)."""
    def refuse(name):
        raise AssertionError(f"non-strict JSON constant {name}")
    return json.loads(text, parse_constant=refuse)


def test_guard_maps_every_exception_to_one_line_and_a_status(capsys):
    from regretlab.clitools import guard
    from regretlab.errors import ConfigError, Interrupted, SolverFailure

    def raising(exc):
        def command():
            raise exc
        return command

    cases = [(ConfigError("bad key"), 2), (SolverFailure("no solver"), 1), (KeyboardInterrupt(), 130),
             (Interrupted("saved 3 iterations"), 130), (MemoryError(), 1),
             (PermissionError(13, "Permission denied", "/x"), 1), (ZeroDivisionError("division by zero"), 1)]
    for exc, status in cases:
        assert guard("regretlab test", raising(exc)) == status
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("regretlab test: ") and "Traceback" not in err
    assert guard("regretlab test", lambda: 0) == 0
    capsys.readouterr()
    assert guard("regretlab test", raising(ZeroDivisionError("boom"))) == 1
    assert "internal error" in capsys.readouterr().err


def test_version(capsys):
    import regretlab

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"regretlab {regretlab.__version__}"


@pytest.mark.parametrize("argv,message", [
    (["-a", "dagger", "--eta", "0.1"], "--eta does not apply to dagger"),
    (["-a", "ig", "--eta", "0.1", "--K", "3"], "--K does not apply to ig"),
    (["-a", "ig", "--eta", "0.1", "--divide-eta-by-K"], "--divide-eta-by-K does not apply to ig"),
    (["--aor-t", "0.3", "--aor-window", "4"], "--aor-t, --aor-window have no effect without --aor"),
])
def test_options_that_do_not_apply_are_refused(capsys, example_toml, argv, message):
    assert main(["run", str(example_toml), *argv]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["run", "S", "-n", "0"], ["run", "S", "-n", "2.5"], ["run", "S", "--eta", "nan"],
                                  ["run", "S", "--eta", "-1"], ["run", "S", "-a", "mig", "--K", "0"],
                                  ["run", "S", "--aor", "--aor-gate", "3:inf"], ["check", "S", "--seed", "-1"],
                                  ["check", "S", "--budget", "nan"], ["check", "S", "--boxes", "0"],
                                  ["demo", "-n", "0"]])
def test_bad_option_values_exit_2_before_any_work(capsys, argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2 and "Traceback" not in capsys.readouterr().err


def test_integers_in_scientific_notation(capsys, example_toml):
    doc = strict_loads(capsys.readouterr().out) if main(["run", str(example_toml), "-n", "3e0", "--json"]) == 0 else None
    assert doc is not None and len(doc["iterations"]) == 3


FAIL_AT_FIRST = {  # each fails on the first rollout or solve; the triggers
    "A near 1e308": ("A = [[1.0, 0.1], [0.0, 1.0]]", "A = [[1e308, 0.1], [0.0, 1.0]]", "overflows"),
    "K near 1e308": ("K = [[-3.0, -2.5]]", "K = [[-1e308, -2.5]]", "labels u*_t = K s_t + k"),
    "k near 1e160": ("k = [0.1]", "k = [1e160]", "labels u*_t = K s_t + k"),
    "unstable loop": ("A = [[1.0, 0.1], [0.0, 1.0]]", "A = [[30.0, 0.1], [0.0, 1.0]]", "spectral radius 30"),
}


@pytest.mark.parametrize("case", list(FAIL_AT_FIRST))
def test_failure_at_the_first_iteration_is_reported(capsys, tmp_path, case):
    """The real reason, exit 1, a strict-JSON object with no iteration, and --out saves the (empty) run."""
    from conftest import EXAMPLE_TOML
    from regretlab.results import RunResult

    old, new, reason = FAIL_AT_FIRST[case]
    path = tmp_path / "system.toml"
    path.write_text(EXAMPLE_TOML.replace(old, new).replace("steps = 60", "steps = 300"))
    out = tmp_path / "out"
    assert main(["run", str(path), "--json", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    doc = strict_loads(captured.out)
    assert doc["iterations"] == [] and doc["completed"] is False and doc["dynamic_regret"] == 0.0
    assert "iteration 1" in doc["error"] and reason in doc["error"] and "Traceback" not in captured.err
    assert RunResult.load(out).iterations == 0
    assert main(["run", str(path)]) == 1  # the table form too
    captured = capsys.readouterr()
    assert "no iteration completed" in captured.out and reason in captured.err


def test_zero_alpha_with_a_singular_gram_matrix_is_reported(capsys, tmp_path):
    from conftest import EXAMPLE_TOML

    path = tmp_path / "system.toml"
    path.write_text(EXAMPLE_TOML.replace("s1 = [1.0, 0.0]", "s1 = [0.0, 0.0]").replace("alpha = 0.1", "alpha = 0.0"))
    assert main(["run", str(path), "--json"]) == 1
    doc = strict_loads(capsys.readouterr().out)
    assert doc["iterations"] == [] and "alpha > 0" in doc["error"]


def test_closed_pipe_is_quiet(example_toml):
    """``regretlab run ... --json | head``: no traceback, status 141 (the reader went away)."""
    proc = subprocess.Popen([sys.executable, "-m", "regretlab.cli", "run", str(example_toml), "-n", "400", "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.read(10)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141 and err == ""


def test_output_files_respect_the_umask(tmp_path, example_system):
    """Result files are ordinary files (0666 minus the umask), not mkstemp's 0600."""
    import os

    from regretlab.algorithms import DAgger
    from regretlab.runner import run

    old = os.umask(0o027)
    try:
        run(example_system, DAgger(), 2).save(tmp_path / "out", table="csv")
    finally:
        os.umask(old)
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "out").iterdir()}
    assert modes == {"result.json": 0o640, "records.csv": 0o640}


# -- output paths are checked before the run; a failure to save afterwards loses nothing -------------------
@pytest.mark.parametrize("option,target,message", [
    ("--out", "file", "exists and is not a directory"),
    ("--out", "file/sub", "is a file, not a directory"),
    ("--out", "/sys/regretlab-test-out", "cannot write there"),
    ("--plot", "dir", "is a directory"),
    ("--plot", "fig.xyz", "unsupported file type ('.xyz')"),
    ("--plot", "fig", "unsupported file type (no extension)"),
    ("--plot", "file/fig.png", "is a file, not a directory"),
])
def test_bad_output_paths_are_refused_before_the_run(capsys, tmp_path, monkeypatch, example_toml, option, target,
                                                     message):
    import regretlab.runner

    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("keep me")
    (tmp_path / "dir").mkdir()
    monkeypatch.setattr(regretlab.runner, "run", lambda *a, **k: pytest.fail("the run must not start"))
    assert main(["run", str(example_toml), option, target]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert (tmp_path / "file").read_text() == "keep me"


@pytest.mark.parametrize("broken", ["save", "plot"])
def test_results_are_printed_when_saving_fails(capsys, tmp_path, monkeypatch, example_toml, broken):
    import regretlab.plotting
    from regretlab.results import RunResult

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    if broken == "save":
        monkeypatch.setattr(RunResult, "save", fail)
    else:
        monkeypatch.setattr(regretlab.plotting, "plot_runs", fail)
    target = ["--out", str(tmp_path / "out")] if broken == "save" else ["--plot", str(tmp_path / "fig.png")]
    argv = ["run", str(example_toml), "-n", "4", "--json", *target]
    assert main(argv) == 1
    captured = capsys.readouterr()
    doc = strict_loads(captured.out)
    assert len(doc["iterations"]) == 4 and doc["completed"]
    assert "No space left on device" in captured.err and "Traceback" not in captured.err


# -- sizes: refused with the estimate before anything is allocated ----------------------------------------
@pytest.mark.parametrize("argv,message", [
    (["run", "SYSTEM", "-n", "1e9"], r"1000000000 iterations \(d = 2\) would keep about .* GiB of records"),
    (["run", "SYSTEM", "-n", "2e5", "--json", "--max-hours", "1e-6"], r"would take about .* per iteration, measured"),
    (["run", "SYSTEM", "-a", "mig", "--eta", "0.01", "--K", "1e9"], r"× K = 1000000000 inner steps would take about"),
    (["demo", "-n", "1e9", "--out", "OUT"], r"6000000000 iterations .* of records"),
])
def test_absurd_sizes_are_refused_with_the_estimate(capsys, tmp_path, example_toml, argv, message):
    import re

    argv = [str(example_toml) if a == "SYSTEM" else str(tmp_path / "out") if a == "OUT" else a for a in argv]
    assert main(argv) == 2
    assert re.search(message, capsys.readouterr().err)


def test_ctrl_c_keeps_the_completed_iterations(tmp_path, example_toml):
    """SIGINT during ``run --out --json``: exit 130 with one line, valid partial JSON, the same run saved."""
    import signal

    from regretlab.results import RunResult

    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "regretlab.cli", "run", str(example_toml), "-n", "400000",
                             "--json", "--out", str(out), "--max-hours", "100"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (out / "progress.json").exists() and time.monotonic() < deadline:  # written after iteration 1
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    lines = stderr.splitlines()  # the run's time estimate, then one line for the interrupt
    assert "interrupted: stopped after" in lines[-1] and all("estimated" in line for line in lines[:-1])
    doc = strict_loads(stdout)
    assert doc["completed"] is False and "Ctrl-C" in doc["error"] and len(doc["iterations"]) >= 1
    saved = RunResult.load(out)
    assert saved.iterations == len(doc["iterations"]) and not saved.completed
    from regretlab.checkpoint import load_checkpoint  # kept: the same command continues the run (test_resume.py)

    assert load_checkpoint(out / "progress.json").iterations == saved.iterations
