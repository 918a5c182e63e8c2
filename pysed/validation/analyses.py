"""What a validation case measures from its runs, and its figures (registry: :data:`ANALYSES`).

An analysis gets the case (its TOML, :class:`pysed.validation.Case`), the sweep's gathered Dataset,
the run files of its points, and the data sets that name the case; it returns the measured
quantities (name -> value, checked against the case's ``[[checks]]``) and the figures it drew.
Every panel a data set may name (``panel`` in its header) is listed in :data:`PANELS`.
"""
from __future__ import annotations

import math
import os
from typing import Callable

import numpy as np

from .. import _core

PANELS = {
    "flux": "Q against Shields (or Theta^p), the fitted threshold law, laws and data",
    "moving-grains": "n and ubar against Shields (paper's Fig. 4)",
    "profiles": "phi/phi_b, u+, l+ and the stress partition against z (paper's Fig. 1)",
    "stress": "tau_f / tau_d against z for each Shields number (paper's Fig. 3)",
    "flux-density": "flux density against z, log scale (saltation: exponential decay)",
    "velocity-profiles": "fluid and grain velocity profiles (paper's Fig. 6)",
    "flume-runs": "flume runs simulated as run (rows matched to the points by slope and depth)",
}


# --- laws drawn beside the runs -----------------------------------------------------------------

def mpm_law(theta):
    """Meyer-Peter & Mueller 1948: Q = 8 (Theta - 0.047)^1.5."""
    return 8.0 * np.clip(np.asarray(theta) - 0.047, 0, None) ** 1.5


def wong_parker_law(theta):
    """Wong & Parker 2006's correction of MPM: Q = 3.97 (Theta - 0.0495)^1.5."""
    return 3.97 * np.clip(np.asarray(theta) - 0.0495, 0, None) ** 1.5


def charru_model(theta, galileo_number, c_e=0.055, c_u=3.3, c_d=0.067, theta_t=0.040):
    """Charru, Mouilleron & Eiff 2004's erosion-deposition model, coefficients SECOND-HAND
    (``validation/data/charru-2004-model.md``): Q = (pi/6) c_e c_u c_d (R/18) (T/T_t - 1)(T/T_t)."""
    t = np.asarray(theta) / theta_t
    return math.pi / 6 * c_e * c_u * c_d * (galileo_number / 18.0) * np.clip(t - 1.0, 0, None) * t


LAWS: dict[str, tuple[str, Callable]] = {
    "mpm": ("Meyer-Peter & Mueller 1948: 8 (Theta - 0.047)^1.5", lambda th, case: mpm_law(th)),
    "wong-parker": ("Wong & Parker 2006: 3.97 (Theta - 0.0495)^1.5", lambda th, case: wong_parker_law(th)),
    "charru-2004": ("Charru et al. 2004 model, coefficients second-hand",
                    lambda th, case: charru_model(th, case.scene_value("fluid", "galileo_number"))),
}


# --- helpers --------------------------------------------------------------------------------

def on_shields(ds):
    """A sweep's dataset with ``shields`` as its dimension: as it is for a grid over Shields numbers;
    for explicit points (a ``point`` dimension with a ``shields`` coordinate, e.g. points that set
    their own contact stiffness) one Shields number per point, in increasing order."""
    if "shields" in ds.dims or "point" not in ds.dims or "shields" not in ds.coords:
        return ds
    theta = np.asarray(ds["shields"].values, float)
    if len(set(theta.tolist())) != len(theta):
        raise _core.ParameterError("a flux curve over explicit points needs one point per Shields number (got "
                                   f"{', '.join(f'{t:g}' for t in theta)}); sweep seeds with a grid instead")
    return ds.swap_dims({"point": "shields"}).sortby("shields")


def per_shields(ds, name: str):
    """Mean over seeds (and any other dimension but shields) of ``name``, with its standard error
    (the runs' own errors and the spread between seeds, whichever is larger)."""
    ds = on_shields(ds)
    v = ds[name]
    e = ds[f"{name}_stderr"] if f"{name}_stderr" in ds else v * 0
    others = [d for d in v.dims if d != "shields"]
    if not others:
        return ds["shields"].values.astype(float), v.values.astype(float), e.values.astype(float)
    mean = v.mean(dim=others, skipna=True)
    count = v.notnull().sum(dim=others)
    own = np.sqrt((e ** 2).sum(dim=others, skipna=True)) / count
    spread = v.std(dim=others, skipna=True, ddof=1) / np.sqrt(count) if v.sizes[others[0]] > 1 else own * 0
    err = np.maximum(own.values, np.nan_to_num(spread.values))
    return ds["shields"].values.astype(float), mean.values.astype(float), err


def log_slope(theta, value, min_shields: float = 0.0) -> float:
    """The slope of log(value) against log(Theta), a least-squares line through the points with
    Theta >= min_shields, Theta > 0 and value > 0 (nan values are left out); nan with fewer than two."""
    theta, value = np.asarray(theta, float), np.asarray(value, float)
    good = np.isfinite(value) & (value > 0) & (theta > 0) & (theta >= min_shields - 1e-12)
    if good.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(theta[good]), np.log(value[good]), 1)[0])


