"""The mutation score of `make mutants`, per module: killed / (killed + survived), from mutmut's own records.

    python tools/mutation_score.py            # after `mutmut run` (make mutants runs both)
    python tools/mutation_score.py --survivors  # also list the surviving mutants (then `mutmut show NAME`)

Reads ``mutants/**/*.meta`` (mutmut 3: one exit code per mutant) and classifies the codes with mutmut's
``status_by_exit_code``. Timeouts count as killed (the mutant did not pass); mutants that no selected test
reaches ("no tests") are reported apart and excluded from the score, as are those not checked yet.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

from mutmut.stats import status_by_exit_code

KILLED = ("killed", "timeout", "caught by type check", "segfault")


def records(root: Path = Path("mutants")) -> dict[str, dict[str, str]]:
    """{module path: {mutant name: status}} of every mutated file mutmut has results for."""
    out = {}
    for meta in sorted(root.rglob("*.py.meta")):
        codes = json.loads(meta.read_text())["exit_code_by_key"]
        if codes:
            out[str(meta.relative_to(root))[: -len(".meta")]] = {k: status_by_exit_code[v] for k, v in codes.items()}
    return out


def table(results: dict[str, dict[str, str]]) -> str:
    """One row per module and a total: mutants, killed, survived, no tests, not checked, score."""
    import pandas as pd

    rows = []
    for module, statuses in results.items():
        c = Counter("killed" if s in KILLED else s for s in statuses.values())
        decided = c["killed"] + c["survived"]
        rows.append({"module": module, "mutants": len(statuses), "killed": c["killed"], "survived": c["survived"],
                     "no tests": c["no tests"], "not checked": c["not checked"],
                     "score": c["killed"] / decided if decided else float("nan")})
    frame = pd.DataFrame(rows)
    total = frame.drop(columns=["module", "score"]).sum()
    frame.loc[len(frame)] = {"module": "total", **total.to_dict(),
                             "score": total["killed"] / max(total["killed"] + total["survived"], 1)}
    return frame.to_string(index=False, formatters={"score": "{:.1%}".format})


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--survivors", action="store_true", help="list the surviving mutants")
    args = parser.parse_args(argv)
    results = records()
    if not results:
        print("no mutmut results under mutants/: run `make mutants` first", file=sys.stderr)
        return 2
    print(table(results))
    if args.survivors:
        for statuses in results.values():
            for name, status in statuses.items():
                if status == "survived":
                    print(name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
