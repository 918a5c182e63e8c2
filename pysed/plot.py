"""Figures from a run file: time series and the paper's Fig. 1-style profiles."""
from __future__ import annotations

import os

import numpy as np


def _steady_profiles(result):
    pr = result.profiles
    if "time" not in pr or len(pr["time"]) == 0:
        return None, None
    est = result.estimate("q_sat")
    t_steady = result.timeseries["time"][est.start] if len(result.timeseries["time"]) else 0.0
    sel = pr["time"] >= t_steady
    mean = {k: pr[k][sel].mean(axis=0) for k in pr if k not in ("z", "time")}
    surface = float(np.nanmean(result.timeseries["bed_surface"][est.start:]))
    return pr["z"] - surface, mean


def _draw_timeseries(r, ax_q, ax_n) -> None:
    ts = r.timeseries
    q = r.estimate("q_sat")
    ax_q.plot(ts["time"], ts["q_sat"], lw=1)
    if len(ts["time"]):
        ax_q.axvline(ts["time"][q.start], color="0.6", ls=":", label="steady from")
        ax_q.axhline(q.mean, color="C3", label=f"Q = {q.mean:.3g} ± {q.stderr:.2g}")
    ax_q.set(xlabel="t [sqrt(d/g)]", ylabel="Q = q_sat / sqrt((s-1) g d^3)", title="saturated flux (Eq. 12)")
    ax_q.legend(fontsize=8)
    ax_n.plot(ts["time"], ts["n"], label="n [1/d^2]")
    ax_n.plot(ts["time"], ts["ubar"], label="ubar [sqrt(g d)]")
    ax_n.set(xlabel="t [sqrt(d/g)]", title="moving grains (Eq. 14)")
    ax_n.legend(fontsize=8)


def _draw_profiles(r, ax_phi, ax_tau) -> None:
    z, p = _steady_profiles(r)
    if p is None:
        for ax in (ax_phi, ax_tau):
            ax.text(0.5, 0.5, "no fluid profiles", ha="center", transform=ax.transAxes)
        return
    lim = (max(z.min(), -8), min(z.max(), 30))
    ax_phi.plot(p["phi"], z, label="phi / phi_b")
    ax_phi.plot(p["flux_density"] / max(np.max(p["flux_density"]), 1e-300), z, label="flux density (scaled)")
    ax2 = ax_phi.twiny()
    ax2.plot(p["u"], z, color="C2", label="u+")
    ax2.set_xlabel("u+ = u / u*", color="C2")
    ax_phi.set(ylabel="z - z_surface [d]", ylim=lim, title="profiles (steady part)")
    ax_phi.legend(fontsize=8, loc="lower right")
    ax_tau.plot(p["tau_f"], z, label="tau_f+")
    ax_tau.plot(p["tau_viscous"], z, "--", label="viscous")
    ax_tau.plot(p["tau_turbulent"], z, ":", label="turbulent")
    ax_tau.plot(p["tau_p"], z, label="tau_p+")
    ax_tau.set(xlabel="stress / (rho_f u*^2)", ylabel="z - z_surface [d]", ylim=lim, title="momentum balance (Fig. 1)")
    ax_tau.legend(fontsize=8)


def _figure(path: str, png: str, rows: int, draw) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .runfile import Result
    r = Result(path)
    fig, ax = plt.subplots(rows, 2, figsize=(10, 3.75 * rows), squeeze=False)
    draw(r, ax)
    s = r.scene.fluid
    fig.suptitle(f"{r.scene.preset or 'scene'}: Shields {s.shields:g}, s = {s.density_ratio:g}, R = {s.galileo_number:g}")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def summary_figure(path: str, png: str) -> str:
    """Four panels: Q(t), n(t) and ubar(t), phi/phi_b and u+ against z, tau_f+ and its parts."""
    def draw(r, ax):
        _draw_timeseries(r, ax[0, 0], ax[0, 1])
        _draw_profiles(r, ax[1, 0], ax[1, 1])
    return _figure(path, png, 2, draw)


def plot_run(path: str, folder: str | None = None) -> list[str]:
    folder = folder or os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    stem = os.path.splitext(os.path.basename(path))[0]
    out = os.path.join(folder, stem)
    return [summary_figure(path, f"{out}-summary.png"),
            _figure(path, f"{out}-timeseries.png", 1, lambda r, ax: _draw_timeseries(r, ax[0, 0], ax[0, 1])),
            _figure(path, f"{out}-profiles.png", 1, lambda r, ax: _draw_profiles(r, ax[0, 0], ax[0, 1]))]


def plot_sweep(path, png: str | None = None, x: str | None = None, quantity: str = "q_sat") -> str:
    """The flux curve of a sweep (its folder, its ``sweep.nc`` or the Dataset): ``quantity`` with its
    standard error against ``x`` (default: ``shields`` if swept, else the first parameter), one
    curve per combination of the other parameters; failed points are listed, not drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from .sweeps import open_sweep
    ds = path if hasattr(path, "data_vars") else open_sweep(path)
    if png is None:
        folder = path if isinstance(path, str) and os.path.isdir(path) else os.path.dirname(os.path.abspath(str(path)))
        png = os.path.join(folder, f"sweep-{quantity}.png")
    if quantity not in ds:
        raise ValueError(f"quantity = {quantity!r} is not in the sweep; valid: q_sat, n, ubar")
    if "point" in ds.dims:
        params = [c for c in ds.coords if c != "point"]
    else:
        params = list(ds[quantity].dims)
    if x is None:
        x = "shields" if "shields" in params else params[0]
    if x not in params:
        raise ValueError(f"x = {x!r} is not a swept parameter; valid: {', '.join(params)}")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    if "point" in ds.dims:
        others = [p for p in params if p != x]
        keys = sorted({tuple(str(ds[o].values[k]) for o in others) for k in range(ds.sizes["point"])})
        for key in keys:
            sel = [k for k in range(ds.sizes["point"]) if tuple(str(ds[o].values[k]) for o in others) == key]
            xs = np.asarray(ds[x].values[sel], dtype=float)
            order = np.argsort(xs)
            y, e = ds[quantity].values[sel][order], ds[f"{quantity}_stderr"].values[sel][order]
            label = ", ".join(f"{o} = {v}" for o, v in zip(others, key)) or None
            ax.errorbar(xs[order], y, yerr=e, marker="o", capsize=3, label=label)
    else:
        stacked = ds.stack(_curve=[d for d in ds[quantity].dims if d != x]) if len(ds[quantity].dims) > 1 else None
        if stacked is None:
            ax.errorbar(ds[x].values, ds[quantity].values, yerr=ds[f"{quantity}_stderr"].values, marker="o", capsize=3)
        else:
            for c in range(stacked.sizes["_curve"]):
                one = stacked.isel(_curve=c)
                label = ", ".join(f"{d} = {one[d].values}" for d in ds[quantity].dims if d != x)
                ax.errorbar(one[x].values, one[quantity].values, yerr=one[f"{quantity}_stderr"].values, marker="o",
                            capsize=3, label=label)
    failed = int((ds["status"].values == "failed").sum())
    names = {"q_sat": "Q = q_sat / sqrt((s-1) g d^3)", "n": "n [1/d^2]", "ubar": "ubar [sqrt(g d)]"}
    ax.set(xlabel=x, ylabel=names.get(quantity, quantity),
           title=f"sweep: {quantity} against {x}" + (f" ({failed} failed point(s) not shown)" if failed else ""))
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


__all__ = ["plot_run", "plot_sweep", "summary_figure"]
