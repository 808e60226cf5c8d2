"""The ``experiment`` and ``sweep`` subcommands registered by regretlab.experiments.cli."""

from __future__ import annotations

import argparse
import json

import pytest

from regretlab.experiments import cli


def _parser():
    parser = argparse.ArgumentParser(prog="regretlab")
    cli.register(parser.add_subparsers(dest="command", required=True))
    return parser


@pytest.mark.parametrize("command", ["experiment", "sweep"])
def test_help_teaches(command, capsys):
    with pytest.raises(SystemExit) as exc:
        _parser().parse_args([command, "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    assert "--original" in text and "--scheduler" in text and "example" in text


def test_experiment_command_runs_quick(tmp_path, capsys):
    args = _parser().parse_args(["experiment", "force-sweep", "--quick", "--algorithms", "dagger", "--out",
                                 str(tmp_path), "--no-progress", "--json"])
    assert args.func(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["runs"] == 2 and (tmp_path / "figure.png").is_file()


def test_sweep_command_runs(tmp_path, capsys):
    args = _parser().parse_args(["sweep", "--env", "cartpole", "--algorithms", "dagger", "--aor", "off,on",
                                 "--force", "2", "--iterations", "2", "--out", str(tmp_path), "--no-progress"])
    assert args.func(args) == 0
    assert "2 runs" in capsys.readouterr().out


def test_bad_values_are_refused():
    with pytest.raises(SystemExit):
        _parser().parse_args(["experiment", "nope"])
    with pytest.raises(SystemExit):
        _parser().parse_args(["sweep", "--algorithms", "dagger,ppo"])
    with pytest.raises(SystemExit):
        _parser().parse_args(["sweep", "--gate", "0.98"])


def test_report_tables(tmp_path, capsys):
    from regretlab.experiments.definitions import Options, run_experiment
    from regretlab.experiments.report import main as report

    run_experiment("cartpole", tmp_path / "cartpole", Options(quick=True), progress=False)
    run_experiment("force-sweep", tmp_path / "force-sweep", Options(quick=True, algorithms=("ig",)), progress=False)
    assert report([str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "| hard-aor | mig |" in text and "force 0.5" in text and "| cartpole | 9 |" in text