def excess_log_slope(theta, value, theta_d: float, min_shields: float = 0.0) -> float:
    """The slope of log(value) against log(Theta - Theta_d) over the points with Theta >= min_shields
    and Theta > Theta_d: the exponent p of value ~ (Theta - Theta_d)^p, which a straight threshold fit
    of value^(1/p) presumes (curvature in that fit shows here as a slope away from p); nan with fewer
    than two points or without a threshold."""
    theta = np.asarray(theta, float)
    if not math.isfinite(theta_d):
        return math.nan
    excess = np.where((theta >= min_shields - 1e-12) & (theta > theta_d), theta - theta_d, np.nan)
    return log_slope(excess, value, 0.0)


def fit_threshold(theta, value, exponent: float, error=None):
    """Fits value = a (Theta - Theta_0)^exponent on the points with value > 0: a straight line
    through value^(1/exponent) against Theta (weighted by the errors). Returns (Theta_0, a)."""
    theta, value = np.asarray(theta, float), np.asarray(value, float)
    ok = np.isfinite(value) & (value > 0)
    if ok.sum() < 2:
        return math.nan, math.nan
    y = value[ok] ** (1.0 / exponent)
    w = None
    if error is not None:
        err = np.asarray(error, float)[ok]
        dy = y / exponent * np.where(value[ok] > 0, err / value[ok], 0)  # error of value^(1/p)
        if np.all(dy > 0):
            w = 1.0 / dy
    slope, intercept = np.polyfit(theta[ok], y, 1, w=w)
    if slope <= 0:
        return math.nan, math.nan
    return -intercept / slope, slope ** exponent


def fit_exponent(theta, value, low: float = 0.2, high: float = 5.0) -> float:
    """The exponent p of value = a (Theta - Theta_0)^p, a and Theta_0 free, over the points with
    value > 0: the p in [low, high] that makes value^(1/p) most nearly a straight line in Theta (the
    least unexplained share of its variance; exact through three points). nan with fewer than three
    points. Unlike a log-slope against Theta - Theta_0 with Theta_0 fitted for p = 1, it tells a
    straight law from a bent one: data of any power p give back p."""
    theta, value = np.asarray(theta, float), np.asarray(value, float)
    ok = np.isfinite(value) & (value > 0) & np.isfinite(theta)
    if ok.sum() < 3:
        return math.nan
    th, v = theta[ok], value[ok]

    def unexplained(log_p: float) -> float:
        y = v ** (1.0 / math.exp(log_p))
        line = np.polyfit(th, y, 1)
        if line[0] <= 0:
            return math.inf
        r = y - np.polyval(line, th)
        return float(np.sum(r * r) / np.sum((y - y.mean()) ** 2))
    grid = np.linspace(math.log(low), math.log(high), 401)
    k = int(np.argmin([unexplained(g) for g in grid]))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    golden = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(60):  # golden-section search between the grid's neighbours of its best
        c1, c2 = b - golden * (b - a), a + golden * (b - a)
        if unexplained(c1) < unexplained(c2):
            b = c2
        else:
            a = c1
    return math.exp(0.5 * (a + b))


def steady_profiles(result):
    """Time-averaged profiles over the steady part of a run (z from the mean bed surface), or None."""
    pr = result.profiles
    if "time" not in pr or len(pr["time"]) == 0:
        return None
    est = result.estimate("q_sat")
    t0 = result.timeseries["time"][est.start] if len(result.timeseries["time"]) else 0.0
    sel = pr["time"] >= t0
    if not sel.any():
        sel[:] = True
    mean = {k: pr[k][sel].mean(axis=0) for k in pr if k not in ("z", "time")}
    ts = result.timeseries
    surface = float(np.nanmean(ts["bed_surface"][ts["time"] >= t0])) if len(ts["time"]) else 0.0
    mean["z"] = pr["z"] - surface
    return mean


def _crossing(z, f, level, z_min):
    """Lowest z >= z_min where f rises through level (linear interpolation), else nan."""
    for k in range(len(z) - 1):
        if z[k] >= z_min and f[k] < level <= f[k + 1]:
            return z[k] + (level - f[k]) / (f[k + 1] - f[k]) * (z[k + 1] - z[k])
    return math.nan


def _decay_length(z, q, lo_frac=1e-3):
    """Decay length of an exponential fit of q(z) above its peak, down to lo_frac of the peak."""
    if q.max() <= 0:
        return math.nan
    k0 = int(np.argmax(q))
    sel = (np.arange(len(z)) > k0) & (q > lo_frac * q.max()) & (z > z[k0] + 2.0)
    if sel.sum() < 5:
        return math.nan
    slope = np.polyfit(z[sel], np.log(q[sel]), 1)[0]
    return -1.0 / slope if slope < 0 else math.nan


def _overlay(ax, case, panel, datasets, xscale=lambda x: x):
    for d in datasets:
        if d.panel != panel:
            continue
        ax.errorbar(xscale(d.x), d.y, xerr=None, yerr=d.errors("y"), ls="none", marker="s", ms=4, mfc="none",
                    capsize=2, label=d.label + f" [{d.meta['status']}]")


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return path


# --- the analyses -----------------------------------------------------------------------------

