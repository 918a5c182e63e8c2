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


def summary_figure(path: str, png: str) -> str:
    """Four panels: Q(t), n(t) and ubar(t), phi/phi_b and u+ against z, tau_f+ and its parts."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .runfile import Result
    r = Result(path)
    ts = r.timeseries
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
    q = r.estimate("q_sat")
    ax[0, 0].plot(ts["time"], ts["q_sat"], lw=1)
    if len(ts["time"]):
        ax[0, 0].axvline(ts["time"][q.start], color="0.6", ls=":", label="steady from")
        ax[0, 0].axhline(q.mean, color="C3", label=f"Q = {q.mean:.3g} ± {q.stderr:.2g}")
    ax[0, 0].set(xlabel="t [sqrt(d/g)]", ylabel="Q = q_sat / sqrt((s-1) g d^3)", title="saturated flux (Eq. 12)")
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].plot(ts["time"], ts["n"], label="n [1/d^2]")
    ax[0, 1].plot(ts["time"], ts["ubar"], label="ubar [sqrt(g d)]")
    ax[0, 1].set(xlabel="t [sqrt(d/g)]", title="moving grains (Eq. 14)")
    ax[0, 1].legend(fontsize=8)
    z, p = _steady_profiles(r)
    if p is not None:
        ax[1, 0].plot(p["phi"], z, label="phi / phi_b")
        ax[1, 0].plot(p["flux_density"] / max(np.max(p["flux_density"]), 1e-300), z, label="flux density (scaled)")
        ax2 = ax[1, 0].twiny()
        ax2.plot(p["u"], z, color="C2", label="u+")
        ax2.set_xlabel("u+ = u / u*", color="C2")
        ax[1, 0].set(ylabel="z - z_surface [d]", ylim=(max(z.min(), -8), min(z.max(), 30)), title="profiles (steady part)")
        ax[1, 0].legend(fontsize=8, loc="lower right")
        ax[1, 1].plot(p["tau_f"], z, label="tau_f+")
        ax[1, 1].plot(p["tau_viscous"], z, "--", label="viscous")
        ax[1, 1].plot(p["tau_turbulent"], z, ":", label="turbulent")
        ax[1, 1].plot(p["tau_p"], z, label="tau_p+")
        ax[1, 1].set(xlabel="stress / (rho_f u*^2)", ylabel="z - z_surface [d]",
                     ylim=(max(z.min(), -8), min(z.max(), 30)), title="momentum balance (Fig. 1)")
        ax[1, 1].legend(fontsize=8)
    s = r.scene.fluid
    fig.suptitle(f"{r.scene.preset or 'scene'}: Shields {s.shields:g}, s = {s.density_ratio:g}, R = {s.galileo_number:g}")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def plot_run(path: str, folder: str | None = None) -> list[str]:
    folder = folder or os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    stem = os.path.splitext(os.path.basename(path))[0]
    return [summary_figure(path, os.path.join(folder, f"{stem}-summary.png"))]


__all__ = ["plot_run", "summary_figure"]
