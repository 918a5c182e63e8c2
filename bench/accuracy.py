#!/usr/bin/env python3
"""Accuracy against cost (issue 6's benchmark 4; not a test).

Measures how far q_sat moves from a converged reference when one numerical setting at a time is
made cheaper: the contact stiffness k_n, the time step dt / t_c, the fluid update interval, the
averaging window, the box length, the bed depth and grain sleeping. Every run is a point of one
pysed.sweep (cached and resumable in the output folder: rerun the same command to go on), so the
points run in parallel on the Dask workers. Writes into the output folder:
  accuracy.json  one record per point: setting, value, q_sat +- stderr, error and its uncertainty
                 against the reference, wall and CPU seconds
  accuracy.md    the same as a table, with the cheapest value of each setting whose error stays
                 under --target (5 %) at two standard errors
  pareto.png     error against wall time, one colour per setting, the Pareto front drawn
    python bench/accuracy.py -o bench/results/accuracy                      # paper-water, Shields 0.3
    python bench/accuracy.py --preset paper-air --shields 0.05 -o bench/results/accuracy-air
    python bench/accuracy.py --size small --until 30 --only fluid.update_interval -o /tmp/acc  # a quick look
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import pysed

#: The settings varied one at a time, and their values (the reference's value is one of them).
AXES = {
    "contact.normal_stiffness": [1e3, 1e4, 1e5, 1e6],
    "simulation.time_step_fraction": [0.1, 0.05, 0.02, 0.01],
    "fluid.update_interval": [10, 50, 200, 1000],
    "fluid.averaging_time": [0.0, 1.0, 10.0],
    "domain.length_x": [0.1, 0.2, 0.5, 1.0],  # times the preset's box length (1000 d at the paper's size)
    "bed.thickness": [4.0, 6.0, 1.0],         # d; 1.0: the preset's thickness (11 d at the paper's size)
    "simulation.sleep.enabled": [False, True],
}
#: The converged reference: stiff contacts, a fine step, a fluid updated often, the preset's box
#: and bed (filled in by :func:`with_scene`).
REFERENCE = {"contact.normal_stiffness": 1e5, "simulation.time_step_fraction": 0.02, "fluid.update_interval": 10,
             "fluid.averaging_time": 0.0, "domain.length_x": None, "bed.thickness": None,
             "simulation.sleep.enabled": False}


#: How the preset's dashpot follows the stiffness (filled in by :func:`with_scene`): for a linear
#: law with a fixed damping gamma_n, gamma_n = gamma_0 sqrt(k_n / k_0), which keeps every pair's
#: damping ratio, hence its restitution, at the preset's (a fixed dashpot would make stiffer
#: contacts more elastic: paper-water's 4.7 gives two mean grains e = 0.86 at k_n = 5000 and 0.97
#: at 1e5, a change of physics mixed into the numerical error). Empty when the preset gives the
#: restitution itself (paper-air), which the law then keeps at any stiffness.
DAMPING: dict = {}


def damping_for(stiffness: float) -> dict:
    """The contact settings that go with ``stiffness`` at every point (see DAMPING)."""
    if not DAMPING:
        return {}
    return {"contact.normal_damping": round(DAMPING["gamma"] * math.sqrt(float(stiffness) / DAMPING["k"]), 9)}


def with_scene(preset: str, shields: float, size: str) -> None:
    """Sets the box length and bed thickness of the reference and their axes from the preset's
    scene, puts the preset's own stiffness on the stiffness axis and couples the dashpot to the
    stiffness (DAMPING)."""
    scene = pysed.scenes.preset(preset, shields=shields, size=size)
    length, thickness = scene.bed.domain.length_x, scene.bed.thickness
    c = scene.bed.contact
    DAMPING.clear()
    if c.restitution != c.restitution:  # NaN: damping from normal_damping
        if c.law != "linear":
            raise SystemExit(f"accuracy: the {c.law!r} preset sets no restitution; the stiffness axis needs one")
        DAMPING.update(gamma=c.normal_damping, k=c.normal_stiffness)
    AXES["contact.normal_stiffness"] = sorted(set(AXES["contact.normal_stiffness"]) | {c.normal_stiffness})
    AXES["domain.length_x"] = sorted({round(f * length, 6) for f in (0.1, 0.2, 0.5, 1.0) if f * length >= 4.0})
    AXES["bed.thickness"] = sorted({min(t, thickness) for t in (4.0, 6.0)} | {thickness})
    REFERENCE["domain.length_x"], REFERENCE["bed.thickness"] = length, thickness
#: Which way is cheaper along each setting (for the "cheapest under the target" choice).
CHEAPER = {"contact.normal_stiffness": -1, "simulation.time_step_fraction": +1, "fluid.update_interval": +1,
           "fluid.averaging_time": 0, "domain.length_x": -1, "bed.thickness": -1, "simulation.sleep.enabled": +1}


def points(axes: list[str], reference: dict) -> list[dict]:
    """The reference, then the reference with one setting changed, for each value of each axis
    (each point with the dashpot of its stiffness, see DAMPING)."""
    def point(**change):
        p = dict(reference, **change)
        return dict(p, **damping_for(p["contact.normal_stiffness"]))
    return [point()] + [point(**{axis: value}) for axis in axes for value in AXES[axis] if value != reference[axis]]


def spec_for(args, axes) -> dict:
    return {"scene": {"preset": args.preset, "shields": args.shields, "size": args.size},
            "points": points(axes, REFERENCE),
            "run": {"until": args.until, "sample_interval": 0.5, "checkpoint_interval": 50.0, "threads": args.threads}}


def _same(a, b) -> bool:
    if isinstance(a, (bool, str)) or isinstance(b, (bool, str)) or type(a).__name__.startswith("str"):
        return str(a) == str(b)
    return float(a) == float(b)


def analyse(ds, axes, target: float) -> tuple[list[dict], dict]:
    rows = []
    keys = list(REFERENCE)
    coords = {k: ds[k].values if k in ds.coords else None for k in keys}
    ref_k = None
    for k in range(ds.sizes["point"]):
        setting = {key: (coords[key][k] if coords[key] is not None else REFERENCE[key]) for key in keys}
        diff = [key for key in keys if not _same(setting[key], REFERENCE[key])]
        rows.append({"setting": diff[0] if diff else "reference", "value": setting[diff[0]] if diff else None,
                     "q_sat": float(ds["q_sat"].values[k]), "q_sat_stderr": float(ds["q_sat_stderr"].values[k]),
                     "wall_seconds": float(ds["wall_seconds"].values[k]), "status": str(ds["status"].values[k])})
        if not diff:
            ref_k = k
    ref = rows[ref_k] if ref_k is not None else None
    for r in rows:
        if ref and ref["q_sat"] > 0 and math.isfinite(r["q_sat"]):
            r["error"] = (r["q_sat"] - ref["q_sat"]) / ref["q_sat"]
            r["error_uncertainty"] = math.hypot(r["q_sat_stderr"], ref["q_sat_stderr"]) / ref["q_sat"]
        else:
            r["error"] = r["error_uncertainty"] = math.nan
        r["value"] = r["value"].item() if hasattr(r["value"], "item") else r["value"]
    cheapest = {}
    for axis in axes:
        cands = [r for r in rows if r["setting"] == axis and abs(r["error"]) + 2 * r["error_uncertainty"] < target]
        if CHEAPER[axis] and cands:
            pick = max(cands, key=lambda r: CHEAPER[axis] * float(r["value"]))
            cheapest[axis] = pick["value"]
    return rows, cheapest


def write_outputs(rows, cheapest, folder, target, args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    with open(os.path.join(folder, "accuracy.json"), "w") as f:
        json.dump({"preset": args.preset, "shields": args.shields, "size": args.size, "until": args.until,
                   "reference": REFERENCE, "damping": DAMPING, "target": target, "cheapest_under_target": cheapest, "points": rows},
                  f, indent=1, default=str)
    lines = [f"# Accuracy against cost: {args.preset}, Shields {args.shields:g}, size {args.size}, "
             f"{args.until:g} sqrt(d/g) per point", "",
             "Reference: " + ", ".join(f"{k} = {v}" for k, v in REFERENCE.items()) + ". "
             + (f"The dashpot follows the stiffness, normal_damping = {DAMPING['gamma']:g} sqrt(k_n / {DAMPING['k']:g}) "
                "(every pair keeps the preset's restitution)." if DAMPING else
                "The preset gives the restitution, kept at every stiffness."), "",
             "| setting | value | q_sat | error vs reference | wall [s] |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['setting']} | {r['value']} | {r['q_sat']:.4g} +- {r['q_sat_stderr']:.2g} | "
                     f"{100 * r['error']:+.1f} % +- {100 * r['error_uncertainty']:.1f} | {r['wall_seconds']:.0f} |")
    lines += ["", f"Cheapest value of each setting with |error| + 2 sigma < {100 * target:g} %: "
              + (", ".join(f"{k} = {v}" for k, v in cheapest.items()) or "none resolved")]
    sigmas = sorted(r["error_uncertainty"] for r in rows if math.isfinite(r["error_uncertainty"]) and r["setting"] != "reference")
    two_sigma = 2 * sigmas[len(sigmas) // 2] if sigmas else 0.0  # the median point's
    if two_sigma > 0.5 * target:
        # the noise, not the settings, decides: say how much longer the runs must be
        factor = (two_sigma / (0.5 * target)) ** 2
        lines += ["", f"The runs are too short to resolve the target: the median 2-sigma uncertainty of an error is "
                  f"{100 * two_sigma:.1f} %, so only errors below {100 * (target - two_sigma):.1f} % could pass. Errors up "
                  f"to half the target need runs about {factor:.1f} times longer (--until {args.until * factor:.0f}; the "
                  "uncertainty falls as the square root of the run)."]
    with open(os.path.join(folder, "accuracy.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for axis in sorted({r["setting"] for r in rows}):
        sel = [r for r in rows if r["setting"] == axis]
        ax.errorbar([r["wall_seconds"] for r in sel], [100 * abs(r["error"]) for r in sel],
                    yerr=[100 * r["error_uncertainty"] for r in sel], marker="o", ls="none", capsize=2, label=axis)
    front = sorted((r for r in rows if math.isfinite(r["error"])), key=lambda r: r["wall_seconds"])
    best, fx, fy = math.inf, [], []
    for r in front:
        if abs(r["error"]) < best:
            best = abs(r["error"])
            fx.append(r["wall_seconds"])
            fy.append(100 * best)
    ax.step(fx, fy, where="post", color="k", lw=1, label="Pareto front")
    ax.axhline(100 * target, color="0.5", ls=":", label=f"{100 * target:g} % target")
    ax.set(xscale="log", xlabel="wall time per point [s]", ylabel="|q_sat error| [%]",
           title=f"accuracy against cost, {args.preset} at Shields {args.shields:g}")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "pareto.png"), dpi=100)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-water")
    ap.add_argument("--shields", type=float, default=0.3)
    ap.add_argument("--size", default="paper")
    ap.add_argument("--until", type=float, default=300.0, help="simulated time per point [sqrt(d/g)]")
    ap.add_argument("--only", nargs="+", choices=list(AXES), help="vary only these settings")
    ap.add_argument("--target", type=float, default=0.05, help="the error to stay under (fraction)")
    ap.add_argument("--threads", type=int, default=1, help="threads per point")
    ap.add_argument("--workers", type=int, default=None, help="Dask workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler address (default: a local cluster)")
    ap.add_argument("-o", "--output", default=os.path.join("bench", "results", "accuracy"),
                    help="default bench/results/accuracy: its summaries are meant to be committed (a later session "
                    "goes on from them; the run files stay out of git)")
    ap.add_argument("--json", action="store_true", help="print the records as JSON")
    args = ap.parse_args(argv)
    axes = args.only or list(AXES)
    with_scene(args.preset, args.shields, args.size)
    os.makedirs(args.output, exist_ok=True)
    ds = pysed.sweep(spec_for(args, axes), output=os.path.join(args.output, "runs"), scheduler=args.scheduler,
                     workers=args.workers, progress=not args.json)
    rows, cheapest = analyse(ds, axes, args.target)
    write_outputs(rows, cheapest, args.output, args.target, args)
    if args.json:
        print(json.dumps({"points": rows, "cheapest_under_target": cheapest}, default=str))
    else:
        print(open(os.path.join(args.output, "accuracy.md")).read())
    return 0


if __name__ == "__main__":
    sys.exit(main())