def flux_curve(case, ds, results, datasets, folder):
    """A flux curve Q(Theta) over seeds: the threshold fit with the case's exponent (Fig. 2), n and
    ubar (Fig. 4), the profiles of one point (Fig. 1), tau_f / tau_d (Fig. 3), the flux density's
    decay (saltation), laws and data."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    opts = case.analysis
    p = float(opts.get("exponent", 1.5))
    s = float(case.scene_value("fluid", "density_ratio"))
    theta, q, q_err = per_shields(ds, "q_sat")
    _, n, n_err = per_shields(ds, "n")
    _, ubar, ubar_err = per_shields(ds, "ubar")
    theta_d, a = fit_threshold(theta, q, p, q_err)
    theta_n, _ = fit_threshold(theta, n, 1.0, n_err)
    measured = {"threshold": theta_d, "n_threshold": theta_n}
    # log-slopes over the points at or above slope_min_shields (the paper's scalings are asymptotic)
    ok = np.isfinite(ubar) & (ubar > 0)
    if ok.sum() >= 2:
        measured["ubar_relative_range"] = float((ubar[ok].max() - ubar[ok].min()) / ubar[ok].mean())
    low = float(opts.get("slope_min_shields", 0.0))
    slope = excess_log_slope(theta, q, theta_d, low)
    if math.isfinite(slope):
        measured["flux_excess_log_slope"] = slope
    # n ~ Theta - Theta_0 over the same points: its power with the threshold left free (Fig. 4a, 5b)
    power = fit_exponent(theta[theta >= low - 1e-12], n[theta >= low - 1e-12])
    if math.isfinite(power):
        measured["n_exponent"] = power
    # the same over the largest Shields numbers only (asymptote_min_shields): where a scaling law's
    # offsets (Theta_d, mu_d / mu_s) no longer bend it, the slope that its asymptote predicts
    high = float(opts.get("asymptote_min_shields", math.inf))
    for key, values in (("ubar", ubar), ("flux", q)):
        for name, lowest in ((f"{key}_log_slope", low), (f"{key}_log_slope_asymptote", high)):
            slope = log_slope(theta, values, lowest)
            if math.isfinite(slope):
                measured[name] = slope
    ok = np.isfinite(q) & (q > 0)
    figures = []
    # Fig. 2: Q against Theta^p, with the fit and laws/data
    fig, ax = plt.subplots(figsize=(6, 4.3))
    xs = theta ** p if opts.get("plot_power", False) else theta
    ax.errorbar(xs, q, yerr=q_err, marker="o", capsize=3, label="pysed")
    fine = np.linspace(0, theta.max() * 1.1, 200)
    if math.isfinite(theta_d):
        ax.plot(fine ** p if opts.get("plot_power", False) else fine, a * np.clip(fine - theta_d, 0, None) ** p, "k--",
                lw=1, label=f"fit: Q = {a:.3g} (Theta - {theta_d:.3g})^{p:g}")
    for law in opts.get("laws", []):
        label, fn = LAWS[law]
        ax.plot(fine ** p if opts.get("plot_power", False) else fine, fn(fine, case), lw=1, label=label)
    _overlay(ax, case, "flux", datasets, (lambda x: x ** p) if opts.get("plot_power", False) else (lambda x: x))
    ratios = []
    for d in datasets:
        if d.panel == "flux" and len(d.x):
            inside = (d.x >= theta[ok].min()) & (d.x <= theta[ok].max()) if ok.any() else np.zeros(len(d.x), bool)
            if inside.any():
                model = np.interp(d.x[inside], theta[ok], q[ok])
                good = (model > 0) & (d.y[inside] > 0)
                if good.any():
                    ratios.append(np.exp(np.mean(np.log(model[good] / d.y[inside][good]))))
    if ratios:
        measured["ratio_to_data"] = float(np.exp(np.mean(np.log(ratios))))
    for law in opts.get("laws", []):
        ref = LAWS[law][1](theta, case)
        good = ok & (ref > 0)
        if good.any():
            measured[f"ratio_to_{law}"] = float(np.exp(np.mean(np.log(q[good] / ref[good]))))
    ax.set(xlabel="Theta^%g" % p if opts.get("plot_power", False) else "Theta (Shields number)",
           ylabel="Q = q_sat / sqrt((s-1) g d^3)", title=f"saturated flux, s = {s:g}")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    figures.append((_save(fig, os.path.join(folder, "flux.png")), "Saturated flux against the Shields number "
                    "(paper's Fig. 2), with the threshold fit; laws and measured data where the case has them."))
    # Fig. 4: n and ubar
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.8))
    ax1.errorbar(theta, n, yerr=n_err, marker="o", capsize=3)
    if math.isfinite(theta_n):
        ax1.axvline(theta_n, color="0.5", ls=":", label=f"n = 0 at Theta = {theta_n:.3g}")
    if math.isfinite(theta_d):
        ax1.axvline(theta_d, color="k", ls="--", lw=1, label=f"Theta_d (flux fit) = {theta_d:.3g}")
    ax1.set(xlabel="Theta", ylabel="n [1/d^2]", title="moving grains (Eq. 14)")
    ax1.legend(fontsize=7)
    ax2.errorbar(np.sqrt(theta * (s - 1)), ubar, yerr=ubar_err, marker="o", capsize=3)
    ax2.set(xlabel="u* [sqrt(g d)]", ylabel="ubar [sqrt(g d)]", title="mean grain velocity (Eq. 14)")
    _overlay(ax1, case, "moving-grains", datasets)
    figures.append((_save(fig, os.path.join(folder, "moving-grains.png")),
                    "Moving-grain density n and mean velocity ubar (paper's Fig. 4)."))
    # profiles of every point
    profiles = {}
    for name, r in results.items():
        prof = steady_profiles(r)
        if prof is not None:
            profiles[float(r.scene.fluid.shields)] = profiles.get(float(r.scene.fluid.shields), []) + [prof]
    if profiles:
        mean_prof = {th: {k: np.mean([pp[k] for pp in ps], axis=0) for k in ps[0]} for th, ps in profiles.items()}
        measured.update(_profile_measures(case, mean_prof, theta_d, opts))
        figures += _profile_figures(case, mean_prof, theta_d, datasets, folder, opts)
    return measured, figures


def _profile_measures(case, prof, theta_d, opts):
    m = {}
    th_ref = float(opts.get("profile_shields", max(prof)))
    th_ref = min(prof, key=lambda t: abs(t - th_ref))
    pr = prof[th_ref]
    z = pr["z"]
    above = z > 1.0
    m["stress_partition_error"] = float(np.max(np.abs(pr["tau_f"] - pr["tau_viscous"] - pr["tau_turbulent"])[above]))
    lo, hi = opts.get("mixing_length_fit", [20.0, 40.0])
    sel = (z >= lo) & (z <= hi)
    if sel.sum() >= 3:
        m["mixing_length_slope"] = float(np.polyfit(z[sel], pr["mixing_length"][sel], 1)[0])
    deep = (z >= -4.0) & (z <= -2.0)
    if deep.any():
        m["phi_bed"] = float(np.mean(pr["phi"][deep]))
    high = z > float(opts.get("clear_above", 10.0))
    if high.any():
        m["phi_above"] = float(np.max(pr["phi"][high]))
    if math.isfinite(theta_d) and theta_d > 0:
        heights = []
        for th, p in prof.items():
            ratio = p["tau_f"] * th / theta_d
            heights.append(_crossing(p["z"], ratio, 1.0, -3.0))
        heights = [h for h in heights if math.isfinite(h)]
        if heights:
            m["threshold_height"] = float(np.median(heights))
    # how deep transport reaches at the largest Shields number: the share of the flux carried below
    # the bed surface (z < 0, phi < phi_b / 2 above), large in sheet flow, small in a thin bedload layer
    top = prof[max(prof)]
    total = float(np.sum(top["flux_density"]))
    if total > 0:
        m["flux_share_below_surface_at_max_shields"] = float(np.sum(top["flux_density"][top["z"] < 0.0]) / total)
    lengths = [_decay_length(p["z"], p["flux_density"]) for p in prof.values()]
    lengths = [x for x in lengths if math.isfinite(x)]
    if lengths:
        m["flux_decay_length"] = float(np.mean(lengths))
        if len(lengths) > 1:
            m["flux_decay_length_relative_range"] = float((max(lengths) - min(lengths)) / np.mean(lengths))
    return m


def _profile_figures(case, prof, theta_d, datasets, folder, opts):
    import matplotlib.pyplot as plt
    figs = []
    th_ref = float(opts.get("profile_shields", max(prof)))
    th_ref = min(prof, key=lambda t: abs(t - th_ref))
    pr = prof[th_ref]
    z = pr["z"]
    zmax = float(opts.get("profile_zmax", 20.0))
    sel = (z > -8) & (z < zmax)
    fig, ax = plt.subplots(1, 3, figsize=(11, 4), sharey=True)
    ax[0].plot(pr["phi"][sel], z[sel], label="phi/phi_b")
    ax[0].plot(pr["u"][sel] / max(pr["u"][sel].max(), 1e-12), z[sel], label="u+/max")
    ax[0].set(xlabel="phi/phi_b, u+ (scaled)", ylabel="z [d] (0: phi = phi_b/2)")
    ax[0].legend(fontsize=7)
    ax[1].plot(pr["mixing_length"][sel], z[sel], label="l+ = l/d")
    ax[1].plot(0.4 * np.clip(z[sel], 0, None), z[sel], "k:", lw=1, label="kappa z")
    ax[1].set(xlabel="l / d")
    ax[1].legend(fontsize=7)
    ax[2].plot(pr["tau_f"][sel], z[sel], label="tau_f+")
    ax[2].plot(pr["tau_viscous"][sel], z[sel], label="viscous")
    ax[2].plot(pr["tau_turbulent"][sel], z[sel], label="turbulent")
    ax[2].set(xlabel="stress / (rho_f u*^2)")
    ax[2].legend(fontsize=7)
    fig.suptitle(f"steady profiles at Shields {th_ref:g}")
    figs.append((_save(fig, os.path.join(folder, "profiles.png")),
                 f"Profiles at Shields {th_ref:g} (paper's Fig. 1): volume fraction, velocity, mixing length, "
                 "fluid stress and its viscous and turbulent parts."))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 4))
    for th in sorted(prof):
        p = prof[th]
        s2 = (p["z"] > -8) & (p["z"] < zmax * 2)
        if math.isfinite(theta_d) and theta_d > 0:
            ax1.plot(p["tau_f"][s2] * th / theta_d, p["z"][s2], label=f"Theta = {th:g}")
        fd = p["flux_density"]
        s3 = p["z"] > -3
        ax2.semilogx(np.clip(fd[s3], 1e-8, None), p["z"][s3], label=f"Theta = {th:g}")
    ax1.axvline(1.0, color="k", lw=0.8, ls=":")
    ax1.set(xlabel="tau_f / tau_d", ylabel="z [d]", title="fluid stress over its threshold (Fig. 3)")
    ax1.legend(fontsize=7)
    ax2.set(xlabel="flux density phi u_p / phi_b [sqrt(g d)]", ylabel="z [d]", title="flux density")
    ax2.set_xlim(left=1e-6)
    ax2.legend(fontsize=7)
    _overlay(ax1, case, "stress", datasets)
    figs.append((_save(fig, os.path.join(folder, "stress.png")),
                 "Fluid shear stress rescaled by the threshold stress (paper's Fig. 3) and the flux density "
                 "against height (log scale: an exponential decay is a straight line)."))
    if opts.get("velocity_profiles"):
        fig, ax = plt.subplots(figsize=(6, 4.3))
        for th in sorted(prof):
            p = prof[th]
            s4 = (p["z"] > -4) & (p["z"] < zmax)
            ustar = math.sqrt(th * (float(case.scene_value("fluid", "density_ratio")) - 1))
            line = ax.plot(p["u"][s4] * ustar, p["z"][s4], label=f"fluid, Theta = {th:g}")[0]
            up = np.where(p["phi"][s4] > 1e-4, p["grain_velocity"][s4], np.nan)
            ax.plot(up, p["z"][s4], "--", color=line.get_color(), label=f"grains, Theta = {th:g}")
        _overlay(ax, case, "velocity-profiles", datasets)
        ax.set(xlabel="velocity [sqrt(g d)]", ylabel="z [d]", title="fluid and grain velocity (Fig. 6)")
        ax.legend(fontsize=7)
        figs.append((_save(fig, os.path.join(folder, "velocity-profiles.png")),
                     "Fluid (solid) and grain (dashed) velocity profiles (paper's Fig. 6)."))
    return figs


def density_ratio(case, ds, results, datasets, folder):
    """Fig. 4 across density ratios, per s: the threshold of n (n ~ Theta - Theta_d) and the power of
    n against Theta - Theta_0 (:func:`fit_exponent`); how ubar grows with u* (log-slope); ubar
    extrapolated to that threshold, in sqrt((s - 1) g d) (the paper: finite there, the same for all
    s); the crossover from bedload to saltation."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    key = "fluid.density_ratio"
    s_all = np.asarray(ds[key].values, float)
    theta_all = np.asarray(ds["shields"].values, float)
    measured = {}
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    slopes, at_threshold, powers = {}, {}, {}
    for s in sorted(set(s_all)):
        sel = s_all == s
        th, n, ub = theta_all[sel], ds["n"].values[sel], ds["ubar"].values[sel]
        order = np.argsort(th)
        th, n, ub = th[order], n[order], ub[order]
        theta_n, _ = fit_threshold(th, n, 1.0)
        measured[f"n_threshold_s{s:g}"] = theta_n
        # n ~ Theta - Theta_d: the power of n against Theta - Theta_0 is 1 (from three transporting points)
        power = fit_exponent(th, n)
        if math.isfinite(power):
            powers[s] = power
            measured[f"n_exponent_s{s:g}"] = power
        ustar = np.sqrt(th * (s - 1))
        ok = np.isfinite(ub) & (ub > 0)
        if ok.sum() >= 2:
            slopes[s] = log_slope(ustar, ub)  # ubar against u*
            measured[f"ubar_log_slope_s{s:g}"] = slopes[s]
        # ubar at the threshold: a straight line in u* (Sec. 5's models are, at small and large s)
        # through the transporting points, at u* = sqrt(Theta_n (s - 1) g d); in sqrt((s - 1) g d)
        # (none where n's line meets 0 at or below Theta = 0, as two points nearly proportional can)
        moving = ok & (th > theta_n) & (theta_n > 0)  # False throughout for a nan threshold
        if moving.sum() >= 2:
            b, a = np.polyfit(ustar[moving], ub[moving], 1)
            at_threshold[s] = float((a + b * math.sqrt(theta_n * (s - 1))) / math.sqrt(s - 1))
            measured[f"ubar_threshold_s{s:g}"] = at_threshold[s]
            # the same in units of u_d = sqrt(Theta_d (s - 1) g d), Sec. 5's scale
            measured[f"ubar_threshold_over_ud_s{s:g}"] = at_threshold[s] / math.sqrt(theta_n)
        if math.isfinite(theta_n) and theta_n > 0:  # (Theta / Theta_d - 1 on log axes)
            ax1.plot(th / theta_n - 1, n, marker="o", label=f"s = {s:g} (Theta_d from n: {theta_n:.3g})")
        line, = ax2.plot(th, ub / math.sqrt(s - 1), marker="o", label=f"s = {s:g}")
        if s in at_threshold:
            ax2.plot([theta_n], [at_threshold[s]], marker="o", mfc="none", color=line.get_color(), ls="none")
    ax1.set(xscale="log", yscale="log", xlabel="Theta / Theta_d - 1", ylabel="n [1/d^2]",
            title="n ~ Theta - Theta_d (Fig. 4a)")
    ax1.legend(fontsize=7)
    ax2.set(xscale="log", xlabel="Theta (Shields number)", ylabel="ubar / sqrt((s-1) g d)",
            title="mean grain velocity (Fig. 4b); open: at Theta_d")
    ax2.set_ylim(bottom=0)
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter, NullLocator
    ticks = [t for t in (0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0) if theta_all.min() / 2 <= t <= theta_all.max() * 2]
    ax2.xaxis.set_major_locator(FixedLocator(ticks))  # plain labels: log's minor ones overlap
    ax2.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax2.xaxis.set_minor_locator(NullLocator())
    ax2.xaxis.set_minor_formatter(NullFormatter())
    ax2.legend(fontsize=7)
    figs = [(_save(fig, os.path.join(folder, "density-ratio.png")),
             "Moving-grain density against the excess Shields number, and mean grain velocity against the Shields "
             "number, for several density ratios (paper's Fig. 4); open circles: ubar extrapolated to the threshold "
             "of n along a straight line in u*.")]
    if slopes:
        ss = sorted(slopes)
        measured["ubar_slope_small_s"] = slopes[ss[0]]
        measured["ubar_slope_large_s"] = slopes[ss[-1]]
        # the crossover: where the slope falls to half of the smallest s's, interpolated in log s
        # between the last s above and the first below (the grid of s is coarse: 2, 10, 100, 2000)
        half = 0.5 * slopes[ss[0]]
        below = next((k for k, s in enumerate(ss) if slopes[s] < half), None)
        cross = math.nan
        if below is not None and below > 0:
            lo, hi = ss[below - 1], ss[below]
            f = (slopes[lo] - half) / (slopes[lo] - slopes[hi])
            cross = math.exp(math.log(lo) + f * (math.log(hi) - math.log(lo)))
        measured["crossover_density_ratio"] = float(cross)
    if powers:  # the density ratio whose n(Theta) bends the most
        measured["n_exponent_extreme"] = max(powers.values(), key=lambda v: abs(math.log(v)))
    if len(at_threshold) >= 2 and min(at_threshold.values()) > 0:
        measured["ubar_threshold_spread"] = max(at_threshold.values()) / min(at_threshold.values())
    return measured, figs


