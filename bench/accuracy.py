#!/usr/bin/env python3
"""Accuracy against cost (issue 6's benchmark 4; not a test).

Measures how far q_sat moves from a converged reference when one numerical setting at a time is
changed, in two groups (a design that keeps the sweep affordable at the paper's size, where a
difference of two runs is resolved to 2.5 % only after some 1500 sqrt(d/g) per run):

* resolution, around the REFERENCE (stiff contacts 4 k_0, dt = t_c/40, the fluid updated every 10
  steps; k_0 the preset's stiffness): the contact stiffness k_n (0.2 to 20 k_0) and dt / t_c (1/10
  to 1/80). The points beyond the reference (20 k_0, t_c/80) check that it has converged.
* cost, around the PRESET itself (k_0, t_c/20, every 50 steps): the fluid update interval, the
  averaging window, the box length, the bed depth and grain sleeping, each a point at a quarter of
  the reference's cost per sqrt(d/g). Their errors against the reference contain the preset's own
  (its point is "preset"); their change from the preset is each setting's own effect.
* the preset's "fast" settings as named now (pysed.scenes.preset(settings="fast")), where they
  combine several cost settings: points after the cost points, the named preset checked whole, on
  the preset's bed and on FAST_BEDS more (other bed seeds). Its short box (500 d) doubles a run's
  standard error, so the report's "fast" verdict is the mean over the beds.
* the reference again on REFERENCE_BEDS (other bed seeds), after the fast points: the run-to-run
  scatter at the paper's size, and a reference whose summary keeps its time series.

Every run is a point of one pysed.sweep (cached and resumable in the output folder: rerun the same
command to go on), so the points run in parallel on the Dask workers. Writes into the output folder:
  accuracy.json  one record per point: group, setting, value, q_sat +- stderr, error and its
                 uncertainty against the reference, change from the preset, wall and CPU seconds
  accuracy.md    the same as a table; the cheapest value of each setting whose error stays under
                 --target (5 %) at two standard errors, whether the reference has converged, and
                 the "fast" combination (each setting at its cheapest) with its estimated error
  pareto.png     error against CPU time (each point's, one thread a point), one colour per setting,
                 the Pareto front drawn
    python bench/accuracy.py --until 1500 -o bench/results/accuracy         # paper-water, Shields 0.3
    python bench/accuracy.py --preset paper-air --shields 0.05 -o bench/results/accuracy-air
    python bench/accuracy.py --size small --until 30 --only fluid.update_interval -o /tmp/acc  # a quick look
    python bench/accuracy.py --keep -o bench/results/accuracy   # before a session ends: carry the points in flight
    python bench/accuracy.py --until 1500 -o bench/results/accuracy --report   # the table so far (the sweep's options)
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import pysed

#: The resolution settings, varied around the reference (filled in by :func:`with_scene`).
RESOLUTION_AXES = {
    "contact.normal_stiffness": [0.2, 0.5, 1.0, 20.0],   # times the preset's stiffness k_0 (the reference: 4)
    "simulation.time_step_fraction": [0.1, 0.05, 0.0125],  # dt / t_c (the reference: 1/40)
}
#: The cost settings, varied around the preset (filled in by :func:`with_scene`).
COST_AXES = {
    "fluid.update_interval": [10, 200, 1000],
    "fluid.averaging_time": [1.0, 10.0],
    "domain.length_x": [0.1, 0.2, 0.5],  # times the preset's box length (1000 d at the paper's size)
    "bed.thickness": [4.0, 6.0],         # d (the preset's: 11 d at the paper's size)
    "simulation.sleep.enabled": [True],
}
#: Both groups, as filled in by :func:`with_scene`: the values of every axis.
AXES: dict = {}
#: The converged reference (the preset's "accurate" settings, pysed.scenes.preset(settings=
#: "accurate")), the preset (its "paper" settings) and its "fast" settings (filled in by
#: :func:`with_scene`; empty for a preset without them).
REFERENCE: dict = {}
PRESET: dict = {}
FAST: dict = {}
#: The presets that have "fast" settings (the others refuse them).
FAST_MEASURED = ("paper-water",)
#: The other beds (bed seeds; the preset's own is 1) the fast settings' point runs on. One 1500
#: sqrt(d/g) run of the fast settings' 500 d box gave +2.5 % +- 2.1 against the reference: 2 sigma
#: alone nearly fills the 5 % target. The mean of 8 independent beds has a third of one run's
#: standard error (2.0 / sqrt(8) = 0.7 %, 0.9 % with the reference's own), for 8 times the fast
#: point's cost (with dt = t_c/10, 3067 CPU s for all 8: 0.6 of the preset's single point). The
#: beds' scatter also tests each run's standard error (its estimate from the run's own correlation).
FAST_BEDS = (2, 3, 4, 5, 6, 7, 8)
#: The other beds the reference runs on too (after the fast point's beds, before the resolution
#: points). The fast point's 16 runs on 8 beds scattered 1.6 times more than their own errors say,
#: and not because of the bed (docs/speed-accuracy.md): a second reference measures that scatter
#: at the paper's size, where the sweep's verdicts stand on single runs. Its summary keeps its time
#: series (pysed.sweeps.block_series), which the first reference's, run before that, does not: a
#: comparison over a common late window (the 11 d beds relax over some 700 sqrt(d/g)) needs it.
REFERENCE_BEDS = (2,)
KEYS = ("contact.normal_stiffness", "simulation.time_step_fraction", "fluid.update_interval", "fluid.averaging_time",
        "domain.length_x", "bed.thickness", "simulation.sleep.enabled")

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
    """Fills in the preset's and the reference's settings and the axes' values from the preset's
    scene (its stiffness k_0, step, update interval, box and bed), and couples the dashpot to the
    stiffness (DAMPING)."""
    scene = pysed.scenes.preset(preset, shields=shields, size=size)
    length, thickness = scene.bed.domain.length_x, scene.bed.thickness
    c = scene.bed.contact
    DAMPING.clear()
    if c.restitution != c.restitution:  # NaN: damping from normal_damping
        if c.law != "linear":
            raise SystemExit(f"accuracy: the {c.law!r} preset sets no restitution; the stiffness axis needs one")
        DAMPING.update(gamma=c.normal_damping, k=c.normal_stiffness)
    k0 = c.normal_stiffness

    def settings(level: str) -> dict:  # the swept settings of the preset in these numerical settings
        s = pysed.scenes.preset(preset, shields=shields, size=size, settings=level)
        return {"contact.normal_stiffness": s.bed.contact.normal_stiffness,
                "simulation.time_step_fraction": s.simulation.time_step_fraction,
                "fluid.update_interval": s.fluid.update_interval, "fluid.averaging_time": s.fluid.averaging_time,
                "domain.length_x": s.bed.domain.length_x, "bed.thickness": s.bed.thickness,
                "simulation.sleep.enabled": s.simulation.sleep.enabled}
    PRESET.clear()
    PRESET.update(settings("paper"))
    REFERENCE.clear()
    REFERENCE.update(settings("accurate"))  # the reference is the accurate settings: one definition
    FAST.clear()
    if preset in FAST_MEASURED:
        FAST.update(settings("fast"))
    AXES.clear()
    AXES["contact.normal_stiffness"] = [round(f * k0, 6) for f in RESOLUTION_AXES["contact.normal_stiffness"]]
    AXES["simulation.time_step_fraction"] = list(RESOLUTION_AXES["simulation.time_step_fraction"])
    AXES["fluid.update_interval"] = [v for v in COST_AXES["fluid.update_interval"] if v != PRESET["fluid.update_interval"]]
    AXES["fluid.averaging_time"] = [v for v in COST_AXES["fluid.averaging_time"] if v != PRESET["fluid.averaging_time"]]
    AXES["domain.length_x"] = sorted({round(f * length, 6) for f in COST_AXES["domain.length_x"] if f * length >= 4.0})
    AXES["bed.thickness"] = sorted({t for t in COST_AXES["bed.thickness"] if t < thickness})
    AXES["simulation.sleep.enabled"] = list(COST_AXES["simulation.sleep.enabled"])


#: Which way is cheaper along each setting (for the "cheapest under the target" choice).
CHEAPER = {"contact.normal_stiffness": -1, "simulation.time_step_fraction": +1, "fluid.update_interval": +1,
           "fluid.averaging_time": 0, "domain.length_x": -1, "bed.thickness": -1, "simulation.sleep.enabled": +1}


def group_of(axis: str) -> str:
    return "resolution" if axis in RESOLUTION_AXES else "cost"


def relative_cost(p: dict) -> float:
    """A point's cost per sqrt(d/g) against the preset's, from its steps (dt ~ t_c ~ k_n^(-1/2)) and
    grains (box and bed); the fluid's update interval is left out: the reference (the fluid every 10
    steps) cost 3.75 times the preset's CPU time in the sweep (19173 s against 5113 s for 1500
    sqrt(d/g)), against the 4 its steps give, and the column solve took 2 % of its wall time
    (bench/scenes.py --from its run file)."""
    steps = (math.sqrt(float(p["contact.normal_stiffness"]) / PRESET["contact.normal_stiffness"])
             * PRESET["simulation.time_step_fraction"] / float(p["simulation.time_step_fraction"]))
    grains = (float(p["domain.length_x"]) / PRESET["domain.length_x"]) * (
        float(p["bed.thickness"]) + 2.0) / (PRESET["bed.thickness"] + 2.0)
    return steps * grains


def points(axes: list[str]) -> list[dict]:
    """The reference, the preset, each cost axis's values around the preset, the fast settings on
    their beds, the reference again on REFERENCE_BEDS (when every axis is swept), then each
    resolution axis's values around the reference, cheapest first (each point with the dashpot of
    its stiffness, see DAMPING). The points run in this order (two workers: the reference on one, the rest on the
    other), so a sweep cut short has the reference, the preset and the cost settings' effects first
    and the expensive checks of the reference's convergence (20 k_0, t_c/80) last."""
    def point(base, **change):
        p = dict(base, **change)
        return dict(p, **damping_for(p["contact.normal_stiffness"]))
    out = [point(REFERENCE), point(PRESET)]
    resolution = []
    for axis in axes:
        base = REFERENCE if group_of(axis) == "resolution" else PRESET
        these = [point(base, **{axis: value}) for value in AXES[axis] if value != base[axis]]
        (resolution if group_of(axis) == "resolution" else out).extend(these)
    # the preset's "fast" settings as they are named now, where they combine several cost settings
    # (one alone is a cost point already): measured right after the cost points, so the named preset
    # is checked as a whole long before the resolution points finish
    cost_axes = [a for a in AXES if group_of(a) == "cost"]
    if FAST and set(axes) >= set(cost_axes) and len(_differs(FAST, PRESET)) > 1:
        out.append(point(FAST))
        out.extend(dict(point(FAST), seed=seed) for seed in FAST_BEDS)  # (the same point name without a seed)
    if set(axes) >= set(AXES):  # (every setting swept: the reference again on other beds)
        out.extend(dict(point(REFERENCE), seed=seed) for seed in REFERENCE_BEDS)
    return out + sorted(resolution, key=relative_cost)  # (a stable sort: ties keep the axes' order)


