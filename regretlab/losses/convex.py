"""Other strongly convex imitation losses, minimized over Θ with cvxpy + Clarabel (DPP) and certified.

For a single-output linear policy u = θᵀs with θ ∈ R^m (one scalar label per state; multi-output θ of
shape m × p is only offered by :class:`~regretlab.losses.ridge.RidgeLoss`) and data {(s_t, y_t)},

    f(θ) = Σ_t c_t ℓ(s_tᵀθ, y_t) + (α/2)‖θ‖²,

with per-sample weights c_t > 0 (``weight`` c for every sample of one data set: c = 1/N is the paper's
mean J_τ, c = 1 the sum) and the regularization weight α > 0 of Eq. (ridge-regression) / AOR. Writing
S for the n × m matrix of states and W = diag(c_t):

====================  =====================================  =========================================
loss                  ℓ(z, y)                                assumptions (Assumption 1 α, Assumption 2 γ)
====================  =====================================  =========================================
:class:`LogisticLoss`  log(1 + e^{−yz}),  y ∈ {−1, +1}       α-strongly convex; γ = λ_max(SᵀWS)/4 + α
:class:`HuberLoss`     h_δ(z − y): r² if |r| ≤ δ,            α-strongly convex; γ = 2λ_max(SᵀWS) + α
                       2δ|r| − δ² otherwise (cvxpy ``huber``)
:class:`HingeLoss`     max(0, 1 − yz),  y ∈ {−1, +1}         α-strongly convex; **not smooth** (γ = None)
====================  =====================================  =========================================

Derivations. ∇²f(θ) = SᵀWDS + αI with D = diag(ℓ''(s_tᵀθ, y_t)). Logistic: ℓ'' = σ(z)σ(−z) ∈ (0, 1/4]
(y² = 1), hence αI ≼ ∇²f ≼ (λ_max(SᵀWS)/4 + α)I. Huber: ℓ'' ∈ {0, 2} (the Huber of cvxpy equals the
squared loss r² of the ridge loss inside |r| ≤ δ, so δ → ∞ recovers RidgeLoss), hence αI ≼ ∇²f ≼
(2λ_max(SᵀWS) + α)I, and ∇f is Lipschitz with that γ because h_δ' = 2 clip(r, −δ, δ) is 2-Lipschitz.
In both cases the data term's curvature tends to 0 far from the data, so α is the infimum of the
smallest Hessian eigenvalue over R^m (the strong-convexity modulus comes from the regularizer, which is
why α > 0 is required). Hinge: piecewise linear data term, so ∇f jumps across the kinks y_t s_tᵀθ = 1
and no γ exists — the γ-based results (IG and MIG theorems) are inapplicable.

Exact minimization over Θ (:meth:`argmin`). Each problem is built **once** per (loss kind, padded
number of samples, m, kind of Θ) with ``cp.Parameter`` s for the data, the weights, α and Θ's bounds
(Disciplined Parametrized Programming), cached, and re-solved with new parameter values. Sample counts
are rounded up to a few buckets per octave and padded with zero-weight rows, so DAgger's growing pooled
data set recompiles only O(log n) times. Re-solves apply cvxpy's compiled parameter-to-data map and
call Clarabel directly (:class:`_LeanClarabel`, verified against ``Problem.solve`` when first built).
On ``cp.error.SolverError`` (e.g. InsufficientProgress) or a non-optimal status the solve is retried:
Clarabel through ``Problem.solve`` with full settings, then SCS (tight tolerances), then the other
installed solvers that accept the problem. Fallbacks are recorded in ``Certificate.note``; when every
solver fails, :class:`~regretlab.errors.SolverFailure` names each one tried and why it failed.

Certificates. Smooth losses are **polished** after the conic solve by proximal-Newton steps
(x⁺ = argmin_Θ of the exact second-order model, solved exactly by :func:`regretlab.qp.minimize_quadratic`,
with a backtracking line search), which converge quadratically from the interior-point point to a
KKT residual ‖x − P_Θ(x − ∇f(x)/γ)‖/max(1, ‖x‖) at rounding level (≤ 1e-9 is enforced: otherwise the
next solver is tried, and finally SolverFailure). The hinge loss is a QP; its conic point is polished
by an exact primal-dual active-set method (samples on the kink held at margin 1, active box bounds
fixed, a ball's multiplier found by a monotone root search), which ends with the KKT conditions holding
to rounding. Its certificate has two parts: the KKT residual of the subgradient αθ − Σ_t λ_t y_t s_t
for multipliers λ_t ∈ [0, c_t] (returned as ``Solution.multipliers``), and an independent, rigorous
Lagrangian duality gap f(θ) − q(λ) ≥ f(θ) − f(θ*) with
q(λ) = min_{θ∈Θ} Σ_t λ_t(1 − y_t s_tᵀθ) + (α/2)‖θ‖² evaluated in closed form through P_Θ; by
α-strong convexity ‖θ − θ*‖² ≤ 2·gap/α.

The cache shares one cvxpy problem among all losses of the same shape: it is guarded by a lock, so
concurrent ``argmin`` calls on one shape serialize.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from functools import cached_property

import numpy as np
from scipy.special import expit

from .._validate import as_finite_array
from ..errors import InputError, NotStronglyConvexError, SolverFailure
from ..qp import minimize_quadratic, projected_gradient_residual
from ..sets import Ball, Box, Free, ThetaSet
from .base import Certificate, Loss, Solution

__all__ = ["ConvexDataLoss", "LogisticLoss", "HuberLoss", "HingeLoss", "clear_problem_cache",
           "SOLVER_ORDER", "KKT_TOLERANCE"]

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
#: how the lean Clarabel re-solve (see :class:`_LeanClarabel`) is named in certificate notes
LEAN_LABEL = "CLARABEL (direct DPP re-solve)"
#: the KKT residual every smooth-loss argmin must reach (or SolverFailure is raised)
KKT_TOLERANCE = 1e-9
_CACHE_SIZE = 32


# ------------------------------------------------------------------------------------------------
# the DPP problem cache
# ------------------------------------------------------------------------------------------------
def _bucket(n: int) -> int:
    """Padded sample count: n rounded up to one of 4–8 sizes per octave (at least 8)."""
    if n <= 8:
        return 8
    step = 1 << max(n.bit_length() - 3, 3)
    return -(-n // step) * step


class _Problem:
    """One compiled DPP problem: variable θ, data parameters, α, Θ's parameters, and its lock."""

    __slots__ = ("problem", "theta", "params", "set_params", "margin", "lock", "theta_set_ref", "lean")

    def __init__(self):
        self.lock = threading.Lock()
        self.margin = None
        self.theta_set_ref = None
        self.lean = None  # None: not tried yet; False: unavailable; else a _LeanClarabel