def keulegan_law(relative_depth, roughness_height=2.0):
    """Keulegan 1938's rough-bed resistance law: U/u* = 6.25 + 2.5 ln(h / k_s), h and k_s in d."""
    return 6.25 + 2.5 * np.log(np.asarray(relative_depth, float) / roughness_height)


def _flume_rows(case, datasets):
    """The flume runs of the case's data sets: slope, hydraulic depth for the bed (Shields (s - 1) / slope)
    [d], grain size [m], U [sqrt(g d)], Q and the run's id, one array each."""
    cols = dict(case.analysis.get("run_columns", {}))
    s = float(case.scene_value("fluid", "density_ratio"))
    rows = {k: [] for k in ("slope", "depth", "velocity", "flux", "shields", "id")}
    for d in datasets:
        if not all(cols.get(k) in d.columns for k in ("slope", "shields", "grain_size_mm", "velocity", "flux")):
            continue
        slope = np.asarray(d.columns[cols["slope"]], float)
        shields = np.asarray(d.columns[cols["shields"]], float)
        grain = np.asarray(d.columns[cols["grain_size_mm"]], float) * 1e-3
        rows["slope"] += list(slope)
        rows["shields"] += list(shields)
        rows["depth"] += list(shields * (s - 1.0) / slope)
        rows["velocity"] += list(np.asarray(d.columns[cols["velocity"]], float) / np.sqrt(9.81 * grain))
        rows["flux"] += list(np.asarray(d.columns[cols["flux"]], float))
        ids = d.columns.get(cols.get("id", ""), np.arange(len(slope)))
        rows["id"] += [str(int(i)) if isinstance(i, float) and i == int(i) else str(i) for i in ids]
    return {k: np.asarray(v) for k, v in rows.items()}