def spec_for(args, axes, extra=()) -> dict:
    return {"scene": {"preset": args.preset, "shields": args.shields, "size": args.size},
            "points": points(axes) + list(extra),
            "run": {"until": args.until, "sample_interval": 0.5, "checkpoint_interval": 50.0, "threads": args.threads}}


def _same(a, b) -> bool:
    if isinstance(a, (bool, str)) or isinstance(b, (bool, str)) or type(a).__name__.startswith("str"):
        return str(a) == str(b)
    return float(a) == float(b)


def _value(v):
    """A setting's value as the sweep's results hold it, as a plain number or bool (a boolean
    axis, sleeping, comes back as the string 'True' or 'False')."""
    v = v.item() if hasattr(v, "item") else v
    if isinstance(v, str) and v in ("True", "False"):
        return v == "True"
    return v


def _differs(setting: dict, base: dict) -> list:
    return [key for key in KEYS if not _same(setting[key], base[key])]


def cpu_seconds(folder: str, relative_file: str) -> float:
    """A point's CPU seconds (its run file's ``cpu_seconds``: the worker's CPU time over every
    resumption; on another machine, where only the committed summary ``<name>.summary.json`` is
    left, the summary's), NaN when neither has it. The cost axis of the Pareto plot: unlike the
    wall time it does not grow when the machine runs other work beside the point."""
    import h5py
    path = os.path.join(folder, str(relative_file))
    try:
        with h5py.File(path, "r", locking=False) as h5:
            return float(h5.attrs.get("cpu_seconds", math.nan))
    except (OSError, KeyError):
        pass
    try:
        with open(os.path.splitext(path)[0] + ".summary.json") as f:
            return float(json.load(f).get("cpu_seconds", math.nan))
    except (OSError, ValueError, TypeError):
        return math.nan


