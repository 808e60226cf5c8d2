"""The README's Python example runs, and its demo table is what the demo measures."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


def test_readme_demo_table_matches_the_demo(demo_runs_500):
    from regretlab.convergence import verdict

    runs = demo_runs_500
    text = README.read_text()
    labels = {"dagger": "DAgger", "dagger+aor": "DAgger + AOR", "ig": "IG (η = 0.2)", "ig+aor": "IG + AOR",
              "mig": "MIG (η = 0.05, K = 10)", "mig+aor": "MIG + AOR"}
    for key, label in labels.items():
        row = re.search(rf"^\| {re.escape(label)} \| (\S+) \| (\S+) \| (\S+) \| (\S+) \| ([^|]+)\|", text, flags=re.M)
        assert row, label
        theta, r_d, r_s, alpha, said = row.groups()
        result = runs[key]
        assert abs(float(theta) - result.final_theta[0]) < 1e-4
        assert abs(float(r_d) - result.dynamic_regret) <= 1e-3 * max(1, abs(result.dynamic_regret))
        assert abs(float(r_s) - result.static_regret) <= 1e-3 * max(1, abs(result.static_regret))
        assert abs(float(alpha) - result.alphas[-1]) <= 0.01
        assert said.split(" — ")[0].strip() == verdict(result).describe(brief=True), label
    assert "docs/figures/demo.png" in text and (README.parent / "docs" / "figures" / "demo.png").is_file()
