"""The solver fallback chain: the cached DPP problem re-solved by each conic solver in turn.

:func:`first_accepted` sets the cached problem's parameters (:mod:`~regretlab.losses.convex.cache`) and
calls ``Problem.solve`` with each solver of ``solvers`` until the loss's certification accepts a point.
A ``cp.error.SolverError`` (e.g. Clarabel's InsufficientProgress), a solver rejecting the data, a
status other than optimal / optimal_inaccurate, or a point the polish cannot certify moves on to the
next solver; each is recorded, and ends up in ``Certificate.note`` (or, when all fail, in the
:class:`~regretlab.errors.SolverFailure`). cvxpy's own ``solver_path`` is not used: it drops
optimal_inaccurate points (which the exact polish turns into certified ones), takes no custom solver
instances and does not say why a solver failed.
"""

from __future__ import annotations

import functools
import warnings
from typing import Callable, NamedTuple

import numpy as np

from ...errors import SolverFailure

#: solvers tried in this order (those not installed, or not accepting the problem's cones, are skipped)
SOLVER_ORDER = ("CLARABEL", "SCS", "ECOS", "OSQP", "HIGHS", "SCIPY")
#: keyword arguments per solver (tight tolerances; the smooth losses are polished afterwards anyway)
SOLVER_OPTIONS = {
    "CLARABEL": {},
    "SCS": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200_000},
    "ECOS": {"abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10},
    "OSQP": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 200_000, "polish": True},
    "HIGHS": {},
    "SCIPY": {},
}


class Candidate(NamedTuple):
    """A conic solver's point: θ, the dual variables of the data term's multipliers (or ``None``),
    the solver's name, its iteration count and its status (optimal or optimal_inaccurate)."""

    theta: np.ndarray
    duals: np.ndarray | None
    solver: str
    iterations: int
    status: str


def solver_name(solver) -> str:
    """The name of a cvxpy solver given by name or as a ``Solver`` instance.

    Parameters
    ----------
    solver : str or cvxpy Solver
        A solver name or a custom solver instance.

    Returns
    -------
    str
        Its name (upper case for names).
    """
    return solver.upper() if isinstance(solver, str) else str(solver.name())


@functools.cache
def installed_solvers() -> frozenset:
    """The names of the installed cvxpy solvers, probed once per process.

    ``cp.installed_solvers()`` tries to import every solver cvxpy knows of on each call — about half of
    a small problem's ``argmin`` time when called per solve (``make bench``, n = 20).

    Returns
    -------
    frozenset of str
        The solver names.
    """
    import cvxpy as cp

    return frozenset(cp.installed_solvers())


def first_accepted(loss, theta_set, solvers, accept: Callable[[Candidate, list], object]):
    """The first result ``accept`` returns for the candidates of ``solvers`` in turn.

    Parameters
    ----------
    loss : ConvexDataLoss
        The loss; its cached DPP problem over Θ is solved.
    theta_set : ThetaSet
        Θ.
    solvers : sequence of str or cvxpy Solver
        The solvers, in order (names not installed are skipped).
    accept : callable
        ``accept(candidate, tried)`` returns the certified result, or ``None`` after appending the reason
        it rejected the candidate to ``tried`` (the list of failures so far).

    Returns
    -------
    object
        What ``accept`` returned for the first candidate it accepted.

    Raises
    ------
    SolverFailure
        When no solver produced an accepted point; the message lists each one tried and why it failed.
    """
    import cvxpy as cp

    from .cache import assign, cached_problem, padded_rows

    n_rows = padded_rows(loss.n_samples)
    entry = cached_problem(type(loss), n_rows, loss.dim, theta_set)
    installed = installed_solvers()
    tried: list[str] = []
    with entry.lock:  # the cached problem (its parameter values) is shared by every loss of its shape
        assign(entry, loss, n_rows, theta_set)
        for solver in solvers:
            name = solver_name(solver)
            if isinstance(solver, str) and name not in installed:
                continue
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", UserWarning)  # statuses are checked below
                    entry.problem.solve(solver=name if isinstance(solver, str) else solver, **loss.solver_options(name))
            except cp.error.SolverError as exc:
                tried.append(f"{name}: SolverError ({_first_line(exc)})")
                continue
            except (ValueError, ArithmeticError) as exc:  # e.g. a solver rejecting the problem's data
                tried.append(f"{name}: {type(exc).__name__} ({_first_line(exc)})")
                continue
            status, x = entry.problem.status, entry.theta.value
            if x is None or not np.all(np.isfinite(x)) or status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
                tried.append(f"{name}: status {status}" + (", no solution" if x is None else ""))
                continue
            duals = None if entry.multipliers is None or entry.multipliers.dual_value is None \
                else np.array(entry.multipliers.dual_value, dtype=float)
            result = accept(Candidate(np.array(x, dtype=float), duals, name, _iterations(entry.problem), status),
                            tried)
            if result is not None:
                return result
    raise SolverFailure(
        f"every convex solver failed on {type(loss).__name__}.argmin over {type(theta_set).__name__} "
        f"(n = {loss.n_samples}, m = {loss.dim}, alpha = {loss.alpha}); tried: "
        + "; ".join(tried or ["no installed solver"]))


def fallback_note(tried: list, candidate: Candidate, repaired: str) -> str:
    """``Certificate.note``: the failures before the accepted candidate, and how it was accepted.

    Parameters
    ----------
    tried : list of str
        The failures recorded before this candidate.
    candidate : Candidate
        The accepted candidate.
    repaired : str
        What the polish did to a non-optimal status (e.g. "polished to full precision").

    Returns
    -------
    str
        The note ("" when the first solver's optimal point was accepted).
    """
    notes = list(tried)
    if candidate.status != "optimal":
        notes.append(f"{candidate.solver}: status {candidate.status}, {repaired}")
    elif tried:
        notes.append(f"solved by {candidate.solver}")
    return "; ".join(notes)


def _first_line(exc) -> str:
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:160]


def _iterations(problem) -> int:
    try:
        return int(problem.solver_stats.num_iters or 0)
    except (AttributeError, TypeError, ValueError):  # solver_stats is optional
        return 0