class _LeanClarabel:
    """The DPP re-solve without ``Problem.solve``'s per-call overhead, for Clarabel.

    cvxpy compiles the parametrized problem once into an affine map from the parameter vector to the
    solver's data (``ParamConeProg.reduced_A`` / ``reduced_P`` / ``q``, with a fixed CSC pattern). This
    applies that map with three sparse mat-vecs, assembles Clarabel's (P, q, A, b) on the fixed pattern
    and calls Clarabel directly, reading θ off the solution vector — about 0.2 ms instead of cvxpy's
    ~2.5 ms of wrapping per solve, which dominates for these small problems. It is built from cvxpy's own
    compiled data and **verified** against it (same matrices, same θ as ``Problem.solve``) before use;
    any mismatch or unexpected structure disables it and ``Problem.solve`` is used. Primal only: when
    dual variables are needed (hinge certificate without an exact polish), ``Problem.solve`` runs.
    """

    def __init__(self, entry: "_Problem", options: dict):
        import cvxpy as cp
        import scipy.sparse as sp
        from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import CLARABEL as _Conif
        from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import dims_to_solver_cones

        data, chain, _inv = entry.problem.get_problem_data(cp.CLARABEL, solver_opts=options)
        pp = data["param_prob"]
        if pp.P is None or getattr(pp, "reduced_P", None) is None:
            raise ValueError("no quadratic objective")
        pp.reduced_A.cache()
        pp.reduced_P.cache()
        self.pp, self.sp, self.conif = pp, sp, _Conif
        self.cones = dims_to_solver_cones(data["dims"])
        self.nvar = int(pp.x.size)
        self.col = int(pp.var_id_to_col[entry.theta.id])
        self.m = int(entry.theta.size)
        self.param_cols = [(pp.id_to_param[i], col, pp.param_id_to_size[i])
                           for i, col in pp.param_id_to_col.items() if i in pp.id_to_param]
        const = [col for i, col in pp.param_id_to_col.items() if i not in pp.id_to_param]
        if len(const) != 1:
            raise ValueError("unexpected parameter layout")
        self.const_col = const[0]
        # A | b pattern (b is the last column), and the upper triangle of P
        RA = pp.reduced_A
        self.RA = RA.reduced_mat.tocsr()
        idx, ptr, shape = RA.problem_data_index
        self.A_shape = (int(shape[0]), self.nvar)
        k = int(ptr[self.nvar])
        self.A_k, self.A_idx, self.A_ptr = k, np.asarray(idx[:k]), np.asarray(ptr[: self.nvar + 1])
        self.b_idx = np.asarray(idx[k:])
        RP = pp.reduced_P
        self.RP = RP.reduced_mat.tocsr()
        pidx, pptr, _ = RP.problem_data_index
        pcols = np.repeat(np.arange(self.nvar), np.diff(pptr))
        self.P_keep = np.asarray(pidx) <= pcols
        counts = np.bincount(pcols[self.P_keep], minlength=self.nvar)
        self.P_idx = np.asarray(pidx)[self.P_keep]
        self.P_ptr = np.concatenate([[0], np.cumsum(counts)])
        self.Q = pp.q.tocsr() if hasattr(pp.q, "tocsr") else sp.csr_array(pp.q)
        self.settings = {}
        # verify against cvxpy's own assembly of the same parameter values
        P, q, A, b = self._assemble()
        ref_P = sp.triu(data["P"]).toarray()
        if not (np.allclose(P.toarray(), ref_P, rtol=1e-13, atol=1e-13)
                and np.allclose(q, data["c"], rtol=1e-13, atol=1e-13)
                and np.allclose(A.toarray(), data["A"].toarray(), rtol=1e-13, atol=1e-13)
                and np.allclose(b, data["b"], rtol=1e-13, atol=1e-13)):
            raise ValueError("lean assembly differs from cvxpy's problem data")

    def _assemble(self):
        pvec = np.zeros(self.pp.total_param_size + 1)
        pvec[self.const_col] = 1.0
        for param, col, size in self.param_cols:
            pvec[col: col + size] = np.asarray(param.value, dtype=float).flatten(order="F")
        sp = self.sp
        vals = self.RA @ pvec
        A = sp.csc_array((-vals[: self.A_k], self.A_idx, self.A_ptr), shape=self.A_shape)
        b = np.zeros(self.A_shape[0])
        b[self.b_idx] = vals[self.A_k:]
        pv = (self.RP @ pvec)[self.P_keep]
        P = sp.csc_array((pv, self.P_idx, self.P_ptr), shape=(self.nvar, self.nvar))
        q = np.asarray(self.Q @ pvec).ravel()[: self.nvar]
        return P, q, A, b

    def solve(self, options: dict):
        """Returns (θ, cvxpy status, iterations); raises ``cp.error.SolverError`` on a Clarabel failure."""
        import clarabel
        import cvxpy as cp

        key = tuple(sorted(options.items()))
        settings = self.settings.get(key)
        if settings is None:
            settings = self.settings[key] = self.conif.parse_solver_opts(False, dict(options))
        P, q, A, b = self._assemble()
        result = clarabel.DefaultSolver(P, q, A, b, self.cones, settings).solve()
        status = self.conif.STATUS_MAP.get(str(result.status), cp.SOLVER_ERROR)
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            raise cp.error.SolverError(f"Solver 'CLARABEL' failed (status {result.status})")
        x = np.asarray(result.x, dtype=float)[self.col: self.col + self.m]
        return x, status, int(result.iterations)


_PROBLEMS: "OrderedDict[tuple, _Problem]" = OrderedDict()
_PROBLEMS_LOCK = threading.Lock()


def clear_problem_cache() -> None:
    """Forget every cached cvxpy problem (the next ``argmin`` rebuilds)."""
    with _PROBLEMS_LOCK:
        _PROBLEMS.clear()


