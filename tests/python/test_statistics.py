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