LATE_GROUP = 5  # blocks of the summaries' series (pysed.sweeps.SERIES_BLOCK each) per group of the late window's error


def late_window(folder: str, relative_file: str, since: float) -> dict | None:
    """A point's q_sat over its samples from ``since`` on (the late half of the run: a slow
    relaxation of the bed makes the early part differ, docs/speed-accuracy.md), from the block
    means its summary keeps (``series``, :func:`pysed.sweeps.block_series`); its standard error
    from the scatter of groups of :data:`LATE_GROUP` consecutive blocks (50 sqrt(d/g) of 10, many
    correlation times of q_sat). None where the summary has no series or fewer than 4 groups."""
    try:
        with open(os.path.splitext(os.path.join(folder, str(relative_file)))[0] + ".summary.json") as f:
            series = json.load(f).get("series")
    except (OSError, ValueError):
        return None
    if not series or "q_sat" not in series:
        return None
    kept = [(n, q) for t, n, q in zip(series["start"], series["samples"], series["q_sat"])
            if t >= since - 1e-9 and n > 0 and q is not None and math.isfinite(q)]
    groups = [kept[i:i + LATE_GROUP] for i in range(0, len(kept) - LATE_GROUP + 1, LATE_GROUP)]
    if len(groups) < 4:
        return None
    means = [sum(n * q for n, q in g) / sum(n for n, _ in g) for g in groups]
    centre = sum(means) / len(means)
    stderr = math.sqrt(sum((m - centre) ** 2 for m in means) / (len(means) - 1) / len(means))
    mean = sum(n * q for n, q in kept) / sum(n for n, _ in kept)  # every sample (a last, short group too)
    return {"since": since, "q_sat": mean, "q_sat_stderr": stderr, "groups": len(groups),
            "group_width": LATE_GROUP * float(series.get("block", math.nan))}


