"""Steady state and error bars for time series of correlated samples.

* :func:`steady_start`: where the statistically steady part begins, by the marginal standard error
  rule (MSER, White 1997): the truncation point d minimising var(x[d:]) / (n - d)^2, searched in
  the first half of the series.
* :func:`autocorrelation_time`: the integrated autocorrelation time tau_int = 1/2 + sum rho(k),
  with Sokal's automatic window (the smallest W with W >= c tau_int(W), c = 5).
* :func:`mean_and_error`: mean and standard error sqrt(2 tau_int var / n) of the steady part, with
  a block-averaging cross-check (blocks of ~4 tau_int) and a drift score: the difference of the
  means of its two halves in units of its standard error (a series still relaxing has a small
  error bar long before its mean has settled; MSER alone cannot see that in a short series).
* :meth:`Estimate.converged`: the stopping rule of ``Simulation.run("converged")``: enough
  samples, enough autocorrelation times, the relative error below rtol and no drift.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._core import ParameterError


def _series(x, name: str = "x") -> np.ndarray:
    """``x`` as a 1-D float array of finite samples, or a ParameterError saying which are not."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ParameterError(f"{name}: expected a 1-D series of samples, got an array of shape {x.shape}")
    bad = np.count_nonzero(~np.isfinite(x))
    if bad:
        first = int(np.nonzero(~np.isfinite(x))[0][0])
        raise ParameterError(f"{name}: {bad} of {len(x)} samples are not finite (the first at index {first}: "
                             f"{x[first]!r}); a time series must be finite to be averaged")
    return x


def steady_start(x) -> int:
    """Index where the steady part of ``x`` begins (MSER over the first half)."""
    x = _series(x)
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
    x = _series(x)
    if isinstance(c, bool) or not isinstance(c, (int, float)) or not 0 < c < math.inf:
        raise ParameterError(f"c = {c!r} is invalid: Sokal's window factor must be a finite number > 0 (5)")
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
    #: (mean of the second half - mean of the first half) / its standard error (nan when too short)
    drift: float = math.nan

    @property
    def relative_error(self) -> float:
        return abs(self.stderr / self.mean) if self.mean != 0 else math.inf

    def converged(self, rtol: float, *, min_samples: int = 20, min_autocorrelation_times: float = 10.0,
                  max_drift: float = 2.0) -> bool:
        """True when the steady part has at least ``min_samples`` samples spanning at least
        ``min_autocorrelation_times`` tau_int, its relative error is below ``rtol``, and the means of
        its two halves agree within ``max_drift`` standard errors (a stationary series exceeds 2 about
        5 % of the time, which only prolongs a run; a relaxing one exceeds it until it has settled),
        and the steady part is at least 3 times as long as the transient cut off before it."""
        # MSER's truncation point late in its search (the first half) means the transient may not be
        # over yet (White 1997): the steady part must be at least 3 times as long as what was cut.
        # On q = 1 - exp(-t/10) + 5 % noise sampled every 0.5, stopping at rtol 0.05 left a mean
        # 1.5 % low on average and 3 % at worst (30 series), against 6 % and 18 % with a 40 % limit
        # and 20 % with neither this nor the drift check; stationary series stop as early as before.
        settled = 3 * self.start <= self.samples
        return (settled and self.samples >= min_samples and self.samples >= min_autocorrelation_times * self.tau_int
                and self.relative_error < rtol and math.isfinite(self.drift) and abs(self.drift) <= max_drift)


def mean_and_error(x, start: int | None = None) -> Estimate:
    """Mean and standard error of the steady part of ``x`` (from ``start``, or :func:`steady_start`);
    an empty series has a nan mean and an infinite error."""
    x = _series(x)
    if len(x) == 0:
        return Estimate(math.nan, math.inf, math.nan, 0, 0, math.nan)
    if start is not None and (isinstance(start, bool) or not isinstance(start, (int, np.integer))
                              or not 0 <= start < len(x)):
        raise ParameterError(f"start = {start!r} is invalid: the first steady sample, an index in [0, {len(x) - 1}]")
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
    return Estimate(float(tail.mean()), stderr, tau, d, n, block_err, drift_score(tail, tau))


def drift_score(x, tau: float | None = None) -> float:
    """(mean of the second half of ``x`` - mean of the first half) / the standard error of that
    difference, each half's error sqrt(2 tau var / n) with ``tau`` the whole series' integrated
    autocorrelation time (computed when not given). About N(0, 1) for a stationary series; nan
    for fewer than 8 samples."""
    x = _series(x)
    n = len(x)
    if tau is not None and (isinstance(tau, bool) or not isinstance(tau, (int, float, np.floating))
                            or not 0.5 <= tau < math.inf):
        raise ParameterError(f"tau = {tau!r} is invalid: an integrated autocorrelation time [samples], finite and "
                             ">= 0.5")
    if n < 8:
        return math.nan
    tau = autocorrelation_time(x) if tau is None else float(tau)
    a, b = x[: n // 2], x[n // 2:]
    var = 2.0 * tau * (np.var(a, ddof=1) / len(a) + np.var(b, ddof=1) / len(b))
    diff = float(b.mean() - a.mean())
    if var == 0.0:
        return 0.0 if diff == 0.0 else math.copysign(math.inf, diff)
    return diff / math.sqrt(var)


__all__ = ["Estimate", "autocorrelation_time", "drift_score", "mean_and_error", "steady_start"]
