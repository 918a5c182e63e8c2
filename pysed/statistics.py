"""Steady state and error bars for time series of correlated samples.

* :func:`steady_start`: where the statistically steady part begins, by the marginal standard error
  rule (MSER, White 1997): the truncation point d minimising var(x[d:]) / (n - d)^2, searched in
  the first half of the series.
* :func:`autocorrelation_time`: the integrated autocorrelation time tau_int = 1/2 + sum rho(k),
  with Sokal's automatic window (the smallest W with W >= c tau_int(W), c = 5).
* :func:`mean_and_error`: mean and standard error sqrt(2 tau_int var / n) of the steady part, with
  a block-averaging cross-check (blocks of ~4 tau_int).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def steady_start(x) -> int:
    """Index where the steady part of ``x`` begins (MSER over the first half)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 8:
        return 0
    best, best_d = math.inf, 0
    for d in range(0, n // 2):
        tail = x[d:]
        score = np.var(tail) / (len(tail) ** 2)
        if score < best:
            best, best_d = score, d
    return best_d


def autocorrelation_time(x, c: float = 5.0) -> float:
    """Integrated autocorrelation time of ``x`` in samples (>= 0.5)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 4 or np.var(x) == 0.0:
        return 0.5
    y = x - x.mean()
    f = np.fft.rfft(y, n=2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf /= acf[0]
    tau = 0.5
    for w in range(1, n):
        tau += acf[w]
        if w >= c * tau:
            break
    return max(tau, 0.5)


@dataclass
class Estimate:
    mean: float
    stderr: float
    tau_int: float        #: integrated autocorrelation time [samples]
    start: int            #: first steady sample
    samples: int          #: steady samples used
    block_stderr: float   #: cross-check from block averages (nan when too few blocks)

    @property
    def relative_error(self) -> float:
        return abs(self.stderr / self.mean) if self.mean != 0 else math.inf


def mean_and_error(x, start: int | None = None) -> Estimate:
    """Mean and standard error of the steady part of ``x`` (from ``start``, or :func:`steady_start`)."""
    x = np.asarray(x, dtype=float)
    if len(x) == 0:
        return Estimate(math.nan, math.inf, math.nan, 0, 0, math.nan)
    d = steady_start(x) if start is None else int(start)
    tail = x[d:]
    n = len(tail)
    tau = autocorrelation_time(tail)
    var = float(np.var(tail, ddof=1)) if n > 1 else math.inf
    stderr = math.sqrt(2.0 * tau * var / n) if n > 1 else math.inf
    block = max(1, int(math.ceil(4 * tau)))
    nb = n // block
    if nb >= 4:
        means = tail[: nb * block].reshape(nb, block).mean(axis=1)
        block_err = float(np.std(means, ddof=1) / math.sqrt(nb))
    else:
        block_err = math.nan
    return Estimate(float(tail.mean()), stderr, tau, d, n, block_err)


__all__ = ["Estimate", "autocorrelation_time", "mean_and_error", "steady_start"]