def late_lines(rows) -> list:
    """The late-half table: each point whose summary keeps its series, its q_sat over the second
    half of its run against its whole steady part's, and, where a reference keeps its series too,
    the error of the late halves (the mean of the references' late halves: bed 1's and bed 2's)."""
    late = [r for r in rows if r.get("late") and r["status"] == "finished"]
    if not late:
        return []
    refs = [r["late"] for r in late if r["setting"] == "reference"]
    ref_q = sum(x["q_sat"] for x in refs) / len(refs) if refs else math.nan
    ref_err = math.sqrt(sum(x["q_sat_stderr"] ** 2 for x in refs)) / len(refs) if refs else math.nan
    lines = ["", "Late halves (t from half the run's length on), for the points whose summaries keep their block "
             "means: q_sat there, its shift from the point's whole steady part, and its error against the "
             + (f"references' late halves ({len(refs)} of them, q_sat {ref_q:.4g} +- {ref_err:.2g})" if refs else
                "reference's late half (none kept yet: the reference on bed 2 will have it)") + ".", "",
             "| setting | value | q_sat, late half | shift from the whole | error vs reference, late halves |",
             "|---|---|---|---|---|"]
    for r in late:
        x = r["late"]
        shift = (x["q_sat"] - r["q_sat"]) / r["q_sat"]
        if refs and r["setting"] != "reference":
            error = f"{100 * (x['q_sat'] / ref_q - 1):+.1f} % +- {100 * math.hypot(x['q_sat_stderr'], ref_err) / ref_q:.1f}"
        else:
            error = ""
        lines.append(f"| {r['setting']} | {r['value']} | {x['q_sat']:.4g} +- {x['q_sat_stderr']:.2g} (t >= {x['since']:.0f}, "
                     f"{x['groups']} x {x['group_width']:g} sqrt(d/g)) | {100 * shift:+.1f} % | {error} |")
    return lines


def analyse(ds, axes, target: float, folder: str | None = None) -> tuple[list[dict], dict]:
    """The rows (one per point) and the cheapest value of each axis whose error against the
    reference stays under ``target`` at two standard errors. ``folder``: the sweep's output, where
    the points' run files give their CPU seconds."""
    rows = []
    coords = {k: ds[k].values if k in ds.coords else None for k in KEYS}
    seeds = ds["seed"].values if "seed" in ds.coords else None  # 'None' (the preset's bed) or the seed
    index = {}
    for k in range(ds.sizes["point"]):
        setting = {key: (coords[key][k] if coords[key] is not None else REFERENCE[key]) for key in KEYS}
        from_ref, from_preset = _differs(setting, REFERENCE), _differs(setting, PRESET)
        if not from_ref:
            name, value, group = "reference", None, "reference"
        elif not from_preset:
            name, value, group = "preset", None, "preset"
        elif len(from_ref) == 1 and group_of(from_ref[0]) == "resolution":
            name, value, group = from_ref[0], setting[from_ref[0]], "resolution"
        elif len(from_preset) == 1:
            name, value, group = from_preset[0], setting[from_preset[0]], "cost"
        else:
            name, value, group = "fast", None, "combined"  # every cost setting at its cheapest (see main)
        seed = _bed_seed(seeds[k] if seeds is not None else None)
        if name == "fast" or (name == "reference" and seed != 1):  # (the reference is the one on bed 1)
            value = f"bed {seed}"
        rows.append({"group": group, "setting": name, "value": value, "bed_seed": seed,
                     "q_sat": float(ds["q_sat"].values[k]), "q_sat_stderr": float(ds["q_sat_stderr"].values[k]),
                     "wall_seconds": float(ds["wall_seconds"].values[k]), "time": float(ds["time"].values[k]),
                     "cpu_seconds": (cpu_seconds(folder, ds["file"].values[k]) if folder and "file" in ds
                                     else math.nan),
                     "late": (late_window(folder, ds["file"].values[k], 0.5 * float(ds["time"].values[k]))
                              if folder and "file" in ds and math.isfinite(float(ds["time"].values[k])) else None),
                     "drift": float(ds["q_sat_drift"].values[k]) if "q_sat_drift" in ds else math.nan,
                     "status": str(ds["status"].values[k])})
        if seed == 1 or name not in ("reference", "preset"):
            index.setdefault(name, rows[-1])
    ref, pre = index.get("reference"), index.get("preset")
    for r in rows:
        r["error"] = r["error_uncertainty"] = r["change_from_preset"] = r["change_uncertainty"] = math.nan
        if ref and ref["q_sat"] > 0 and math.isfinite(r["q_sat"]):
            r["error"] = (r["q_sat"] - ref["q_sat"]) / ref["q_sat"]
            r["error_uncertainty"] = (math.hypot(r["q_sat_stderr"], ref["q_sat_stderr"]) / ref["q_sat"]
                                      if r is not ref else 0.0)
        if r["group"] == "cost" and pre and pre["q_sat"] > 0 and math.isfinite(r["q_sat"]):
            r["change_from_preset"] = (r["q_sat"] - pre["q_sat"]) / pre["q_sat"]
            r["change_uncertainty"] = math.hypot(r["q_sat_stderr"], pre["q_sat_stderr"]) / pre["q_sat"]
        r["value"] = _value(r["value"])
    beds = [r for r in rows if r["setting"] == "fast"]
    if len(beds) > 1:  # (the mean right after its beds)
        rows.insert(rows.index(beds[-1]) + 1, mean_over_beds(beds, ref))
    cheapest = {}
    for axis in axes:
        cands = [r for r in rows if r["setting"] == axis and abs(r["error"]) + 2 * r["error_uncertainty"] < target]
        base = REFERENCE if group_of(axis) == "resolution" else PRESET
        if group_of(axis) == "resolution" and ref and math.isfinite(ref["q_sat"]) and ref["q_sat"] > 0:
            cands.append({"value": base[axis]})  # the reference's own value: no error by definition
        if pre and abs(pre["error"]) + 2 * pre["error_uncertainty"] < target:
            cands.append({"value": PRESET[axis]})  # the preset's own value passes too (with its other settings)
        if CHEAPER[axis] and cands:
            pick = max(cands, key=lambda r: CHEAPER[axis] * float(r["value"]))
            cheapest[axis] = pick["value"]
    return rows, cheapest


