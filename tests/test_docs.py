"""The docs cannot rot: every ```python block of docs/*.md runs (in order, one namespace per page, in a
temporary directory), every ``$ regretlab ...`` line of a ```console block runs through the CLI, and the
JSON structures of docs/cli-json.md are exactly the keys the CLI prints."""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = sorted(DOCS.glob("*.md"))
FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)


def blocks(page: Path, kinds=("python", "console")):
    """(kind, code) of each fenced block of the given kinds, in document order."""
    return [(m.group(1), m.group(2)) for m in FENCE.finditer(page.read_text(encoding="utf-8"))
            if m.group(1) in kinds]


def regretlab_commands(code: str) -> list[list[str]]:
    """The ``$ regretlab ...`` lines of a console block as argv lists (other shell lines are skipped)."""
    out = []
    for line in code.splitlines():
        line = line.strip()
        if line.startswith("$ regretlab "):
            out.append([sys.executable, "-m", "regretlab.cli"] + shlex.split(line[len("$ regretlab "):]))
    return out


def test_the_documentation_pages_exist():
    assert {p.name for p in PAGES} >= {"concepts.md", "system-format.md", "cli-json.md", "custom-problems.md",
                                       "sweeps.md"}


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_page_code_blocks_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace = {"__name__": f"docs_{page.stem.replace('-', '_')}"}
    ran = 0
    for i, (kind, code) in enumerate(blocks(page)):
        if kind == "python":
            exec(compile(code, f"{page.name}[block {i}]", "exec"), namespace)
            ran += 1
        else:
            for argv in regretlab_commands(code):
                done = subprocess.run(argv, capture_output=True, text=True, timeout=120,
                                      env={**os.environ, "MPLBACKEND": "Agg"})
                assert done.returncode == 0, f"{page.name}: {' '.join(argv[3:])}\n{done.stderr[-2000:]}"
                ran += 1
    assert ran > 0, f"{page.name} has no executable block"


def _skeleton(text: str):
    """A documented JSON structure (with ``[...]`` and ``, ...`` placeholders) parsed as JSON."""
    text = re.sub(r"\[\.\.\.\]", "[]", text)
    text = re.sub(r",\s*\.\.\.\s*\]", "]", text)
    return json.loads(text)


def _same_keys(doc, real, where="$"):
    if isinstance(doc, dict):
        assert isinstance(real, dict), where
        assert set(doc) == set(real), f"{where}: documented {sorted(doc)} vs printed {sorted(real)}"
        for key in doc:
            _same_keys(doc[key], real[key], f"{where}.{key}")
    elif isinstance(doc, list) and doc and real:
        _same_keys(doc[0], real[0], f"{where}[0]")


def test_cli_json_page_matches_the_printed_keys(tmp_path):
    documented = [_skeleton(code) for kind, code in blocks(DOCS / "cli-json.md", ("json",))]
    assert [sorted(d) for d in documented] == [
        sorted(["algorithm", "iterations", "dynamic_regret", "static_regret", "path_variation",
                "squared_path_variation", "completed", "error"]),
        sorted(["dimension", "constants", "lambda", "psi", "contraction_modulus", "fixed_points",
                "fixed_point_search", "conditions", "step_sizes"])]
    system = tmp_path / "system.toml"
    system.write_text(re.search(r"```toml\n(.*?)```", (DOCS / "system-format.md").read_text(), re.DOTALL).group(1))
    cli = [sys.executable, "-m", "regretlab.cli"]
    run = json.loads(subprocess.run(cli + ["run", str(system), "--iterations", "3", "--json"], capture_output=True,
                                    text=True, check=True).stdout)
    check = json.loads(subprocess.run(cli + ["check", str(system), "--json"], capture_output=True, text=True,
                                      check=True).stdout)
    _same_keys(documented[0], run)
    _same_keys(documented[1], check)
