"""Random linear systems, sets Θ and convex losses for property tests — hypothesis strategies.

:func:`random_system` draws (A, B, K) and a :class:`LinearSystem` deterministically from a numpy
``Generator``: A with a prescribed spectral radius (stable < 1 or unstable > 1), B generic, and an LQR
supervisor K = −(R + BᵀPB)⁻¹BᵀPA (stabilizing; :func:`~regretlab.problems.linear.lqr_supervisor`), Θ a box (or a
ball) around the supervisor's gain θ_sup = Kᵀ. The hypothesis strategies wrap it (hypothesis draws
the sizes, the kind and a seed), so users can test their own claims the same way:

    from hypothesis import given
    from regretlab.testing.strategies import linear_systems

    @given(linear_systems(max_dim=4, kinds=("stable",)))
    def test_my_claim(system): ...

``kinds``: "stable" (ρ(A) < 1), "unstable" (ρ(A) > 1, Θ may contain unstable closed loops) and
"regularized" (a large ridge weight, where the theorems' conditions tend to hold).

:func:`theta_sets` and :func:`convex_losses` draw sets Θ and the logistic, Huber and hinge losses from
arrays (``hypothesis.extra.numpy``), e.g. with the conformance suite:

    @given(convex_losses(), st.integers(0, 100))
    def test_my_loss_claim(loss, seed):
        check_loss(loss, seed=seed)
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..problems.linear import LinearSystem, lqr_supervisor
from ..sets import Ball, Box

KINDS = ("stable", "unstable", "regularized")


def matrix_with_radius(rng, m: int, radius: float) -> np.ndarray:
    """A random m × m matrix scaled to spectral radius ``radius``."""
    A = rng.normal(size=(m, m))
    rho = float(np.max(np.abs(np.linalg.eigvals(A))))
    return A * (radius / rho) if rho > 0 else np.eye(m) * radius


def random_abk(rng, m: int, p: int, kind: str = "stable") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, K): ρ(A) ∈ [0.3, 0.95] ("stable", "regularized") or [1.02, 1.25] ("unstable"), LQR K."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    radius = rng.uniform(1.02, 1.25) if kind == "unstable" else rng.uniform(0.3, 0.95)
    A = matrix_with_radius(rng, m, radius)
    B = rng.normal(size=(m, p)) * 0.5
    try:
        K = lqr_supervisor(A, B)
    except InputError:
        K = -0.1 * rng.normal(size=(p, m))
    return A, B, K


def random_system(rng, m: int = 1, p: int = 1, kind: str = "stable", steps: int | None = None,
                  alpha: float | None = None, width: float | None = None, set_kind: str = "box",
                  reduction: str = "mean", offset: bool = True, noise: float = 0.0) -> LinearSystem:
    """A random :class:`LinearSystem` with Θ = box (or ball) of half-width ``width`` around θ_sup = Kᵀ.

    Defaults: N ∈ [5, 30]; ridge weight log-uniform in [0.02, 2] (in [20, 200] for "regularized");
    width ∈ [0.05, 0.4]·(1 + |θ_sup|); θ₁ uniform in Θ; k ~ 0.1·N(0, I) when ``offset``. ``noise`` > 0
    adds Gaussian noise (docs/system-format.md, ``[noise]``): W = noise·LLᵀ/m and s1_cov = noise·L₁L₁ᵀ/m with
    L, L₁ standard normal m × m (drawn after everything else, so the noiseless part is unchanged).
    """
    A, B, K = random_abk(rng, m, p, kind)
    steps = int(rng.integers(5, 31)) if steps is None else steps
    if alpha is None:
        alpha = float(np.exp(rng.uniform(np.log(20), np.log(200)))) if kind == "regularized" \
            else float(np.exp(rng.uniform(np.log(0.02), np.log(2.0))))
    theta_sup = K.T.ravel()
    d = m * p
    half = (rng.uniform(0.05, 0.4) if width is None else width) * (1 + np.abs(theta_sup))
    s1 = rng.normal(size=m)
    k = 0.1 * rng.normal(size=p) if offset else np.zeros(p)
    if set_kind == "box":
        ts = Box(theta_sup - half, theta_sup + half)
        theta1 = ts.lower + rng.random(d) * (ts.upper - ts.lower)
    elif set_kind == "ball":
        r = float(np.min(half))
        ts = Ball(theta_sup, r)
        u = rng.normal(size=d)
        theta1 = theta_sup + r * rng.random() * u / np.linalg.norm(u)
    else:
        raise ValueError(f"set_kind must be 'box' or 'ball', got {set_kind!r}")
    W = s1_cov = None
    if noise > 0:
        L, L1 = rng.normal(size=(2, m, m))
        W, s1_cov = noise * L @ L.T / m, noise * L1 @ L1.T / m
    return LinearSystem(A, B, K, s1, steps, k=k, alpha=alpha, reduction=reduction, theta_set=ts, theta1=theta1,
                        W=W, s1_cov=s1_cov)


def dims(max_dim: int = 6):
    """Pairs (m, p) with m·p ≤ max_dim."""
    return [(m, p) for m in range(1, max_dim + 1) for p in range(1, max_dim + 1) if m * p <= max_dim]


# -- hypothesis strategies (hypothesis is imported lazily: it is a test dependency) -------------
def abk_triples(max_m: int = 4, max_p: int = 2, kinds=KINDS):
    """Strategy of (A, B, K) triples (see :func:`random_abk`)."""
    from hypothesis import strategies as st

    return st.tuples(st.integers(1, max_m), st.integers(1, max_p), st.sampled_from(list(kinds)),
                     st.integers(0, 2 ** 32 - 1)).map(
        lambda t: random_abk(np.random.default_rng(t[3]), t[0], t[1], t[2]))


def linear_systems(max_dim: int = 6, kinds=KINDS, set_kinds=("box",), max_steps: int = 30, **kwargs):
    """Strategy of :class:`LinearSystem` from scalar (d = 1) to d = ``max_dim`` (see :func:`random_system`)."""
    from hypothesis import strategies as st

    pairs = dims(max_dim)

    def build(t):
        (m, p), kind, set_kind, steps, seed = t
        return random_system(np.random.default_rng(seed), m, p, kind=kind, steps=steps, set_kind=set_kind, **kwargs)

    return st.tuples(st.sampled_from(pairs), st.sampled_from(list(kinds)), st.sampled_from(list(set_kinds)),
                     st.integers(2, max_steps), st.integers(0, 2 ** 32 - 1)).map(build)


def scalar_systems(kinds=KINDS, **kwargs):
    """Strategy of scalar systems (m = p = 1)."""
    return linear_systems(max_dim=1, kinds=kinds, **kwargs)


def points_in(theta_set, n: int):
    """Strategy of ``n`` points of a box or ball Θ as an (n, d) array, drawn with
    ``hypothesis.extra.numpy`` (coordinates in the unit cube mapped onto Θ), so that shrinking works."""
    from hypothesis import strategies as st
    from hypothesis.extra import numpy as hnp

    d = theta_set.dim
    unit = hnp.arrays(np.float64, (n, d), elements=st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False))
    if isinstance(theta_set, Box):
        return unit.map(lambda u: theta_set.lower + u * (theta_set.upper - theta_set.lower))
    if isinstance(theta_set, Ball):
        # the cube [−1, 1]^d scaled into the ball of the same centre: θ = c + r u/√d, u ∈ [−1, 1]^d
        return unit.map(lambda u: theta_set.center + theta_set.radius * (2 * u - 1) / np.sqrt(d))
    raise TypeError(f"points_in needs a box or a ball, got {type(theta_set).__name__}")


def _finite(low: float, high: float):
    from hypothesis import strategies as st

    return st.floats(low, high, allow_nan=False, allow_infinity=False, allow_subnormal=False)


def theta_sets(dim: int, kinds=("free", "box", "ball")):
    """Strategy of Θ ⊂ R^dim: all of R^dim, a box (lower bound and widths drawn as arrays) or a ball.

    Parameters
    ----------
    dim : int
        The dimension d of Θ.
    kinds : sequence of str, default ("free", "box", "ball")
        Which kinds of set to draw.

    Returns
    -------
    hypothesis.strategies.SearchStrategy
        Of :class:`~regretlab.sets.Free`, :class:`~regretlab.sets.Box` and :class:`~regretlab.sets.Ball`.
    """
    from hypothesis import strategies as st
    from hypothesis.extra import numpy as hnp

    from ..sets import Free

    def vector(low, high):
        return hnp.arrays(np.float64, dim, elements=_finite(low, high))

    options = {
        "free": st.just(Free(dim)),
        "box": st.tuples(vector(-1.5, 0.2), vector(0.1, 1.5)).map(lambda t: Box(t[0], t[0] + t[1])),
        "ball": st.tuples(vector(-0.5, 0.5), _finite(0.1, 1.5)).map(lambda t: Ball(t[0], t[1])),
    }
    return st.one_of(*(options[kind] for kind in kinds))


def convex_losses(kinds=("logistic", "huber", "hinge"), max_samples: int = 14, max_dim: int = 4):
    """Strategy of the convex losses of :mod:`regretlab.losses.convex` with drawn data arrays.

    States S (n × m, entries in [−3, 3]), labels (±1 for the logistic and hinge losses, in [−5, 5] for
    Huber), α ∈ [0.02, 5], δ ∈ [0.2, 3] (Huber), and either one weight c ∈ {1/n, 0.3, 1} or per-sample
    weights c_t ∈ [0, 2] — all drawn with ``hypothesis.extra.numpy``, so that failures shrink.

    Parameters
    ----------
    kinds : sequence of str, default ("logistic", "huber", "hinge")
        Which losses to draw.
    max_samples : int, default 14
        The largest n.
    max_dim : int, default 4
        The largest m.

    Returns
    -------
    hypothesis.strategies.SearchStrategy
        Of :class:`~regretlab.losses.convex.LogisticLoss`, :class:`~regretlab.losses.convex.HuberLoss`
        and :class:`~regretlab.losses.convex.HingeLoss`.
    """
    from hypothesis import strategies as st
    from hypothesis.extra import numpy as hnp

    from ..losses.convex import HingeLoss, HuberLoss, LogisticLoss

    @st.composite
    def build(draw):
        kind = draw(st.sampled_from(list(kinds)))
        n, m = draw(st.integers(1, max_samples)), draw(st.integers(1, max_dim))
        S = draw(hnp.arrays(np.float64, (n, m), elements=_finite(-3.0, 3.0)))
        alpha = draw(_finite(0.02, 5.0))
        weighting = draw(st.one_of(st.sampled_from([1.0 / n, 0.3, 1.0]),
                                   hnp.arrays(np.float64, n, elements=_finite(0.0, 2.0))))
        weights = {"weights": weighting} if isinstance(weighting, np.ndarray) else {"weight": weighting}
        if kind == "huber":
            y = draw(hnp.arrays(np.float64, n, elements=_finite(-5.0, 5.0)))
            return HuberLoss(S, y, alpha, delta=draw(_finite(0.2, 3.0)), **weights)
        y = draw(hnp.arrays(np.float64, n, elements=st.sampled_from([-1.0, 1.0])))
        return (LogisticLoss if kind == "logistic" else HingeLoss)(S, y, alpha, **weights)

    return build()