def _bed_seed(v) -> int:
    """A point's bed seed as the sweep's results hold it (a number, or 'None' where the point keeps
    the preset's bed, seed 1)."""
    v = v.item() if hasattr(v, "item") else v
    if v is None or (isinstance(v, str) and v in ("None", "nan", "")) or (isinstance(v, float) and v != v):
        return 1
    return int(float(v))


def mean_over_beds(beds: list[dict], ref: dict | None) -> dict:
    """The fast settings' point on several beds as one row: the mean q_sat of the finished beds,
    their summed cost; "finished" once every bed has, else the mean so far ("k of n beds"). Its
    standard error is the larger of the runs' own, sqrt(sum stderr_i^2) / n (independent beds),
    and, from three beds on, the beds' scatter, sample standard deviation / sqrt(n): a run's error
    comes from its own correlation time and can be too small; the scatter tests it (``scatter``
    against ``mean_stderr``, the runs' mean standard error)."""
    done = [r for r in beds if r["status"] == "finished" and math.isfinite(r["q_sat"])]
    n = len(done)
    row = {"group": "combined", "setting": "fast, mean over beds", "value": f"{n} of {len(beds)} beds",
           "bed_seed": None, "q_sat": math.nan, "q_sat_stderr": math.nan, "wall_seconds": math.nan,
           "time": min((r["time"] for r in beds), default=math.nan), "cpu_seconds": math.nan,
           "status": "finished" if n == len(beds) else ("partial" if n else "unfinished"),
           "error": math.nan, "error_uncertainty": math.nan, "change_from_preset": math.nan,
           "change_uncertainty": math.nan, "scatter": math.nan, "mean_stderr": math.nan, "drift": math.nan}
    if not n:
        return row
    q = [r["q_sat"] for r in done]
    row["q_sat"] = sum(q) / n
    row["beds"] = n
    row["q_sat_stderr"] = math.sqrt(sum(r["q_sat_stderr"] ** 2 for r in done)) / n
    row["wall_seconds"] = sum(r["wall_seconds"] for r in done)
    row["cpu_seconds"] = sum(r.get("cpu_seconds", math.nan) for r in done)
    row["mean_stderr"] = sum(r["q_sat_stderr"] for r in done) / n
    row["drift"] = sum(r.get("drift", math.nan) for r in done) / n  # (the beds' mean drift score)
    if n > 1:
        row["scatter"] = math.sqrt(sum((x - row["q_sat"]) ** 2 for x in q) / (n - 1))
    if n >= 3:
        row["q_sat_stderr"] = max(row["q_sat_stderr"], row["scatter"] / math.sqrt(n))
    if ref and ref["q_sat"] > 0:
        row["error"] = (row["q_sat"] - ref["q_sat"]) / ref["q_sat"]
        row["error_uncertainty"] = math.hypot(row["q_sat_stderr"], ref["q_sat_stderr"]) / ref["q_sat"]
    return row


