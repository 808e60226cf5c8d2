"""Linear systems with Gaussian noise: the exact moment recursion, sampled rollouts and their bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from regretlab.errors import ConfigError, InputError, RolloutOverflowError
from regretlab.losses.ridge import RidgeLoss
from regretlab.problems.linear import LinearSystem
from regretlab.problems.noise import GaussianNoise, moment_steps, sample_bytes
from regretlab.problems.sampled_loss import SAMPLED_ROOT_RCOND
from regretlab.sampling import Sampling
from regretlab.sets import Box
from regretlab.testing.strategies import random_system


def noisy(system: LinearSystem, W=None, s1_cov=None, **kwargs) -> LinearSystem:
    """The same system with noise (and possibly other keywords replaced)."""
    args = dict(k=system.k, alpha=system.alpha, reduction=system.reduction, theta_set=system.theta_set,
                theta1=system.theta1, W=W, s1_cov=s1_cov)
    args.update(kwargs)
    return LinearSystem(system.A, system.B, system.K, system.s1, system.steps, **args)


def random_psd(rng, m, scale):
    X = rng.normal(size=(m, m))
    return scale * (X @ X.T) / m


@pytest.fixture
def system():
    rng = np.random.default_rng(3)
    base = random_system(rng, 2, 1, kind="stable", steps=12)
    return noisy(base, W=random_psd(rng, 2, 0.05), s1_cov=random_psd(rng, 2, 0.2))


def virtual_trajectory_stats(system: LinearSystem, theta_gen):
    """E[G], E[C], E[κ] by an independent route: the noise as deterministic 'virtual' trajectories.

    s_t = M^{t−1}s_1 + L_1-part + Σ_{τ<t} M^{t−1−τ} w_τ, so E Σ_t s_t s_tᵀ = Σ_t x_t x_tᵀ (x_t = M^{t−1}s̄_1)
    + Σ_t M^{t−1}Σ_1M^{t−1ᵀ} + Σ_{τ=1}^{N−1} Σ_{j=0}^{N−1−τ} M^j W M^jᵀ — each term rolled out with ``states``
    from a column of a factor, the deterministic fast path, never the moment recursion.
    """
    c, N, K, k = system.weight, system.steps, system.K, system.k
    mean = system.states(theta_gen)

    def rolled(column, length):
        probe = LinearSystem(system.A, system.B, system.K, column, length, theta_set=None)
        return probe.states(theta_gen)

    def factor(X):
        lam, Q = np.linalg.eigh(X)
        return Q * np.sqrt(np.clip(lam, 0, None))

    G = mean.T @ mean
    C = mean.T @ (mean @ K.T + k)
    const = float(np.sum((mean @ K.T + k) ** 2))
    zero_mean = [rolled(col, N) for col in factor(system.noise.s1_cov).T]
    for tau in range(1, N):
        zero_mean += [rolled(col, N - tau) for col in factor(system.noise.W).T]
    for X in zero_mean:
        G += X.T @ X
        C += X.T @ (X @ K.T)
        const += float(np.sum((X @ K.T) ** 2))
    return c * G, c * C, c * const


@pytest.mark.parametrize("m", [2, 9])  # doubling of the affine (vec P, μ, 1) recursion, and step by step
def test_moment_recursion_equals_the_virtual_trajectory_closed_form(m):
    rng = np.random.default_rng(3)
    system = noisy(random_system(rng, m, 1, kind="stable", steps=12), W=random_psd(rng, m, 0.05),
                   s1_cov=random_psd(rng, m, 0.2))
    theta = system.theta_set.project(system.theta1 + 0.1)
    stats = system.expected_stats(theta)
    G, C, const = virtual_trajectory_stats(system, theta)
    np.testing.assert_allclose(stats.gram, G, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(stats.cross, C, rtol=1e-12, atol=1e-14)
    assert stats.const == pytest.approx(const, rel=1e-12)
    mu, P = system.moments(theta)
    np.testing.assert_allclose(system.weight * P.sum(axis=0), stats.gram, rtol=1e-13)
    np.testing.assert_allclose(mu, system.states(theta), rtol=1e-13, atol=1e-15)
    mu_loop, P_loop = moment_steps(system.closed_loop(theta), system.s1, system.noise, system.steps)
    np.testing.assert_allclose(P_loop, P, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(mu_loop, mu, rtol=1e-12, atol=1e-15)


def test_moment_recursion_against_monte_carlo_within_the_clt_tolerance(system):
    """The mean of many sampled statistics lies within 5 standard errors of the exact expectation."""
    theta = system.theta1
    M = 20_000
    S = system.sample_states(theta, M, np.random.default_rng(11))  # (N, M, m)
    U = S @ system.K.T + system.k
    c = system.weight
    per_G = c * np.einsum("tia,tib->iab", S, S)
    per_C = c * np.einsum("tia,tiq->iaq", S, U)
    per_k = c * np.einsum("tiq,tiq->i", U, U)
    exact = system.expected_stats(theta)
    for samples, value in ((per_G, exact.gram), (per_C, exact.cross), (per_k, exact.const)):
        mean = samples.mean(axis=0)
        stderr = samples.std(axis=0, ddof=1) / np.sqrt(M)
        z = np.abs(mean - value) / stderr
        assert np.all(z < 5.0), z
    # the sampled loss is the average of these: its statistics equal the per-trajectory means
    loss = system.sample_loss(theta, trajectories=M, rng=np.random.default_rng(11))
    np.testing.assert_allclose(loss.stats.gram, per_G.mean(axis=0), rtol=1e-10)
    np.testing.assert_allclose(loss.stats.cross, per_C.mean(axis=0), rtol=1e-10, atol=1e-14)


def test_zero_noise_reproduces_the_deterministic_system_bit_for_bit():
    rng = np.random.default_rng(5)
    base = random_system(rng, 2, 2, kind="unstable", steps=15)
    zero = noisy(base, W=np.zeros((2, 2)), s1_cov=np.zeros((2, 2)))
    assert not zero.noisy and zero.to_dict() == base.to_dict()
    for theta in (base.theta1, base.theta_set.project(base.theta1 + 0.3)):
        a, b = base.loss_at(theta), zero.loss_at(theta)
        assert np.array_equal(a.H, b.H) and np.array_equal(a.b, b.b) and a.stats.const == b.stats.const
        # and the moment recursion itself agrees with the rollout to rounding
        m = zero.expected_stats(theta)
        np.testing.assert_allclose(m.gram, a.stats.gram, rtol=1e-12)
        np.testing.assert_allclose(m.cross, a.stats.cross, rtol=1e-12, atol=1e-15)
        assert m.const == pytest.approx(a.stats.const, rel=1e-12)
        # sampled rollouts of a noiseless system are the rollout itself
        sampled = zero.sample_loss(theta, trajectories=3, rng=0)
        np.testing.assert_allclose(sampled.H, a.H, rtol=1e-12)


def test_sampled_losses_reproducible_by_seed_and_different_across_seeds(system):
    theta = system.theta1
    a = system.sample_loss(theta, trajectories=7, rng=np.random.default_rng(1))
    b = system.sample_loss(theta, trajectories=7, rng=np.random.default_rng(1))
    c = system.sample_loss(theta, trajectories=7, rng=np.random.default_rng(2))
    assert np.array_equal(a.H, b.H) and np.array_equal(a.b, b.b) and a.stats.const == b.stats.const
    assert not np.allclose(a.H, c.H)
    whole, parts = system.sample_loss_groups(theta, trajectories=7, rng=np.random.default_rng(1), groups=2)
    assert np.array_equal(whole.H, a.H) and whole.stats.const == a.stats.const
    sizes = [3, 4]
    pooled = sum(n * p.stats.gram for n, p in zip(sizes, parts)) / 7
    np.testing.assert_allclose(pooled, a.stats.gram, rtol=1e-12)
    with pytest.raises(InputError, match="groups"):
        system.sample_loss_groups(theta, trajectories=3, rng=0, groups=4)


def test_the_noise_draws_do_not_depend_on_theta_common_random_numbers(system):
    """w_t = s_{t+1} − M s_t is the same for two policies rolled out from the same generator state."""
    th1, th2 = system.theta1, system.theta_set.project(system.theta1 - 0.2)
    noise = []
    for th in (th1, th2):
        S = system.sample_states(th, 4, np.random.default_rng(9))
        M = system.closed_loop(th)
        noise.append((S[0], S[1:] - S[:-1] @ M.T))
    np.testing.assert_allclose(noise[0][0], noise[1][0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(noise[0][1], noise[1][1], rtol=0, atol=1e-12)


def test_sampled_states_equal_the_closed_form_sum_of_propagated_noise(system):
    """s_t = M^{t−1}(s̄_1 + L_1 z_1) + Σ_{2≤j≤t} M^{t−j} L_W z_j, by matrix powers (no recursion), to rounding."""
    theta = system.theta1
    draws = system.draw_noise(5, np.random.default_rng(4))
    S = system.sample_states(theta, draws=draws)
    M = system.closed_loop(theta)
    e = np.concatenate([(system.s1 + draws[0] @ system.noise.s1_factor.T)[None],
                        draws[1:] @ system.noise.W_factor.T])  # e_1 = s_1, e_j = w_{j−1}
    for t in range(system.steps):
        closed = sum(e[j] @ np.linalg.matrix_power(M, t - j).T for j in range(t + 1))
        np.testing.assert_allclose(S[t], closed, rtol=1e-11, atol=1e-13)
    np.testing.assert_array_equal(S, system.sample_states(theta, 5, np.random.default_rng(4)))
    with pytest.raises(InputError, match="shape"):
        system.sample_states(theta, draws=draws[:, :, :1])


def test_policies_rolled_out_together_are_bit_identical_to_each_alone(system):
    """sample_losses([θ'_1, θ'_2]) on shared draws (a sampled run's CRN pair) = sample_loss of each, bit for bit."""
    th1, th2 = system.theta1, system.theta_set.project(system.theta1 - 0.2)
    draws = system.draw_noise(6, np.random.default_rng(8))
    pair = system.sample_losses([th1, th2], 0.3, draws=draws)
    for theta, together in zip((th1, th2), pair):
        alone = system.sample_loss(theta, 0.3, draws=draws)
        assert np.array_equal(together.H, alone.H) and np.array_equal(together.b, alone.b)
        assert together.stats.const == alone.stats.const and np.array_equal(together.stats.root, alone.stats.root)
    assert not np.array_equal(pair[0].H, pair[1].H)
    states = system.sample_states(th2, draws=draws)
    assert np.array_equal(system._rollouts([th1, th2], None, None, draws)[:, 1], states)


@pytest.mark.parametrize("degenerate", [False, True])
def test_sampled_loss_values_equal_the_qr_of_the_data(system, degenerate):
    """f̂'s statistics and square root (from its moment matrix, or a QR of the data when that is ill conditioned)
    give the values and regrets of the loss built from the sampled states and labels themselves."""
    if degenerate:  # every state on the line R·e_1: the (m + 1)² moment matrix is singular, the QR path is taken
        system = LinearSystem([[0.9, 0.0], [0.0, 0.5]], [[0.1], [0.0]], [[-0.4, 0.3]], [1.0, 0.0], 12, k=[0.2],
                              W=[[0.01, 0.0], [0.0, 0.0]], s1_cov=[[0.1, 0.0], [0.0, 0.0]])
    theta = system.theta1 + 0.1
    draws = system.draw_noise(9, np.random.default_rng(2))
    loss = system.sample_loss(theta, 0.2, draws=draws)
    X = system.sample_states(theta, draws=draws).reshape(-1, system.m)
    direct = RidgeLoss.from_data(X, system.labels(X), 0.2, system.weight / 9)  # QR of the data
    assert np.array_equal(loss.stats.gram, direct.stats.gram)
    np.testing.assert_allclose(loss.stats.cross, direct.stats.cross, rtol=1e-12, atol=1e-15)
    assert loss.stats.const == pytest.approx(direct.stats.const, rel=1e-12)
    sol = loss.argmin(system.theta_set)
    for at in (theta, sol.theta, theta + 0.5):
        assert loss.value(at) == pytest.approx(direct.value(at), rel=1e-11)
        assert loss.excess(at, sol) == pytest.approx(direct.excess(at, sol), rel=1e-9, abs=1e-15)
    sum_s, sum_ss = X.sum(axis=0), X.T @ X
    fallback = system._moment_root(sum_s, sum_ss, len(X), system.weight / 9, SAMPLED_ROOT_RCOND) is None
    assert fallback == degenerate


def test_iteration_streams_are_seed_sequence_children():
    s = Sampling(5, seed=42)
    children = np.random.SeedSequence(42).spawn(3)
    for n in (1, 3):
        assert np.array_equal(s.generator(n).random(4), np.random.default_rng(children[n - 1]).random(4))
    first, second = s.spawn(2)
    assert first.generator(1).random() != second.generator(1).random() != s.generator(1).random()
    again = Sampling(5, seed=42).spawn(2)[1]
    assert second.generator(2).random() == again.generator(2).random()


def test_noise_makes_G_positive_definite_where_the_deterministic_G_is_singular():
    """A 2-state system whose rollout stays on the first axis: G(θ') is singular without noise, so with
    α = 0 Assumption 1 fails; process noise W ≻ 0 makes G ⪰ c(N − 1)W ≻ 0 at every θ'."""
    A, B, K = [[0.9, 0.0], [0.0, 0.5]], [[1.0], [0.0]], [[-0.4, 0.0]]
    box = Box([-0.8, -0.5], [0.0, 0.5])
    det = LinearSystem(A, B, K, [1.0, 0.0], 10, alpha=0.0, theta_set=box, theta1=[-0.3, 0.0])
    W = np.diag([0.0, 0.01])
    sto = noisy(det, W=W)
    for theta in box.vertices():
        assert np.linalg.eigvalsh(det.loss_at(theta).stats.gram)[0] == pytest.approx(0.0, abs=1e-15)
        assert det.loss_at(theta).strong_convexity == pytest.approx(0.0, abs=1e-14)
        lam = np.linalg.eigvalsh(sto.loss_at(theta).stats.gram)[0]
        assert lam >= sto.weight * (sto.steps - 1) * 0.01 * (1 - 1e-12)


def test_noise_moves_the_best_response():
    rng = np.random.default_rng(8)
    base = random_system(rng, 2, 1, kind="stable", steps=10)
    sto = noisy(base, W=0.2 * np.eye(2))
    F_det = base.loss_at(base.theta1).argmin(base.theta_set).theta
    F_sto = sto.loss_at(base.theta1).argmin(base.theta_set).theta
    assert np.linalg.norm(F_det - F_sto) > 1e-3


def test_from_noisy_statespace_uses_G_QN_Gt():
    import control

    plant = control.ss([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], np.eye(2), np.zeros((2, 1)), dt=0.1)
    G = np.array([[0.0], [1.0]])
    sys = LinearSystem.from_noisy_statespace(plant, [[-3.0, -2.5]], [1.0, 0.0], 20, noise_input=G,
                                             noise_cov=[[0.04]], s1_cov=0.01 * np.eye(2))
    np.testing.assert_allclose(sys.noise.W, G @ [[0.04]] @ G.T)
    np.testing.assert_allclose(sys.noise.s1_cov, 0.01 * np.eye(2))
    with pytest.raises(InputError, match="noise_cov"):
        LinearSystem.from_noisy_statespace(plant, [[-3.0, -2.5]], [1.0, 0.0], 20, noise_input=G,
                                           noise_cov=[[-1.0]])


def test_unstable_noisy_rollout_raises_overflow():
    sys = LinearSystem([[3.0]], [[1.0]], [[-1.0]], [1.0], 400, W=[[0.1]])
    with pytest.raises(RolloutOverflowError, match="second moments"):
        sys.loss_at([0.0])
    with pytest.raises(RolloutOverflowError, match="sampled states"):
        sys.sample_loss([0.0], trajectories=2, rng=0)


# -- bad input -----------------------------------------------------------------------------------
@pytest.mark.parametrize("key", ["W", "s1_cov"])
@pytest.mark.parametrize("value, message", [
    ([[1.0, 0.5], [0.0, 1.0]], "symmetric"),
    ([[1.0, 0.0], [0.0, -0.25]], "smallest eigenvalue is -0.25"),
    ([[1.0, 0.0]], "2 × 2"),
    ([[1.0, float("nan")], [float("nan"), 1.0]], "non-finite"),
    ("abc", "numeric"),
])
def test_bad_covariances_are_refused_with_the_key_named(key, value, message):
    with pytest.raises(InputError, match=message) as info:
        LinearSystem(np.eye(2), [[0.0], [1.0]], [[-1.0, -1.0]], [1.0, 0.0], 5, **{key: value})
    assert key in str(info.value)


@pytest.mark.parametrize("trajectories, seed, message", [
    (0, 0, "≥ 1"), (2.5, 0, "integer"), (True, 0, "integer"), ("3", 0, "integer"), (3, -1, "seed must be ≥ 0"),
    (3, 1.5, "integer"),
])
def test_bad_sampling_is_refused(trajectories, seed, message):
    with pytest.raises(InputError, match=message):
        Sampling(trajectories, seed)


def test_sampling_without_noise_warns():
    with pytest.warns(UserWarning, match="without noise"):
        LinearSystem([[0.5]], [[1.0]], [[-0.2]], [1.0], 5, sampling=Sampling(4, 0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        LinearSystem([[0.5]], [[1.0]], [[-0.2]], [1.0], 5, W=[[0.1]], sampling={"trajectories": 4, "seed": 0})


def test_too_many_samples_are_refused_before_allocating():
    sys = LinearSystem([[0.5]], [[1.0]], [[-0.2]], [1.0], 1000, W=[[0.1]])
    M = 10 ** 9
    assert sample_bytes(M, 1000, 1) > 2 ** 40
    with pytest.raises(InputError, match=r"needs about .* GiB"):
        sys.sample_loss([0.0], trajectories=M, rng=0)
    with pytest.raises(InputError, match=r"GiB"):
        LinearSystem([[0.5]], [[1.0]], [[-0.2]], [1.0], 1000, W=[[0.1]], sampling=Sampling(M, 0))


def test_gaussian_noise_defaults_to_zero():
    z = GaussianNoise.from_values(3)
    assert z.is_zero and z.W.shape == (3, 3)
    assert not GaussianNoise.from_values(3, s1_cov=np.eye(3)).is_zero


# -- the system file -----------------------------------------------------------------------------
NOISE_TOML = """
[noise]
W = [[0.02, 0.0], [0.0, 0.02]]
s1_cov = [[0.1, 0.0], [0.0, 0.1]]

[sampling]
trajectories = 10
seed = 3
"""


def test_system_file_with_noise_and_sampling(example_toml):
    from regretlab.config import load_system

    example_toml.write_text(example_toml.read_text() + NOISE_TOML)
    sys = load_system(example_toml)
    assert sys.noisy and sys.sampling == Sampling(10, 3)
    np.testing.assert_array_equal(sys.noise.W, 0.02 * np.eye(2))
    doc = sys.to_dict()
    assert doc["noise"]["s1_cov"] == [[0.1, 0.0], [0.0, 0.1]] and doc["sampling"] == {"trajectories": 10, "seed": 3}


@pytest.mark.parametrize("edit, message", [
    (("W = [[0.02, 0.0], [0.0, 0.02]]", "W = [[0.02, 0.0], [0.0, -0.02]]"), r"\[noise\] W .*smallest eigenvalue is -0.02"),
    (("s1_cov = [[0.1, 0.0], [0.0, 0.1]]", "s1_cov = [0.1, 0.1]"), r"\[noise\] s1_cov must be an m × m"),
    (("trajectories = 10", "trajectories = 10.0"), r"\[sampling\] trajectories \(M\) must be an integer"),
    (("trajectories = 10", "trajectories = 0"), r"\[sampling\] trajectories \(M\) must be ≥ 1"),
    (("seed = 3", "seed = -3"), r"\[sampling\] seed must be ≥ 0"),
    (("seed = 3", "seeds = 3"), r"unknown key\(s\) \['seeds'\] in \[sampling\]"),
    (("trajectories = 10\n", ""), r"missing key\(s\) \['trajectories'\] in \[sampling\]"),
    (("[noise]", "[noises]"), r"unknown table"),
])
def test_bad_noise_and_sampling_tables(example_toml, edit, message):
    from regretlab.config import load_system

    example_toml.write_text(example_toml.read_text() + NOISE_TOML.replace(*edit))
    with pytest.raises(ConfigError, match=message):
        load_system(example_toml)


def test_cli_exit_status_2_on_bad_noise(example_toml, capsys):
    from regretlab.cli import main

    example_toml.write_text(example_toml.read_text() + NOISE_TOML.replace("0.0, 0.02]]", "0.0, -0.5]]"))
    assert main(["run", str(example_toml), "--iterations", "2", "--json"]) == 2
    err = capsys.readouterr()
    assert "smallest eigenvalue is -0.5" in err.err and err.out == ""