def _set_key(theta_set: ThetaSet):
    if type(theta_set) in (Box, Ball, Free):
        return type(theta_set).__name__
    return ("other", id(theta_set))


def _build_set_constraints(theta, theta_set: ThetaSet, entry: _Problem):
    import cvxpy as cp

    m = theta_set.dim
    if type(theta_set) is Box:
        lo, hi = cp.Parameter(m, name="lower"), cp.Parameter(m, name="upper")
        entry.set_params = {"lower": lo, "upper": hi}
        return [theta >= lo, theta <= hi]
    if type(theta_set) is Ball:
        c, r = cp.Parameter(m, name="center"), cp.Parameter(nonneg=True, name="radius")
        entry.set_params = {"center": c, "radius": r}
        return [cp.norm(theta - c, 2) <= r]
    entry.set_params = {}
    entry.theta_set_ref = theta_set  # keeps id(theta_set) from being reused while cached
    return list(theta_set.cvxpy_constraints(theta))


def _assign_set(entry: _Problem, theta_set: ThetaSet):
    p = entry.set_params
    if type(theta_set) is Box:
        p["lower"].value = theta_set.lower
        p["upper"].value = theta_set.upper
    elif type(theta_set) is Ball:
        p["center"].value = theta_set.center
        p["radius"].value = theta_set.radius