def flume_as_run(case, ds, results, datasets, folder):
    """Flume runs simulated as they were run (open channel at the run's slope and depth): each point is
    matched to its run(s) by slope (0.2 %) and hydraulic depth (2 %); the flux and the mean flow velocity
    U (the flow resistance) against the measured ones, the free surface's stress, the stress line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = _flume_rows(case, datasets)
    points = []
    for name, r in sorted(results.items()):
        f = r.scene.fluid
        prof = steady_profiles(r)
        if prof is None:
            continue
        slope, depth = float(f.slope), float(f.water_depth)
        ustar = math.sqrt(slope * depth)  # sqrt(g h S) in sqrt(g d)
        z = prof["z"]
        water = z >= 0  # from the bed surface to the column's top, the free surface
        u_mean = float(np.mean(prof["u"][water])) if water.any() else math.nan  # U / u*
        match = np.zeros(len(runs["slope"]), bool)
        if len(runs["slope"]):
            match = (np.abs(runs["slope"] - slope) <= 2e-3 * slope) & (np.abs(runs["depth"] - depth) <= 0.02 * depth)
        summary = r.summary()
        points.append({"name": name, "slope": slope, "depth": depth, "shields": float(f.shields), "ustar": ustar,
                       "U_over_ustar": u_mean, "U": u_mean * ustar, "q": float(summary.get("q_sat", math.nan)),
                       "matched": bool(match.any()),
                       "run_ids": list(runs["id"][match]) if match.any() else [],
                       "run_U": float(np.mean(runs["velocity"][match])) if match.any() else math.nan,
                       "run_q": float(np.mean(runs["flux"][match])) if match.any() else math.nan,
                       "profile": prof})
    measured = {}
    if points:
        measured["matched_fraction"] = float(np.mean([p["matched"] for p in points]))
        top, line = [], []
        for p in points:
            z, tau = p["profile"]["z"], p["profile"]["tau_f"]
            if len(tau) >= 2:  # the layer centres' stress extrapolated to the column's top face
                top.append(abs(float(1.5 * tau[-1] - 0.5 * tau[-2])))
            h = float(z[-1] + 0.5 * (z[-1] - z[-2])) if len(z) >= 2 else p["depth"]  # the surface above the mean bed
            clear = (z >= 3.0) & (z <= h - 1.0) & (p["profile"]["phi"] < 1e-3)
            if clear.any():
                line.append(float(np.max(np.abs(tau[clear] - (1.0 - z[clear] / h)))))
        if top:
            measured["surface_stress"] = max(top)
        if line:
            measured["stress_line_error"] = max(line)
        m = [p for p in points if p["matched"]]
        ok = [p for p in m if p["U"] > 0 and p["run_U"] > 0]
        if ok:
            measured["velocity_ratio"] = float(np.exp(np.mean([math.log(p["U"] / p["run_U"]) for p in ok])))
        if m:
            measured["transporting_fraction"] = float(np.mean([p["q"] > 0.1 * p["run_q"] for p in m]))
            moving = [p for p in m if p["q"] > 0 and p["run_q"] > 0 and p["q"] > 0.1 * p["run_q"]]
            if moving:
                measured["ratio_to_runs"] = float(np.exp(np.mean([math.log(p["q"] / p["run_q"]) for p in moving])))
    figures = []
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    th = np.array([p["shields"] for p in points])
    ax1.plot(th, [p["q"] for p in points], "o", label="pysed, as run")
    ax1.plot(th, [p["run_q"] for p in points], "s", mfc="none", label="the flume runs")
    for p in points:
        ax1.plot([p["shields"]] * 2, [p["q"], p["run_q"]], color="0.7", lw=0.8)
    if len(runs["shields"]):
        ax1.plot(runs["shields"], runs["flux"], ".", color="0.75", ms=3, zorder=0, label="all runs (s = 2.68)")
    fine = np.linspace(0.0, max(0.2, float(th.max()) * 1.1 if len(th) else 0.2), 100)
    ax1.plot(fine, mpm_law(fine), "k--", lw=1, label="MPM: 8 (Theta - 0.047)^1.5")
    ax1.set(xlabel="Theta = S h / ((s - 1) d)", ylabel="Q", title="bedload flux, each run as run")
    ax1.legend(fontsize=7)
    rel = np.array([p["depth"] for p in points])
    ax2.plot(rel, [p["U_over_ustar"] for p in points], "o", label="pysed, as run")
    ax2.plot(rel, [p["run_U"] / p["ustar"] for p in points], "s", mfc="none", label="the flume runs")
    if len(runs["depth"]):
        ax2.plot(runs["depth"], runs["velocity"] / np.sqrt(runs["slope"] * runs["depth"]), ".", color="0.75", ms=3,
                 zorder=0, label="all runs")
    ks = float(case.analysis.get("roughness_height", 2.0))
    hh = np.linspace(5.0, max([40.0, *(rel * 1.1), *runs["depth"]]), 100)
    ax2.plot(hh, keulegan_law(hh, ks), "k--", lw=1, label=f"Keulegan: 6.25 + 2.5 ln(h / {ks:g} d)")
    ax2.set(xlabel="h / d", ylabel="U / u*", title="flow resistance", ylim=(0, None))
    ax2.legend(fontsize=7)
    figures.append((_save(fig, os.path.join(folder, "flume-as-run.png")),
                    "Each flume run simulated at its slope and depth: bedload flux against the Shields number, and "
                    "the mean flow velocity U / u* against the relative depth h / d (the flow resistance), with the "
                    "measured values and Keulegan's rough-bed law."))
    fig, ax = plt.subplots(figsize=(6, 4.3))
    for p in points:
        z, u = p["profile"]["z"], p["profile"]["u"]
        sel = (z >= -3.0) & (z <= p["depth"])
        ax.plot(u[sel], z[sel], label=f"S = {p['slope']:g}, h = {p['depth']:.3g} d")
    zz = np.linspace(0.2, max([p["depth"] for p in points], default=30.0), 100)
    ax.plot(2.5 * np.log(30.0 * zz / ks), zz, "k--", lw=1, label=f"log law, z0 = k_s / 30 = {ks / 30:.3g} d")
    ax.set(xlabel="u / u*", ylabel="z above the bed surface [d]", title="velocity profiles of the runs", xlim=(0, None))
    ax.legend(fontsize=7)
    figures.append((_save(fig, os.path.join(folder, "flume-profiles.png")),
                    "Fluid velocity profiles of the simulated runs up to the free surface, against the rough-wall "
                    "log law."))
    return measured, figures


ANALYSES: dict[str, Callable] = {"flux-curve": flux_curve, "density-ratio": density_ratio,
                                 "flume-as-run": flume_as_run}

#: The ``[analysis_options]`` each analysis reads: option -> (kind, allowed, what it does). Kinds:
#: "number" (allowed: (lo, hi), inclusive), "bool", "pair" (two increasing numbers in (lo, hi)),
#: "laws" (a list of :data:`LAWS` names), "columns" (a table of the allowed keys to column names).
#: A case's options are checked against it when the case is loaded (:func:`check_options`).
OPTIONS: dict[str, dict[str, tuple]] = {
    "flux-curve": {
        "exponent": ("number", (0.1, 5.0), "the power of the threshold fit Q = a (Theta - Theta_d)^exponent"),
        "slope_min_shields": ("number", (0.0, 100.0), "the log-slopes use the points with Theta at or above it"),
        "asymptote_min_shields": ("number", (0.0, 100.0), "the asymptotic log-slopes use the points at or above it"),
        "plot_power": ("bool", None, "draw Q against Theta^exponent"),
        "laws": ("laws", None, "model curves drawn beside the runs and compared"),
        "profile_shields": ("number", (0.0, 100.0), "the Shields number whose profiles are drawn and measured"),
        "mixing_length_fit": ("pair", (0.0, 1e5), "heights [d] above the bed of the l ~ kappa z fit"),
        "profile_zmax": ("number", (0.0, 1e5), "the profiles' top [d] in the figures"),
        "clear_above": ("number", (0.0, 1e5), "the height [d] above which the fluid counts as clear"),
        "velocity_profiles": ("bool", None, "draw the fluid and grain velocity profiles (paper's Fig. 6)"),
    },
    "density-ratio": {},
    "flume-as-run": {
        "run_columns": ("columns", ("slope", "shields", "grain_size_mm", "velocity", "flux", "id"),
                        "the data sets' column names for each quantity of a flume run"),
        "roughness_height": ("number", (0.0, 100.0), "k_s [d] of Keulegan's resistance law drawn beside the runs"),
    },
}


def is_number(value) -> bool:
    """A finite real number, not a flag."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) \
        and math.isfinite(float(value))