def convergence(rows, target: float) -> dict:
    """Whether the reference has converged along the resolution axes: its refined point (beyond the
    reference: stiffer, a finer step) is within half the target of it at two standard errors
    ("converged"), differs from it by more than two standard errors ("not converged"), or neither
    ("unresolved": longer runs needed). {axis: (value, error, uncertainty, verdict)}"""
    out = {}
    for axis, finer in (("contact.normal_stiffness", max), ("simulation.time_step_fraction", min)):
        sel = [r for r in rows if r["setting"] == axis and math.isfinite(r["error"])]
        if not sel:
            continue
        r = finer(sel, key=lambda r: float(r["value"]))
        if (axis == "contact.normal_stiffness" and float(r["value"]) <= REFERENCE[axis]) or \
                (axis == "simulation.time_step_fraction" and float(r["value"]) >= REFERENCE[axis]):
            continue
        if abs(r["error"]) + 2 * r["error_uncertainty"] < 0.5 * target:
            verdict = "converged"
        elif abs(r["error"]) > 2 * r["error_uncertainty"]:
            verdict = "not converged"
        else:
            verdict = "unresolved"
        out[axis] = (r["value"], r["error"], r["error_uncertainty"], verdict)
    return out


def relaxation_lines(rows) -> list:
    """What the points' drift scores say (each point's q_sat_drift: the two halves of its steady
    part apart, in standard errors; a stationary series gives 0 +- 1): when their mean over the
    finished points is more than 2 / sqrt(n) from 0, q_sat was still relaxing over the runs, and
    points whose steady parts start at different times differ by more than their error bars say
    (paper-water's 11 d beds compact under the flow over some 700 sqrt(d/g): docs/speed-accuracy.md)."""
    drifts = [r["drift"] for r in rows if r["status"] == "finished" and r["setting"] != "fast, mean over beds"
              and math.isfinite(r.get("drift", math.nan))]
    if len(drifts) < 3:
        return []
    mean = sum(drifts) / len(drifts)
    if abs(mean) * math.sqrt(len(drifts)) <= 2.0:
        return []
    return ["", f"The points' drift scores (the last column: the two halves of each point's steady part apart, in "
            f"standard errors; 0 +- 1 for a stationary series) average {mean:+.2f} over {len(drifts)} points, "
            f"{abs(mean) * math.sqrt(len(drifts)):.1f} standard errors from 0: q_sat was still "
            + ("falling" if mean < 0 else "rising") + " over the runs. Points whose steady parts start at different "
            "times then differ by more than their error bars say (docs/speed-accuracy.md: a slow relaxation of the bed)."]


def fast_point(cheapest: dict) -> dict:
    """The "fast" combination: the preset with every cost setting and the stiffness and step at
    their cheapest values under the target."""
    p = dict(PRESET)
    p.update({k: v for k, v in cheapest.items()})
    return dict(p, **damping_for(p["contact.normal_stiffness"]))


