"""Error bars for correlated series: known autocorrelation times and a known transient."""
import math

import numpy as np
import pytest

from pysed.statistics import autocorrelation_time, mean_and_error, steady_start


def ar1(phi, n, seed=1):
    rng = np.random.default_rng(seed)
    x = np.empty(n)
    x[0] = 0.0
    e = rng.normal(size=n)
    for k in range(1, n):
        x[k] = phi * x[k - 1] + e[k]
    return x


@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9])
def test_integrated_autocorrelation_time_of_ar1(phi):
    # tau_int = 1/2 + sum_k phi^k = (1 + phi) / (2 (1 - phi))
    exact = (1 + phi) / (2 * (1 - phi))
    taus = [autocorrelation_time(ar1(phi, 20000, seed)) for seed in range(4)]
    assert np.mean(taus) == pytest.approx(exact, rel=0.15)


def test_standard_error_covers_the_true_mean():
    # AR(1) with phi = 0.8 around 3: the error bar is right when about 68 % of runs cover 3
    covered = 0
    for seed in range(40):
        est = mean_and_error(3.0 + ar1(0.8, 4000, seed), start=0)
        covered += abs(est.mean - 3.0) < est.stderr
        assert est.block_stderr == pytest.approx(est.stderr, rel=0.5)
    assert 0.5 < covered / 40 < 0.9


def test_steady_start_skips_a_transient():
    rng = np.random.default_rng(3)
    x = np.concatenate([np.linspace(0.0, 1.0, 200), 1.0 + 0.05 * rng.normal(size=800)])
    d = steady_start(x)
    assert 150 <= d <= 260
    est = mean_and_error(x)
    assert est.mean == pytest.approx(1.0, abs=0.01)
    assert est.relative_error < 0.01


def test_degenerate_series():
    assert math.isnan(mean_and_error([]).mean)
    assert mean_and_error([2.0] * 10).stderr == 0.0


def test_drift_score_is_a_standard_normal_for_a_stationary_series():
    # AR(1), phi = 0.5: |z| > 2 about 5 % of the time (the error bar includes the correlation)
    from pysed.statistics import drift_score
    z = np.array([drift_score(ar1(0.5, 400, seed)) for seed in range(300)])
    assert abs(z.mean()) < 0.2
    assert 0.7 < z.std() < 1.3
    assert 0.01 < np.mean(np.abs(z) > 2.0) < 0.12


def test_a_relaxing_series_is_not_converged_until_it_has_settled():
    # q(t) = 1 - exp(-t / 10) + 5 % noise, sampled every 0.5, stopped at rtol 0.05: a rule of "20
    # samples and a relative error below 5 %" stops near t = 20 with a mean about 20 % low; the
    # drift and truncation checks wait until it has settled, within rtol, while a stationary
    # series stops as early under both rules
    old_errors, new_errors = [], []
    for seed in range(10):
        rng = np.random.default_rng(seed)
        t = np.arange(0.0, 300.0, 0.5)
        x = 1.0 - np.exp(-t / 10.0) + 0.05 * rng.normal(size=t.size)
        stop_old = stop_new = None
        for k in range(40, t.size):
            est = mean_and_error(x[: k + 1])
            if stop_old is None and est.samples >= 20 and est.relative_error < 0.05:
                stop_old = est
            if est.converged(0.05):
                stop_new = est
                break
        assert stop_old is not None and stop_new is not None
        old_errors.append(1.0 - stop_old.mean)
        new_errors.append(1.0 - stop_new.mean)
    assert np.mean(old_errors) > 0.1
    assert np.mean(new_errors) < 0.025 and max(new_errors) < 0.05
    stationary = 1.0 + 0.05 * np.random.default_rng(1).normal(size=200)
    first = next(k for k in range(40, 200) if mean_and_error(stationary[: k + 1]).converged(0.05))
    assert first <= 60


def test_the_stopping_rule_checks_each_condition():
    from pysed.statistics import Estimate
    ok = dict(mean=1.0, stderr=0.01, tau_int=2.0, start=10, samples=60, block_stderr=0.01, drift=0.5)
    assert Estimate(**ok).converged(0.05)
    assert not Estimate(**ok).converged(0.005)                       # the error bar
    assert not Estimate(**dict(ok, samples=15)).converged(0.05)      # too few samples
    assert not Estimate(**dict(ok, tau_int=8.0)).converged(0.05)     # under 10 autocorrelation times
    assert not Estimate(**dict(ok, drift=-2.5)).converged(0.05)      # the halves disagree
    assert not Estimate(**dict(ok, drift=math.nan)).converged(0.05)  # too short to tell
    assert not Estimate(**dict(ok, start=21)).converged(0.05)        # the steady part under 3x the cut
    assert Estimate(**dict(ok, start=20)).converged(0.05)
