"""``regretlab demo``: its story measured (verdicts, α, R_D), θ* against the runs' limits, the figure, the CLI."""

from __future__ import annotations

import numpy as np
import pytest

from regretlab.cli import main
from regretlab.convergence import verdict
from regretlab.demo import ROUNDING, demo_figure, final_fixed_points


@pytest.fixture(scope="module")
def stars(demo_runs_500):
    return final_fixed_points(demo_runs_500)


def test_demo_claims_hold(demo_runs_500):
    """Plain IG and MIG chatter (periods 2 and 3), AOR raises α and they settle; DAgger settles, AOR disturbs it."""
    runs = demo_runs_500
    found = {label: verdict(r) for label, r in runs.items()}
    assert found["dagger"].kind == "settled"
    assert (found["ig"].kind, found["ig"].period, found["ig"].exact) == ("chattered", 2, True)
    assert (found["mig"].kind, found["mig"].period, found["mig"].exact) == ("chattered", 3, True)
    assert found["dagger+aor"].kind != "settled"
    for name in ("ig", "mig"):
        assert found[name + "+aor"].kind == "settled"
        assert runs[name + "+aor"].alphas[-1] > 3 * runs[name].alphas[-1]
        assert runs[name + "+aor"].dynamic_regret < 0.2 * runs[name].dynamic_regret


def test_fixed_points_are_where_the_settled_runs_end(demo_runs_500, stars):
    """Newton on F (from θ₁, no run involved) and the runs' own limits agree; chatter straddles θ*."""
    runs = demo_runs_500
    for label in ("ig+aor", "mig+aor"):
        assert np.linalg.norm(runs[label].final_theta - stars[label]) <= ROUNDING
    assert np.linalg.norm(runs["dagger"].final_theta - stars["dagger"]) < 1e-7  # DAgger's 1/n averaging
    for label in ("ig", "mig"):  # plain runs: θ* at α₁, the repelling fixed point the orbit jumps around
        tail = runs[label].thetas[-50:, 0]
        assert tail.min() < stars[label][0] < tail.max()
        assert np.array_equal(stars[label], stars["dagger"])


def test_demo_figure_labels_every_axis_and_marks_exact_zeros(demo_runs_500, stars):
    import matplotlib.pyplot as plt

    runs = demo_runs_500
    fig = demo_figure(runs, stars, {label: verdict(r) for label, r in runs.items()})
    try:
        axes = fig.axes
        assert len(axes) == 9
        for ax in axes:
            assert ax.get_xlabel() and ax.get_ylabel()
        assert all(r"\theta^*(\alpha_N)" in ax.get_ylabel() for ax in axes[::3])  # which θ*: at the final α
        (legend,) = fig.legends
        labels = [t.get_text() for t in legend.get_texts()]
        assert any("without AOR" in t for t in labels) and any("with AOR" in t for t in labels)
        assert any("= 0 exactly" in t for t in labels)
        # IG + AOR reaches r_n = 0 exactly: those iterations are markers on the tick labelled 0
        ig_regret = axes[4]
        zero_n = np.flatnonzero(runs["ig+aor"].regrets == 0) + 1
        assert zero_n.size > 50
        markers = [line for line in ig_regret.get_lines() if line.get_marker() == "v"]
        assert len(markers) == 1 and np.array_equal(markers[0].get_xdata(), zero_n)
        zero_tick = [t.get_text() for t in ig_regret.get_yticklabels()]
        assert zero_tick[-1] == "0"
        # IG + AOR ends at θ* to rounding: its distance is drawn inside the shaded band, not on a silent floor
        ig_distance = axes[3]
        (band,) = ig_distance.patches
        band_top = band.get_extents().transformed(ig_distance.transData.inverted()).y1
        tail = ig_distance.get_lines()[1].get_ydata()[-50:]
        assert np.all(tail < band_top) and ig_distance.get_ylim()[0] < tail.min()
        # the verdicts are written in the distance panels
        texts_drawn = " ".join(t.get_text() for ax in axes[::3] for t in ax.texts)
        assert "chattered, period 2" in texts_drawn and "chattered, period 3" in texts_drawn
    finally:
        plt.close(fig)


def test_demo_cli_writes_png_pdf_and_says_na_when_too_short(capsys, tmp_path):
    assert main(["demo", "--out", str(tmp_path), "-n", "1", "--no-progress"]) == 0
    text = capsys.readouterr().out
    rows = [line for line in text.splitlines() if line.split()[:1] and line.split()[0] in
            {"dagger", "dagger+aor", "ig", "ig+aor", "mig", "mig+aor"}]
    assert len(rows) == 6 and all("n/a" in row and "too short" in row for row in rows)
    assert "settled" not in "\n".join(rows)
    assert (tmp_path / "demo.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "demo.pdf").read_bytes()[:5] == b"%PDF-"
    assert f"figure: {tmp_path / 'demo.png'}" in text
    assert (tmp_path / "ig+aor" / "records.csv").exists()
    assert (tmp_path / "summary.txt").read_text().count("n/a (N = 1") == 6


def test_ctrl_c_during_the_demo_saves_the_finished_runs(monkeypatch, capsys, tmp_path):
    """Ctrl-C during the third run (ig): dagger and dagger+aor are saved, complete; exit 130, one line."""
    from regretlab.clitools import DeferredInterrupt
    from regretlab.errors import Interrupted
    from regretlab.results import RunResult

    calls = []

    def ctrl_c_in_run_3(self, record):
        calls.append(record["n"])
        if len(calls) == 2 * 4 + 2:  # runs 1 and 2 of 4 iterations each, then iteration 2 of run 3
            raise Interrupted("interrupted (Ctrl-C)")

    monkeypatch.setattr(DeferredInterrupt, "check", ctrl_c_in_run_3)
    assert main(["demo", "--out", str(tmp_path), "-n", "4", "--no-progress"]) == 130
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "run 3 of 6" in lines[0] and "finished so far (dagger, dagger+aor) are saved" in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dagger", "dagger+aor"]
    for label in ("dagger", "dagger+aor"):
        saved = RunResult.load(tmp_path / label)
        assert saved.completed and saved.iterations == 4