def write_outputs(rows, cheapest, folder, target, args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    conv = convergence(rows, target)
    # the fast settings' verdict: the mean over its beds where it has several, else its one point
    fast = next((r for r in rows if r["setting"] == "fast, mean over beds"),
                next((r for r in rows if r["setting"] == "fast"), None))
    with open(os.path.join(folder, "accuracy.json"), "w") as f:
        json.dump({"preset": args.preset, "shields": args.shields, "size": args.size, "until": args.until,
                   "reference": REFERENCE, "preset_settings": PRESET, "fast_settings": FAST, "damping": DAMPING,
                   "target": target,
                   "cheapest_under_target": cheapest, "reference_convergence": conv,
                   "fast": fast_point(cheapest) if fast else None, "points": rows}, f, indent=1, default=str)
    lines = [f"# Accuracy against cost: {args.preset}, Shields {args.shields:g}, size {args.size}, "
             f"{args.until:g} sqrt(d/g) per point", "",
             "Reference: " + ", ".join(f"{k} = {v}" for k, v in REFERENCE.items()) + ". ",
             "Preset: " + ", ".join(f"{k} = {v}" for k, v in PRESET.items()) + ". "
             + (f"The dashpot follows the stiffness, normal_damping = {DAMPING['gamma']:g} sqrt(k_n / {DAMPING['k']:g}) "
                "(every pair keeps the preset's restitution)." if DAMPING else
                "The preset gives the restitution, kept at every stiffness."), "",
             "Resolution settings vary around the reference, cost settings around the preset (their error against the "
             "reference contains the preset's own; the last column is the setting's own effect).", "",
             "| group | setting | value | q_sat | error vs reference | change from preset | wall [s] | CPU [s] | drift |",
             "|---|---|---|---|---|---|---|---|---|"]
    # an interim report (--report) has points still running or not started; a sweep's own run has
    # none (a failed point is a result: its row says so)
    runs = [r for r in rows if r["setting"] != "fast, mean over beds"]  # (the mean is not a point of its own)
    unfinished = [r for r in runs if r["status"] in ("unfinished", "missing")]
    if unfinished:
        lines[1:1] = ["", f"**Interim** (`--report`): {len(runs) - len(unfinished)} of {len(runs)} points finished; the "
                      "others are still running or not started, and what follows from them is not known yet."]
    for r in rows:
        if r["status"] not in ("finished", "partial"):
            where = f"at t = {r['time']:.0f}" if math.isfinite(r["time"]) else ""
            lines.append(f"| {r['group']} | {r['setting']} | {r['value']} | {r['status']} {where} | | | | | |")
            continue
        change = (f"{100 * r['change_from_preset']:+.1f} % +- {100 * r['change_uncertainty']:.1f}"
                  if math.isfinite(r["change_from_preset"]) else "")
        error = (f"{100 * r['error']:+.1f} % +- {100 * r['error_uncertainty']:.1f}" if math.isfinite(r["error"])
                 else "(no reference yet)")
        lines.append(f"| {r['group']} | {r['setting']} | {r['value']} | {r['q_sat']:.4g} +- {r['q_sat_stderr']:.2g} | "
                     f"{error} | {change} | "
                     f"{r['wall_seconds']:.0f} | {r.get('cpu_seconds', math.nan):.0f} | "
                     + (f"{r['drift']:+.1f} |" if math.isfinite(r.get("drift", math.nan)) else " |"))
    lines += ["", ("So far, of the finished points only: c" if unfinished else "C")
              + f"heapest value of each setting with |error| + 2 sigma < {100 * target:g} %: "
              + (", ".join(f"{k} = {v}" for k, v in cheapest.items()) or "none resolved")]
    for axis, (value, err, unc, verdict) in conv.items():
        lines.append(f"Reference along {axis}: {verdict} (at {value}: {100 * err:+.2f} % +- {100 * unc:.2f})")
    if FAST:
        drift = [f"{k} = {FAST[k]} (the measurement: {cheapest[k]})" for k in cheapest if not _same(FAST[k], cheapest[k])]
        lines.append("The \"fast\" settings (pysed.scenes.preset(settings=\"fast\")) "
                     + ("are the cheapest values above." if not drift else "differ from them: " + ", ".join(drift)
                        + "; update FAST_* in libsed/include/libsed/scene.hpp"))
    if fast is not None and fast["status"] not in ("finished", "partial"):
        lines.append(f"The fast settings' own point: {fast['status']}.")
    elif fast is not None:
        passes = abs(fast["error"]) + 2 * fast["error_uncertainty"] < target
        lines.append(("So far the f" if fast["status"] == "partial" else "The f") + "ast settings' own point"
                     + (f" (the mean over {fast['value']})" if fast["setting"] != "fast" else "")
                     + f": error {100 * fast['error']:+.1f} % +- {100 * fast['error_uncertainty']:.1f} against the "
                     f"reference, {fast.get('cpu_seconds', math.nan):.0f} CPU s: "
                     + ("within" if passes else "not resolved within") + f" the {100 * target:g} % target at two "
                     "standard errors.")
        if math.isfinite(fast.get("scatter", math.nan)):
            lines.append(f"The beds' q_sat scatter by {fast['scatter']:.3g} (sample standard deviation) against a "
                         f"mean standard error of {fast['mean_stderr']:.3g} per run (the runs' own estimate, from their "
                         f"correlation times: {fast['scatter'] / fast['mean_stderr']:.2f} times it); the mean's "
                         f"standard error, {fast['q_sat_stderr']:.2g}, is the larger of the two estimates.")
    lines += relaxation_lines(rows)
    lines += late_lines(rows)
    sigmas = sorted(r["error_uncertainty"] for r in rows if math.isfinite(r["error_uncertainty"])
                    and r["setting"] not in ("reference", "fast, mean over beds"))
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
    # the cost: CPU seconds where every point has them (one thread a point: its time alone on a
    # core, whatever else ran beside it), else the wall time
    rows = [r for r in rows if r["status"] == "finished"]  # (an interim report's others have no cost yet)
    cpu = all(math.isfinite(r.get("cpu_seconds", math.nan)) for r in rows)
    cost_key, cost_label = ("cpu_seconds", "CPU time per point [s]") if cpu else ("wall_seconds", "wall time per point [s]")
    def cost(r):  # the mean over the fast point's beds at the cost of one of its runs (as the others)
        return r[cost_key] / r["beds"] if r.get("beds") else r[cost_key]
    for axis in sorted({r["setting"] for r in rows}):
        sel = [r for r in rows if r["setting"] == axis]
        label = axis + (" (cost per bed)" if axis == "fast, mean over beds" else "")
        ax.errorbar([cost(r) for r in sel], [100 * abs(r["error"]) for r in sel],
                    yerr=[100 * r["error_uncertainty"] for r in sel], marker="o", ls="none", capsize=2, label=label)
    front = sorted((r for r in rows if math.isfinite(r["error"])), key=cost)
    best, fx, fy = math.inf, [], []
    for r in front:
        if abs(r["error"]) < best:
            best = abs(r["error"])
            fx.append(cost(r))
            fy.append(100 * best)
    ax.step(fx, fy, where="post", color="k", lw=1, label="Pareto front")
    ax.axhline(100 * target, color="0.5", ls=":", label=f"{100 * target:g} % target")
    if front:
        ax.set(xscale="log")
    else:  # an interim report before the reference has finished: no error is known yet
        ax.text(0.5, 0.5, "no error against the reference yet (it has not finished)", transform=ax.transAxes,
                ha="center", va="center")
    ax.set(xlabel=cost_label, ylabel="|q_sat error| [%]",
           title=f"accuracy against cost, {args.preset} at Shields {args.shields:g}")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "pareto.png"), dpi=100)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-water")
    ap.add_argument("--shields", type=float, default=0.3)
    ap.add_argument("--size", default="paper")
    ap.add_argument("--until", type=float, default=300.0,
                    help="simulated time per point [sqrt(d/g)]; at the paper's size 1500 resolves errors up to 2.5 %%")
    ap.add_argument("--only", nargs="+", choices=list(KEYS), help="vary only these settings")
    ap.add_argument("--target", type=float, default=0.05, help="the error to stay under (fraction)")
    ap.add_argument("--threads", type=int, default=1, help="threads per point")
    ap.add_argument("--workers", type=int, default=None, help="Dask workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler address (default: a local cluster)")
    ap.add_argument("-o", "--output", default=os.path.join("bench", "results", "accuracy"),
                    help="default bench/results/accuracy: its summaries are meant to be committed (a later session "
                    "goes on from them; the run files stay out of git)")
    ap.add_argument("--json", action="store_true", help="print the records as JSON")
    ap.add_argument("--keep", action="store_true", help="carry the unfinished points into OUTPUT/runs/in-progress/ "
                    "(a few MB each, meant to be committed: the next run, on any machine, resumes them) and stop; "
                    "safe while the sweep runs")
    ap.add_argument("--report", action="store_true", help="write the table and the plot from the points finished so "
                    "far (pysed.sweeps.results), marked interim, and stop: runs nothing, safe while the sweep runs")
    args = ap.parse_args(argv)
    if args.keep:
        print(f"{pysed.sweeps.keep(os.path.join(args.output, 'runs'))} unfinished point(s) carried into "
              f"{os.path.join(args.output, 'runs', 'in-progress')}")
        return 0
    with_scene(args.preset, args.shields, args.size)
    axes = args.only or list(AXES)
    os.makedirs(args.output, exist_ok=True)

    def run(extra=()):
        ds = pysed.sweep(spec_for(args, axes, extra), output=os.path.join(args.output, "runs"), scheduler=args.scheduler,
                         workers=args.workers, progress=not args.json)
        return ds, *analyse(ds, axes, args.target, os.path.join(args.output, "runs"))
    if args.report:  # the points finished so far, nothing run
        rows, cheapest = analyse(pysed.sweeps.results(spec_for(args, axes), output=os.path.join(args.output, "runs")),
                                 axes, args.target, os.path.join(args.output, "runs"))
    else:
        ds, rows, cheapest = run()
        # every axis chosen (the averaging window has no cheaper side): the combination is run too, to
        # see that the settings' errors do not add up past the target
        # (not when it is a point already run: the preset, the reference, or one of an axis's points)
        every = [a for a in AXES if CHEAPER[a]]
        fast = fast_point(cheapest) if all(a in cheapest for a in every) else None
        if set(axes) >= set(every) and fast is not None and all(_differs(fast, p) for p in points(axes)):
            ds, rows, cheapest = run([fast])
    write_outputs(rows, cheapest, args.output, args.target, args)
    if args.json:
        print(json.dumps({"points": rows, "cheapest_under_target": cheapest}, default=str))
    else:
        print(open(os.path.join(args.output, "accuracy.md")).read())
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:  # the sweep has let its points in flight checkpoint and stop
        print("accuracy: interrupted; the points in flight stopped at their checkpoints (rerun the same command to "
              "go on, or --keep -o OUTPUT to carry them into OUTPUT/runs/in-progress/)", file=sys.stderr)
        sys.exit(130)