# ------------------------------------------------------------------------------------------------
# the losses
# ------------------------------------------------------------------------------------------------
class ConvexDataLoss(Loss):
    """f(θ) = Σ_t c_t ℓ(s_tᵀθ, y_t) + (α/2)‖θ‖² over θ ∈ R^m (single output), α > 0.

    Subclasses define the scalar loss ℓ (``_ell``, ``_dell``, ``_ddell``), the cvxpy model and the
    declared curvature. Parameters: ``states`` (n × m), ``labels`` (n,), ``alpha`` > 0, and either a
    scalar ``weight`` c > 0 applied to every sample or per-sample ``weights`` (n,) ≥ 0.
    """

    kind: str = ""

    def __init__(self, states, labels, alpha: float, weight: float = 1.0, *, weights=None):
        S = as_finite_array(states, "states")
        if S.ndim != 2:
            raise InputError(f"states must be an n × m matrix (one state per row), got shape {S.shape}")
        n, m = S.shape
        if m < 1:
            raise InputError("states must have at least one column (m ≥ 1)")
        y = as_finite_array(labels, "labels")
        if y.ndim == 2 and y.shape[1] == 1:
            y = y[:, 0]
        if y.ndim != 1 or y.shape[0] != n:
            raise InputError(
                f"labels must be a vector of n = {n} scalars (single-output θ ∈ R^m; use RidgeLoss for "
                f"multi-output policies), got shape {y.shape}")
        if weights is None:
            c = float(as_finite_array(weight, "weight", ndim=0))
            if c <= 0:
                raise InputError(f"weight c must be > 0, got {c}")
            w = np.full(n, c)
        else:
            w = as_finite_array(weights, "weights", shape=(n,))
            if np.any(w < 0):
                raise InputError("per-sample weights must be ≥ 0")
        a = float(as_finite_array(alpha, "alpha", ndim=0))
        if a <= 0:
            raise NotStronglyConvexError(
                f"alpha must be > 0 for a {type(self).__name__}: its strong convexity (Assumption 1) comes "
                f"only from the regularizer (α/2)‖θ‖², got alpha = {a}")
        self._check_labels(y)
        for arr in (S, y, w):
            arr.setflags(write=False)
        self.states, self.labels, self.weights = S, y, w
        self.alpha = a
        self.n_samples, self.dim = n, m

    @classmethod
    def on_signs(cls, states, labels, alpha: float, weight: float = 1.0, **kwargs):
        """The loss of the classification y_t = sign(u*_t) (+1 where u*_t ≥ 0) of scalar labels u*_t.

        The ``loss=`` of a :class:`~regretlab.problems.linear.LinearSystem` whose supervisor's sign is what
        a logistic or hinge learner imitates: ``LinearSystem(..., loss=LogisticLoss.on_signs)``.
        """
        u = np.asarray(labels, dtype=float).reshape(len(states), -1)
        if u.shape[1] != 1:
            raise InputError(f"{cls.__name__}.on_signs needs one label per state (p = 1), got {u.shape[1]}")
        return cls(states, np.where(u[:, 0] >= 0, 1.0, -1.0), alpha, weight, **kwargs)

    # -- hooks --------------------------------------------------------------------------------
    def _check_labels(self, y: np.ndarray) -> None:
        pass

    def _same_kind(self, other) -> bool:
        return type(other) is type(self)

    def _replace(self, states, labels, weights, alpha):
        return type(self)(states, labels, alpha, weights=weights)

    # -- numpy evaluation ---------------------------------------------------------------------
    def _theta(self, theta) -> np.ndarray:
        x = np.asarray(theta, dtype=float)
        if x.shape != (self.dim,):
            raise InputError(f"θ must be a flat vector of length m = {self.dim}, got shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise InputError("θ contains non-finite values")
        return x

    def value(self, theta) -> float:
        """f(θ) = Σ_t c_t ℓ(s_tᵀθ, y_t) + (α/2)‖θ‖²."""
        x = self._theta(theta)
        z = self.states @ x
        return float(self.weights @ self._ell(z) + 0.5 * self.alpha * (x @ x))

    def grad(self, theta) -> np.ndarray:
        """∇f(θ) = Sᵀ(c ⊙ ℓ'(Sθ)) + αθ (for the hinge loss: the subgradient with ℓ' = 0 on the kink)."""
        x = self._theta(theta)
        z = self.states @ x
        return self.states.T @ (self.weights * self._dell(z)) + self.alpha * x

    def hessian(self, theta) -> np.ndarray:
        """∇²f(θ) = Sᵀ diag(c ⊙ ℓ''(Sθ)) S + αI."""
        x = self._theta(theta)
        z = self.states @ x
        d = self.weights * self._ddell(z)
        return (self.states.T * d) @ self.states + self.alpha * np.eye(self.dim)

    # -- declared assumptions ----------------------------------------------------------------
    @cached_property
    def _weighted_gram_max(self) -> float:
        """λ_max(SᵀWS)."""
        if self.n_samples == 0:
            return 0.0
        G = (self.states.T * self.weights) @ self.states
        return float(max(np.linalg.eigvalsh(G)[-1], 0.0))

    @property
    def strong_convexity(self) -> float:
        """α_f = α (Assumption 1): the infimum over R^m of λ_min(∇²f), as the data term's curvature vanishes
        far from the data."""
        return self.alpha

    # -- algebra --------------------------------------------------------------------------------
    def with_alpha(self, alpha: float):
        """The same data term with regularization weight ``alpha`` (AOR's Tune)."""
        return self._replace(self.states, self.labels, self.weights, alpha)

    def __add__(self, other):
        """Σ f: the pooled data (per-sample weights kept, so differently weighted blocks stay exact), α's add."""
        if not isinstance(other, ConvexDataLoss) or not self._same_kind(other):
            return NotImplemented
        if other.dim != self.dim:
            raise InputError(f"cannot add {type(self).__name__}s of dimensions {self.dim} and {other.dim}")
        return self._replace(np.vstack([self.states, other.states]),
                             np.concatenate([self.labels, other.labels]),
                             np.concatenate([self.weights, other.weights]),
                             self.alpha + other.alpha)

    def __repr__(self):
        return f"{type(self).__name__}(m={self.dim}, n_samples={self.n_samples}, alpha={self.alpha})"

    # -- the cvxpy model ------------------------------------------------------------------------
    def _build_objective(self, theta, N, entry):  # pragma: no cover - interface
        """Return (objective expression, extra constraints) using Parameters stored in entry.params."""
        raise NotImplementedError

    def _assign_data(self, entry, N):  # pragma: no cover - interface
        raise NotImplementedError

    def _problem(self, theta_set: ThetaSet, N: int) -> _Problem:
        key = (self.kind, N, self.dim, _set_key(theta_set))
        with _PROBLEMS_LOCK:
            entry = _PROBLEMS.get(key)
            if entry is not None:
                _PROBLEMS.move_to_end(key)
                return entry
        import cvxpy as cp

        entry = _Problem()
        theta = cp.Variable(self.dim, name="theta")
        entry.params = {"alpha": cp.Parameter(nonneg=True, name="alpha")}
        objective, constraints = self._build_objective(theta, N, entry)
        objective = objective + entry.params["alpha"] / 2 * cp.sum_squares(theta)
        constraints = constraints + _build_set_constraints(theta, theta_set, entry)
        problem = cp.Problem(cp.Minimize(objective), constraints)
        assert problem.is_dpp(), "internal error: the cached problem must be DPP"
        entry.problem, entry.theta = problem, theta
        with _PROBLEMS_LOCK:
            _PROBLEMS[key] = entry
            while len(_PROBLEMS) > _CACHE_SIZE:
                _PROBLEMS.popitem(last=False)
        return entry

    def _padded(self, N):
        """(S, y, c) padded with zero rows / zero weights to N samples."""
        pad = N - self.n_samples
        S = np.vstack([self.states, np.zeros((pad, self.dim))]) if pad else self.states
        y = np.concatenate([self.labels, np.ones(pad)]) if pad else self.labels
        w = np.concatenate([self.weights, np.zeros(pad)]) if pad else self.weights
        return S, y, w

    def build_problem(self, theta_set: ThetaSet, *, pad: bool = False):
        """A fresh (uncached) cvxpy Problem for this loss over Θ with its parameters set (for benchmarks)."""
        import cvxpy as cp

        entry = _Problem()
        N = _bucket(self.n_samples) if pad else self.n_samples
        theta = cp.Variable(self.dim)
        entry.params = {"alpha": cp.Parameter(nonneg=True)}
        objective, constraints = self._build_objective(theta, N, entry)
        objective = objective + entry.params["alpha"] / 2 * cp.sum_squares(theta)
        constraints = constraints + _build_set_constraints(theta, theta_set, entry)
        entry.problem, entry.theta = cp.Problem(cp.Minimize(objective), constraints), theta
        self._assign_data(entry, N)
        entry.params["alpha"].value = self.alpha
        _assign_set(entry, theta_set)
        return entry.problem, theta

    def _conic_candidates(self, theta_set: ThetaSet, tried: list):
        """Solve the cached DPP problem with each solver of :data:`SOLVER_ORDER` in turn.

        Yields ``(θ, duals, solver, iterations, status)`` for every solver returning a finite point with
        status optimal or optimal_inaccurate (the caller polishes and certifies it, and stops at the first
        certified point); failures (``SolverError``, other statuses) are appended to ``tried``.
        """
        import warnings

        import cvxpy as cp

        N = _bucket(self.n_samples)
        entry = self._problem(theta_set, N)
        installed = set(cp.installed_solvers())
        with entry.lock:
            self._assign_data(entry, N)
            entry.params["alpha"].value = self.alpha
            _assign_set(entry, theta_set)
            for solver in SOLVER_ORDER:
                if solver not in installed:
                    continue
                if solver == "CLARABEL" and entry.lean and self.lean_resolve:
                    try:
                        x, status, iters = entry.lean.solve(self.lean_options(theta_set))
                    except cp.error.SolverError as exc:
                        tried.append(f"{LEAN_LABEL}: SolverError ({_short(exc)})")
                    else:
                        if np.all(np.isfinite(x)):
                            yield x, None, LEAN_LABEL, iters, status
                    # failed or not accepted by the caller: rerun through Problem.solve with the full
                    # settings (iterative refinement on), which also gives the dual variables
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", UserWarning)  # statuses are checked below
                        entry.problem.solve(solver=solver, **self.solver_options(solver))
                except cp.error.SolverError as exc:
                    tried.append(f"{solver}: SolverError ({_short(exc)})")
                    continue
                except (ValueError, ArithmeticError) as exc:  # e.g. a solver rejecting the problem's data
                    tried.append(f"{solver}: {type(exc).__name__} ({_short(exc)})")
                    continue
                status = entry.problem.status
                x = entry.theta.value
                if x is None or not np.all(np.isfinite(x)) or status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
                    tried.append(f"{solver}: status {status}" + (", no solution" if x is None else ""))
                    continue
                if solver == "CLARABEL" and entry.lean is None and status == cp.OPTIMAL:
                    entry.lean = self._make_lean(entry, np.array(x, dtype=float))
                yield np.array(x, dtype=float), self._read_duals(entry), solver, _iterations(entry.problem), status

    #: use the verified lean Clarabel re-solve (see :class:`_LeanClarabel`); ``False`` forces Problem.solve
    lean_resolve: bool = True

    def _make_lean(self, entry, x_ref):
        """Build and verify the lean re-solve once per cached problem; ``False`` when unavailable."""
        if not self.lean_resolve:
            return None
        try:
            lean = _LeanClarabel(entry, self.solver_options("CLARABEL"))
            x, status, _ = lean.solve(self.solver_options("CLARABEL"))  # same settings as x_ref
        except Exception:  # any surprise in cvxpy's internals: keep using Problem.solve
            return False
        tol = 1e-5 * (1.0 + float(np.linalg.norm(x_ref)))
        return lean if status == "optimal" and float(np.linalg.norm(x - x_ref)) <= tol else False

    def _failure(self, theta_set, tried) -> SolverFailure:
        return SolverFailure(
            f"every convex solver failed on {type(self).__name__}.argmin over {type(theta_set).__name__} "
            f"(n = {self.n_samples}, m = {self.dim}, alpha = {self.alpha}); tried: "
            + "; ".join(tried or ["no installed solver"]))

    #: per-solver overrides of :data:`SOLVER_OPTIONS` for this loss
    solver_overrides: dict = {}

    @classmethod
    def solver_options(cls, solver: str) -> dict:
        """Keyword arguments passed to ``Problem.solve`` for ``solver`` (defaults + this loss's overrides)."""
        return {**SOLVER_OPTIONS.get(solver, {}), **cls.solver_overrides.get(solver, {})}

    @classmethod
    def lean_options(cls, theta_set: ThetaSet | None = None) -> dict:
        """Clarabel settings of the lean re-solve: :meth:`solver_options`, without iterative refinement
        unless Θ is a ball.

        The first attempt only has to land where the exact polish (Newton / active set) takes over, and
        refinement costs ~30% of Clarabel's time here; with a ball's second-order cone, dropping it made
        Clarabel stop with InsufficientProgress on some instances, so it is kept there. If the attempt is
        not accepted, Clarabel runs again through ``Problem.solve`` with the full :meth:`solver_options`.
        """
        options = cls.solver_options("CLARABEL")
        if not isinstance(theta_set, Ball):
            options["iterative_refinement_enable"] = False
        return options

    def _read_duals(self, entry):
        return None if entry.margin is None else (None if entry.margin.dual_value is None
                                                  else np.array(entry.margin.dual_value, dtype=float))

    def _check_set(self, theta_set):
        if not isinstance(theta_set, ThetaSet):
            raise InputError(f"theta_set must be a Box, Ball or Free set, got {type(theta_set).__name__}")
        if theta_set.dim != self.dim:
            raise InputError(f"Θ has dimension {theta_set.dim} but the loss has m = {self.dim}")


def _short(exc) -> str:
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:160]


