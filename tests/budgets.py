"""Work budgets the theory tests give the certified search (shared by tests/test_theory_*.py).

Box counts of the branch and bound per constant, not seconds: a test's answer then depends on its inputs
only, never on the load of the machine (the time limit stays at its default and is only a safety net).
They are sized so that the search costs about what 0.3–1 s bought on a quiet machine at d ≤ 3
(β: about 22 000 boxes per CPU second at d = 1, 6 000–9 000 at d = 2).
"""

#: per-constant box budgets for :func:`regretlab.theory.certified.certified_constants` (``boxes=``)
FAST_BOXES = {"alpha": 500, "gamma": 1000, "beta": 5000, "G": 1000}
