"""`python -m theory_checks --quick` (the CI mode): no violations, every claim tried."""

import csv

from theory_checks import CLAIM_MODULES
from theory_checks.runner import main, run_checks


def test_quick_mode_has_no_violations_and_tries_every_claim(tmp_path):
    rows = run_checks("quick")
    assert len(rows) == len(CLAIM_MODULES)
    for r in rows:
        assert r.violations == 0, (r.claim, r.messages)
        assert r.errors == 0, (r.claim, r.messages)
        assert r.systems >= 1, f"claim never applicable in quick mode: {r.claim}"
        assert r.worst_ratio <= 1 + 1e-6


def test_command_line_writes_csv(tmp_path, capsys, monkeypatch):
    import theory_checks.runner as runner

    # a single cheap claim keeps this test fast; the full table is exercised above
    monkeypatch.setattr(runner, "run_checks", lambda mode, seed=0, verbose=False: run_checks(
        mode, seed, modules=("strong_convexity",)))
    out = tmp_path / "t.csv"
    assert main(["--quick", "--csv", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert rows[0]["claim"] and int(rows[0]["violations"]) == 0
    assert "violation" in capsys.readouterr().out