def check_options(analysis: str, options: dict, where: str = "analysis_options") -> dict:
    """``options`` checked against :data:`OPTIONS` for ``analysis``, numbers as floats; raises
    ParameterError naming the option, its value and what is allowed."""
    from .. import _core
    schema = OPTIONS.get(analysis, {})
    out = {}
    for key, value in options.items():
        if key not in schema:
            valid = ", ".join(sorted(schema)) or "none"
            raise _core.ParameterError(f"{where}: option {key!r} is unknown to the {analysis!r} analysis; valid: {valid}")
        kind, allowed, _ = schema[key]
        bad = f"{where}: {key} = {value!r}"
        if kind == "number":
            lo, hi = allowed
            if not is_number(value) or not lo <= float(value) <= hi:
                raise _core.ParameterError(f"{bad}: expected a number in [{lo:g}, {hi:g}]")
            value = float(value)
        elif kind == "bool":
            if not isinstance(value, bool):
                raise _core.ParameterError(f"{bad}: expected true or false")
        elif kind == "pair":
            lo, hi = allowed
            if not (isinstance(value, (list, tuple)) and len(value) == 2 and all(is_number(v) for v in value)
                    and lo <= float(value[0]) < float(value[1]) <= hi):
                raise _core.ParameterError(f"{bad}: expected [low, high], two numbers with {lo:g} <= low < high <= {hi:g}")
            value = [float(v) for v in value]
        elif kind == "laws":
            if not isinstance(value, (list, tuple)) or any(v not in LAWS for v in value):
                raise _core.ParameterError(f"{bad}: expected a list of law names from {', '.join(sorted(LAWS))}")
            value = list(value)
        elif kind == "columns":
            if not isinstance(value, dict) or any(k not in allowed or not isinstance(v, str) for k, v in value.items()):
                raise _core.ParameterError(f"{bad}: expected a table of column names (strings) for the keys "
                                           f"{', '.join(allowed)}")
            value = dict(value)
        out[key] = value
    return out


def names() -> list[str]:
    return sorted(ANALYSES)


__all__ = ["ANALYSES", "LAWS", "OPTIONS", "PANELS", "charru_model", "check_options", "fit_threshold", "flume_as_run", "flux_curve",
           "keulegan_law", "mpm_law", "names",
           "on_shields", "per_shields", "steady_profiles", "wong_parker_law"]