def _iterations(problem) -> int:
    try:
        return int(problem.solver_stats.num_iters or 0)
    except Exception:  # pragma: no cover - solver_stats is optional
        return 0


class _SmoothConvexLoss(ConvexDataLoss):
    """A smooth ConvexDataLoss: conic solve, then proximal-Newton polish to a KKT residual ≤ 1e-9.

    The conic solve only has to land in Newton's region of fast convergence, so it runs at 1e-6
    tolerances (about half of Clarabel's iterations on the exponential cones of the logistic loss);
    the polish, not the interior point, sets the final accuracy.
    """

    solver_overrides = {
        "CLARABEL": {"tol_gap_abs": 1e-6, "tol_gap_rel": 1e-6, "tol_feas": 1e-6, "tol_ktratio": 1e-5},
        "SCS": {"eps_abs": 1e-6, "eps_rel": 1e-6, "max_iters": 50_000},
        "OSQP": {"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 50_000},
    }

    def argmin(self, theta_set: ThetaSet, *, max_polish: int = 30) -> Solution:
        """θ* = argmin_{θ∈Θ} f(θ) to full precision, with a projected-gradient KKT certificate (step 1/γ).

        The conic point of the first solver that returns one is polished by proximal Newton; it is
        accepted once its KKT residual is ≤ :data:`KKT_TOLERANCE`, else the next solver is tried.
        """
        self._check_set(theta_set)
        tried: list[str] = []
        for x0, _duals, label, iters, status in self._conic_candidates(theta_set, tried):
            solver = label.split()[0]
            x, steps, residual = self._polish(theta_set, theta_set.project(x0), max_polish)
            if residual <= KKT_TOLERANCE:
                notes = list(tried)
                if status != "optimal":
                    notes.append(f"{solver}: status {status}, polished to full precision")
                elif tried:
                    notes.append(f"solved by {solver}")
                cert = Certificate(residual, f"{solver}+proximal-newton", iters + steps, None, "; ".join(notes))
                return Solution(x, self.value(x), cert)
            tried.append(f"{label}: status {status}, KKT residual {residual:.2g} after {steps} Newton steps")
        raise self._failure(theta_set, tried)

    def kkt_residual(self, theta, theta_set: ThetaSet) -> float:
        """‖θ − P_Θ(θ − ∇f(θ)/γ)‖ / max(1, ‖θ‖): zero iff θ = argmin_Θ f."""
        x = self._theta(theta)
        return projected_gradient_residual(x, self.grad(x), theta_set, self.smoothness)

    def _polish(self, theta_set, x, max_steps):
        """Proximal Newton: x⁺ = argmin_Θ f(x) + ∇f(x)ᵀ(y − x) + ½(y − x)ᵀ∇²f(x)(y − x), Armijo backtracking."""
        L = self.smoothness
        f = self.value(x)
        g = self.grad(x)
        res = projected_gradient_residual(x, g, theta_set, L)
        steps = 0
        for steps in range(1, max_steps + 1):
            if res <= 1e-15:
                steps -= 1
                break
            H = self.hessian(x)
            try:
                y, _, _ = minimize_quadratic(H, H @ x - g, theta_set)
            except TypeError:  # no exact QP solver for this kind of Θ: keep the conic point
                steps -= 1
                break
            d = y - x
            decrease = float(g @ d)  # ≤ 0 (model decrease); tiny when converged
            t = 1.0
            for _ in range(40):
                x_new = theta_set.project(x + t * d) if t < 1 else y
                f_new = self.value(x_new)
                if f_new <= f + 1e-4 * t * decrease + 4 * np.finfo(float).eps * (1 + abs(f)):
                    break
                t *= 0.5
            g_new = self.grad(x_new)
            res_new = projected_gradient_residual(x_new, g_new, theta_set, L)
            if f_new > f + 4 * np.finfo(float).eps * (1 + abs(f)) or (res_new >= res and res <= KKT_TOLERANCE):
                break  # no further progress possible at rounding level
            x, f, g, res = x_new, f_new, g_new, res_new
        return x, steps, res


class LogisticLoss(_SmoothConvexLoss):
    """Logistic regression + L2: f(θ) = Σ_t c_t log(1 + exp(−y_t s_tᵀθ)) + (α/2)‖θ‖², labels y_t ∈ {−1, +1}.

    Assumption 1 with α_f = α; Assumption 2 with γ_f = λ_max(SᵀWS)/4 + α (ℓ'' = σ(z)σ(−z) ≤ 1/4).
    Single-output θ ∈ R^m.
    """

    kind = "logistic"

    def _check_labels(self, y):
        if not np.all(np.abs(y) == 1):
            raise InputError("LogisticLoss labels must be −1 or +1")

    def _ell(self, z):
        return np.logaddexp(0.0, -self.labels * z)

    def _dell(self, z):
        return -self.labels * expit(-self.labels * z)

    def _ddell(self, z):
        s = expit(z)
        return s * (1.0 - s)

    @property
    def smoothness(self) -> float:
        """γ_f = λ_max(SᵀWS)/4 + α (Assumption 2)."""
        return 0.25 * self._weighted_gram_max + self.alpha

    def _build_objective(self, theta, N, entry):
        import cvxpy as cp

        A = cp.Parameter((N, self.dim), name="YS")  # rows y_t s_t
        w = cp.Parameter(N, nonneg=True, name="weights")
        z = cp.Variable(N, name="margin")
        entry.params.update(A=A, w=w)
        return w @ cp.logistic(-z), [z == A @ theta]

    def _assign_data(self, entry, N):
        S, y, w = self._padded(N)
        entry.params["A"].value = y[:, None] * S
        entry.params["w"].value = w


class HuberLoss(_SmoothConvexLoss):
    """Huber regression + L2: f(θ) = Σ_t c_t h_δ(s_tᵀθ − y_t) + (α/2)‖θ‖², h_δ(r) = r² (|r| ≤ δ), 2δ|r| − δ² else.

    h_δ is cvxpy's ``huber(r, δ)``: it equals the ridge loss's r² near the data and grows linearly
    beyond δ (robust to outlying supervisor labels). Assumption 1 with α_f = α; Assumption 2 with
    γ_f = 2λ_max(SᵀWS) + α. Single-output θ ∈ R^m; ``delta`` > 0.
    """

    kind = "huber"

    def __init__(self, states, labels, alpha: float, weight: float = 1.0, *, delta: float = 1.0, weights=None):
        d = float(as_finite_array(delta, "delta", ndim=0))
        if d <= 0:
            raise InputError(f"Huber delta must be > 0, got {d}")
        self.delta = d
        super().__init__(states, labels, alpha, weight, weights=weights)

    def _same_kind(self, other):
        return type(other) is type(self) and other.delta == self.delta

    def _replace(self, states, labels, weights, alpha):
        return HuberLoss(states, labels, alpha, weights=weights, delta=self.delta)

    def __add__(self, other):
        if isinstance(other, HuberLoss) and other.delta != self.delta:
            raise InputError(f"cannot add Huber losses with different delta ({self.delta} and {other.delta})")
        return super().__add__(other)

    def _ell(self, z):
        r = np.abs(z - self.labels)
        d = self.delta
        return np.where(r <= d, r * r, 2 * d * r - d * d)

    def _dell(self, z):
        return 2.0 * np.clip(z - self.labels, -self.delta, self.delta)

    def _ddell(self, z):
        """2 inside |r| ≤ δ, 0 outside (the generalized Hessian's upper choice at |r| = δ)."""
        return np.where(np.abs(z - self.labels) <= self.delta, 2.0, 0.0)

    @property
    def smoothness(self) -> float:
        """γ_f = 2λ_max(SᵀWS) + α (Assumption 2)."""
        return 2.0 * self._weighted_gram_max + self.alpha

    def _build_objective(self, theta, N, entry):
        import cvxpy as cp

        # c·h_δ(sᵀθ − y) = (cδ²)·h_1((sᵀθ − y)/δ): δ enters through the parameters, so one problem serves all δ
        A = cp.Parameter((N, self.dim), name="S_over_delta")
        b = cp.Parameter(N, name="y_over_delta")
        w = cp.Parameter(N, nonneg=True, name="weights_delta2")
        r = cp.Variable(N, name="residual")
        entry.params.update(A=A, b=b, w=w)
        return w @ cp.huber(r, 1.0), [r == A @ theta - b]

    def _assign_data(self, entry, N):
        S, y, w = self._padded(N)
        d = self.delta
        entry.params["A"].value = S / d
        entry.params["b"].value = y / d
        entry.params["w"].value = w * d * d

    def __repr__(self):
        return f"HuberLoss(m={self.dim}, n_samples={self.n_samples}, alpha={self.alpha}, delta={self.delta})"


class HingeLoss(ConvexDataLoss):
    """Soft-margin SVM: f(θ) = Σ_t c_t max(0, 1 − y_t s_tᵀθ) + (α/2)‖θ‖², labels y_t ∈ {−1, +1}.

    Assumption 1 holds with α_f = α; Assumption 2 does **not** (``smoothness`` is ``None``), so the
    γ-based results (the IG / MIG step-size conditions) are inapplicable. ``grad`` returns the
    subgradient with ℓ' = 0 on the kinks; ``hessian`` returns αI, the Hessian wherever it exists
    (everywhere off the kinks y_t s_tᵀθ = 1, where f is not twice differentiable). Single-output θ ∈ R^m.
    The certificate of :meth:`argmin` is the KKT residual of a dual-recovered subgradient (step
    1/(λ_max(SᵀWS) + α)) plus an independent Lagrangian duality gap (see the module docstring).
    """

    kind = "hinge"
    solver_overrides = {"SCS": {"eps_abs": 1e-8, "eps_rel": 1e-8, "max_iters": 100_000}}

    def _check_labels(self, y):
        if not np.all(np.abs(y) == 1):
            raise InputError("HingeLoss labels must be −1 or +1")

    def _ell(self, z):
        return np.maximum(0.0, 1.0 - self.labels * z)

    def _dell(self, z):
        return np.where(1.0 - self.labels * z > 0, -self.labels, 0.0)

    def _ddell(self, z):
        return np.zeros_like(z)

    def hessian(self, theta) -> np.ndarray:
        """αI: the Hessian of f off the kinks y_t s_tᵀθ = 1 (f is not twice differentiable on them)."""
        self._theta(theta)
        return self.alpha * np.eye(self.dim)

    @property
    def smoothness(self) -> None:
        """``None``: the hinge loss is not smooth (Assumption 2 fails), γ-based theorems do not apply."""
        return None

    @cached_property
    def _certificate_scale(self) -> float:
        return self._weighted_gram_max + self.alpha

    # -- cvxpy model: epigraph with dual variables λ of the margin constraints ------------------------
    def _build_objective(self, theta, N, entry):
        import cvxpy as cp

        A = cp.Parameter((N, self.dim), name="YS")
        w = cp.Parameter(N, nonneg=True, name="weights")
        u = cp.Variable(N, name="slack")
        margin = A @ theta + u >= 1
        entry.margin = margin
        entry.params.update(A=A, w=w)
        return w @ u, [margin, u >= 0]

    def _assign_data(self, entry, N):
        S, y, w = self._padded(N)
        entry.params["A"].value = y[:, None] * S
        entry.params["w"].value = w

    # -- certificates ---------------------------------------------------------------------------------
    @cached_property
    def _A(self) -> np.ndarray:
        return self.labels[:, None] * self.states

    def dual_bound(self, lam, theta_set: ThetaSet) -> float:
        """q(λ) = min_{θ∈Θ} Σ_t λ_t(1 − y_t s_tᵀθ) + (α/2)‖θ‖² for λ ∈ [0, c]: a lower bound on min_Θ f.

        The inner minimizer is θ_λ = P_Θ(Aᵀλ/α) (A has rows y_t s_t), so q is exact for Box, Ball and R^m.
        """
        lam = np.clip(np.asarray(lam, dtype=float), 0.0, self.weights)
        v = self._A.T @ lam
        th = theta_set.project(v / self.alpha)
        return float(lam.sum() - v @ th + 0.5 * self.alpha * (th @ th))

    def duality_gap(self, theta, lam, theta_set: ThetaSet) -> float:
        """f(θ) − q(λ) ≥ f(θ) − min_Θ f ≥ (α/2)‖θ − θ*‖² for θ ∈ Θ and any λ ∈ [0, c] (weak duality)."""
        return self.value(theta) - self.dual_bound(lam, theta_set)

    def subgradient_from_duals(self, theta, lam, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
        """(g, λ̂): λ clipped to ∂ max(0, ·) — λ̂_t = c_t where the margin 1 − y_t s_tᵀθ > tol, 0 where < −tol,
        the dual value in [0, c_t] on the kink — and g = αθ − Σ_t λ̂_t y_t s_t ∈ ∂f(θ) (up to the kink tol)."""
        x = self._theta(theta)
        margins = 1.0 - self._A @ x
        scale = tol * (1.0 + np.abs(self._A).sum(axis=1) * np.abs(x).max(initial=0.0))
        lam = np.clip(np.asarray(lam, dtype=float), 0.0, self.weights)
        lam = np.where(margins > scale, self.weights, np.where(margins < -scale, 0.0, lam))
        return self.alpha * x - self._A.T @ lam, lam

    def kkt_residual(self, theta, lam, theta_set: ThetaSet, tol: float = 1e-7) -> float:
        """‖θ − P_Θ(θ − g/L)‖/max(1, ‖θ‖) for the dual-recovered subgradient g, L = λ_max(SᵀWS) + α."""
        g, _ = self.subgradient_from_duals(theta, lam, tol)
        return projected_gradient_residual(self._theta(theta), g, theta_set, self._certificate_scale)

    def argmin(self, theta_set: ThetaSet) -> Solution:
        """θ* = argmin_Θ f (a QP), certified by a dual-subgradient KKT residual and a duality gap.

        The returned :class:`Solution` also carries ``multipliers``, the λ ∈ [0, c] of the certificate, so
        that ``kkt_residual(θ*, λ, Θ)`` and ``duality_gap(θ*, λ, Θ)`` can be re-checked independently.

        A solver's point is accepted when the active-set polish makes it exact, or when its status is
        optimal and its duality gap is ≤ 1e-7·(1 + |f|); otherwise the next solver is tried.
        """
        self._check_set(theta_set)
        tried: list[str] = []
        for x, duals, label, iters, status in self._conic_candidates(theta_set, tried):
            solver = label.split()[0]
            x = theta_set.project(x)
            lam = np.zeros(self.n_samples) if duals is None else duals[: self.n_samples]
            _, lam = self.subgradient_from_duals(x, lam, tol=1e-7)
            gap = self.duality_gap(x, lam, theta_set)
            method = solver
            polished = self._polish(theta_set, x, lam)
            if polished is not None:
                xp, lamp = polished
                gap_p = self.duality_gap(xp, lamp, theta_set)
                # the polished point satisfies the KKT conditions exactly; the gap, quadratic in the error,
                # cannot rank points closer than ~1e-8, so keep it unless its gap is clearly worse
                if gap_p <= gap + 1e-12 * (1.0 + abs(self.value(xp))):
                    x, lam, gap, method = xp, lamp, gap_p, solver + "+active-set"
            value = self.value(x)
            if polished is None and not (status == "optimal" and gap <= 1e-7 * (1.0 + abs(value))):
                tried.append(f"{label}: status {status}, duality gap {gap:.2g}, active-set polish failed")
                continue
            notes = list(tried)
            if status != "optimal":
                notes.append(f"{solver}: status {status}, polished to an exact active-set solution")
            elif tried:
                notes.append(f"solved by {solver}")
            cert = Certificate(self.kkt_residual(x, lam, theta_set), method, iters, max(gap, 0.0),
                               "; ".join(notes))
            sol = Solution(x, value, cert)
            sol.multipliers = lam  # the certifying λ ∈ [0, c]: check with kkt_residual / duality_gap
            return sol
        raise self._failure(theta_set, tried)

    def _polish(self, theta_set, x, lam, max_iter: int = 50):
        """The exact active-set polish (:meth:`_active_set`), tried from partitions read off x with kink
        tolerances 1e-6, 1e-8, 1e-4 and 1e-3 (relative) until one converges."""
        for rel in (1e-6, 1e-8, 1e-4, 1e-3):
            out = self._active_set(theta_set, x, rel, max_iter)
            if out is not None:
                return out
        return None

    def _active_set(self, theta_set, x, rel: float, max_iter: int):
        """Exact primal-dual active-set solve, started from the partition read off the conic point x.

        The samples split into margin > 0 (P, λ_t = c_t), margin = 0 (K, the kink) and margin < 0 (N,
        λ_t = 0); on a box, coordinates are free or held at a bound. For a partition, solve exactly
        min (α/2)‖θ‖² − bᵀθ s.t. y_t s_tᵀθ = 1 (t ∈ K), θ_i = bound (held i), ‖θ − c‖ ≤ r on a ball (its
        multiplier μ ≥ 0 by a monotone 1-D root search), with b = Σ_P c_t y_t s_t — a linear KKT
        system. Samples and coordinates whose multipliers or margins violate their set move (K → N if
        λ_t < 0, K → P if λ_t > c_t, P/N → K if the margin changes sign; box likewise) until the
        partition is consistent, i.e. (θ, λ) satisfy the KKT conditions exactly. Returns (θ, λ) or
        ``None`` (singular system, cycling, or no convergence).
        """
        if type(theta_set) not in (Box, Ball, Free):
            return None
        A, c, a = self._A, self.weights, self.alpha
        margins = 1.0 - A @ x
        tol = rel * (1.0 + np.abs(A).sum(axis=1) * np.abs(x).max(initial=0.0))
        state = np.where(margins > tol, 1, np.where(margins < -tol, -1, 0))  # P: 1, K: 0, N: −1
        m = self.dim
        box = type(theta_set) is Box
        bound = np.zeros(m, dtype=int)  # −1 at lower, +1 at upper, 0 free
        if box:
            lo, hi = theta_set.lower, theta_set.upper
            span = 1e-7 * (1.0 + np.abs(hi - lo))
            bound[x <= lo + span] = -1
            bound[(x >= hi - span) & (bound == 0)] = 1
        seen = set()
        slack_c = 1e-12 * (1.0 + c)
        for _ in range(max_iter):
            key = (state.tobytes(), bound.tobytes())
            if key in seen:
                return None
            seen.add(key)
            try:
                theta, nu = self._partition_solve(theta_set, state, bound)
            except (np.linalg.LinAlgError, ValueError, RuntimeError):
                return None
            if not (np.all(np.isfinite(theta)) and np.all(np.isfinite(nu))):
                return None
            new_margins = 1.0 - A @ theta
            mscale = 1e-13 * (1.0 + np.abs(A).sum(axis=1) * np.abs(theta).max(initial=0.0))
            lam = np.where(state == 1, c, 0.0)
            kink = state == 0
            lam[kink] = nu
            new_state = state.copy()
            new_state[kink & (lam < -slack_c)] = -1
            new_state[kink & (lam > c + slack_c)] = 1
            new_state[(state == 1) & (new_margins < -mscale)] = 0
            new_state[(state == -1) & (new_margins > mscale)] = 0
            new_bound = bound.copy()
            if box:
                g = a * theta - A.T @ np.clip(lam, 0.0, c)
                gscale = 1e-12 * (1.0 + np.abs(A.T @ c) + a * np.abs(theta))
                new_bound[(bound == -1) & (g < -gscale)] = 0
                new_bound[(bound == 1) & (g > gscale)] = 0
                new_bound[(bound == 0) & (theta < lo)] = -1
                new_bound[(bound == 0) & (theta > hi)] = 1
            if np.array_equal(new_state, state) and np.array_equal(new_bound, bound):
                if box:
                    theta = np.clip(theta, lo, hi)
                return theta, np.clip(lam, 0.0, c)
            state, bound = new_state, new_bound
        return None

    def _partition_solve(self, theta_set, state, bound):
        """(θ, ν) solving the equality-constrained KKT system of one partition (see :meth:`_polish`)."""
        A, c, a = self._A, self.weights, self.alpha
        pos, kink = state == 1, state == 0
        free = bound == 0
        fixed_vals = np.zeros(self.dim)
        if type(theta_set) is Box:
            fixed_vals[bound == -1] = theta_set.lower[bound == -1]
            fixed_vals[bound == 1] = theta_set.upper[bound == 1]
        b = A[pos].T @ c[pos]
        AK = A[kink]
        k, nf = AK.shape[0], int(free.sum())

        def solve(mu=0.0, center=None):
            # (α + μ)θ_F − A_KFᵀν = b_F + μ c_F ;  A_KF θ_F = 1 − A_KB θ_B
            M = np.zeros((nf + k, nf + k))
            M[:nf, :nf] = (a + mu) * np.eye(nf)
            M[:nf, nf:] = -AK[:, free].T
            M[nf:, :nf] = AK[:, free]
            top = b[free] + (mu * center[free] if center is not None else 0.0)
            rhs = np.concatenate([top, 1.0 - AK[:, ~free] @ fixed_vals[~free]])
            sol = np.linalg.solve(M, rhs)
            theta = fixed_vals.copy()
            theta[free] = sol[:nf]
            return theta, sol[nf:]

        theta, nu = solve()
        if type(theta_set) is Ball and np.linalg.norm(theta - theta_set.center) > theta_set.radius:
            from scipy.optimize import brentq

            cen, r = theta_set.center, theta_set.radius
            phi = lambda mu: float(np.linalg.norm(solve(mu, cen)[0] - cen)) - r  # decreasing in μ
            hi = 1.0
            while phi(hi) > 0:
                hi *= 4.0
                if hi > 1e300:
                    raise ValueError("no ball multiplier found")
            mu = brentq(phi, 0.0, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)
            theta, nu = solve(mu, cen)
            theta = cen + (theta - cen) * (r / np.linalg.norm(theta - cen))
        return theta, nu
