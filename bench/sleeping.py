#!/usr/bin/env python3
"""Grain sleeping's effect on q_sat and on the cost (issue 6: within 2 % on both reference scenes; not a test).

Runs a preset with sleeping off and on from the same beds (one pair per bed seed), each for
``--until`` sqrt(d/g) through one resumable pysed.sweep (rerun the same command to go on), and
prints per pair and over all pairs the relative change of q_sat (on - off) / off with its standard
error (each run's error from its autocorrelation time over its steady part; over the pairs, scaled
up by sqrt(chi^2/dof) from three pairs on when they scatter more than that), the wall time of each
run, and the verdict against ``--tolerance`` (2 %):
  resolved   |change| + 2 sigma < tolerance: sleeping keeps q_sat within the tolerance;
  exceeded   |change| - 2 sigma > tolerance: it moves q_sat by more;
  unresolved otherwise: run longer or more seeds (the error falls as 1/sqrt(time x seeds)).
Writes sleeping.json and sleeping.md into the output folder (with --from: sleeping-from.json and
sleeping-from.md, the runs' summaries in from/).
    python bench/sleeping.py --preset paper-water --shields 0.3 --until 400 --seeds 1 2 3 4
    python bench/sleeping.py --preset paper-air --shields 0.01 --until 1000
    python bench/sleeping.py --preset paper-air --from air.h5 --until 400   # from a developed state
Rerun with more seeds (or a longer --until) to tighten the error: finished runs are kept by their
summaries in bench/results/sleeping-PRESET/ (committed; the run files are not) and never rerun.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import pysed
from pysed.runfile import load_checkpoint
from pysed.sweeps import _nan_to_none

KEY = "simulation.sleep.enabled"


def spec_for(args) -> dict:
    points = [{"seed": seed, KEY: enabled} for seed in args.seeds for enabled in (False, True)]
    return {"scene": {"preset": args.preset, "shields": args.shields, "size": args.size},
            "points": points,
            "run": {"until": args.until, "sample_interval": args.sample_interval, "checkpoint_interval": 50.0,
                    "threads": args.threads}}


def change(on: float, on_err: float, off: float, off_err: float) -> tuple[float, float]:
    """(on - off) / off and its standard error (independent runs)."""
    if not (off > 0 and math.isfinite(on)):
        return math.nan, math.nan
    ratio = on / off
    return ratio - 1.0, ratio * math.hypot(on_err / on if on else math.inf, off_err / off)


def verdict(value: float, sigma: float, tolerance: float) -> str:
    if not (math.isfinite(value) and math.isfinite(sigma)):
        return "missing"
    if abs(value) + 2 * sigma < tolerance:
        return "resolved"
    if abs(value) - 2 * sigma > tolerance:
        return "exceeded"
    return "unresolved"


def analyse(ds, tolerance: float) -> dict:
    """The pairs of a sweep's results (one per bed seed)."""
    rows = {}
    for k in range(ds.sizes["point"]):
        seed = int(float(ds["seed"].values[k]))
        enabled = str(ds[KEY].values[k]) == "True"
        rows.setdefault(seed, {})["on" if enabled else "off"] = {
            "q_sat": float(ds["q_sat"].values[k]), "q_sat_stderr": float(ds["q_sat_stderr"].values[k]),
            "wall_seconds": float(ds["wall_seconds"].values[k]), "status": str(ds["status"].values[k]),
            "bed_eroded_at": float(ds["bed_eroded_at"].values[k])}
    return pair_up(rows, tolerance)


def pair_up(rows: dict, tolerance: float) -> dict:
    """Per pair (rows: {key: {"off": run, "on": run}}) the change of q_sat, then all pairs combined."""
    pairs = []
    for seed, r in sorted(rows.items()):
        if "on" not in r or "off" not in r:
            continue
        c, s = change(r["on"]["q_sat"], r["on"]["q_sat_stderr"], r["off"]["q_sat"], r["off"]["q_sat_stderr"])
        eroded = any(math.isfinite(r[x]["bed_eroded_at"]) for x in ("on", "off"))
        pairs.append({"seed": seed, "off": r["off"], "on": r["on"], "change": c, "change_stderr": s,
                      "bed_eroded": eroded,
                      "wall_ratio_on_over_off": r["on"]["wall_seconds"] / r["off"]["wall_seconds"]})
    good = [p for p in pairs if math.isfinite(p["change"]) and not p["bed_eroded"]]
    combined = combine([p["change"] for p in good], [p["change_stderr"] for p in good])
    return {"pairs": pairs, **combined, "tolerance": tolerance,
            "verdict": verdict(combined["change"], combined["change_stderr"], tolerance)}


def run_from(job: tuple) -> dict:
    """One run of a pair from a developed state: the run file ``source``'s checkpoint, with sleeping
    off or on, for ``until`` sqrt(d/g), into ``folder``; resumed if interrupted, skipped if its
    summary is there (``<name>.summary.json``, kept; the run file is not)."""
    source, enabled, until, sample_interval, threads, folder = job
    name = f"{os.path.splitext(os.path.basename(source))[0]}__sleep-{'on' if enabled else 'off'}"
    kept_path, out = os.path.join(folder, name + ".summary.json"), os.path.join(folder, name + ".h5")
    if os.path.exists(kept_path):
        with open(kept_path) as f:
            kept = json.load(f)
        if kept["until"] >= until and kept["summary"].get("status") == "finished":
            # null: NaN for the numbers (the error message stays None)
            kept["run"] = {k: math.nan if v is None and k != "error" else v for k, v in kept["run"].items()}
            return kept
    scene, _, checkpoint, _ = load_checkpoint(source)  # read only: no simulation built for it
    start, sleep = float(checkpoint["time"]), scene.simulation.sleep  # the scene's sleep options, switched
    sleep.enabled = enabled
    try:
        sim, output = pysed.resume(out, threads=threads), None
    except Exception:  # noqa: BLE001 - no run file, or one killed before its first checkpoint
        sim, output = pysed.from_checkpoint(source, threads=threads, simulation={"sleep": sleep}), out
    wall0 = time.perf_counter()
    try:
        summary = {**sim.run(start + until, output=output, sample_interval=sample_interval,
                             checkpoint_interval=min(50.0, until / 2)), "status": "finished"}
    except (pysed.InstabilityError, pysed.SolverError) as e:  # diagnosed: recorded, the pair left out; a rerun retries
        summary = {"q_sat": math.nan, "q_sat_stderr": math.nan, "time": sim.time, "status": "failed", "error": str(e)}
    run = {"q_sat": summary["q_sat"], "q_sat_stderr": summary["q_sat_stderr"], "status": summary["status"],
           "wall_seconds": time.perf_counter() - wall0, "bed_eroded_at": summary.get("bed_eroded_at", math.nan),
           "error": summary.get("error")}
    kept = {"source": os.path.abspath(source), "start_time": start, "until": until, "sleep": enabled,
            "summary": summary, "run": run, "pysed": pysed.__version__}
    with open(kept_path, "w") as f:  # strict JSON: NaN (no error, bed not eroded) as null, as the sweeps write it
        json.dump(_nan_to_none(kept), f, indent=1, default=str)
    return kept


def analyse_from(args) -> dict:
    """Off/on pairs from each run file of ``--from`` (developed states), run on a process pool."""
    from concurrent.futures import ProcessPoolExecutor
    folder = os.path.join(args.output, "from")
    os.makedirs(folder, exist_ok=True)
    jobs = [(os.path.abspath(path), enabled, args.until, args.sample_interval, args.threads, folder)
            for path in args.runfiles for enabled in (False, True)]
    with ProcessPoolExecutor(max_workers=args.workers or os.cpu_count()) as pool:
        done = list(pool.map(run_from, jobs))
    rows = {}
    for kept in done:
        key = os.path.splitext(os.path.basename(kept["source"]))[0]
        rows.setdefault(key, {})["on" if kept["sleep"] else "off"] = kept["run"]
    return pair_up(rows, args.tolerance)


def combine(values: list, errors: list) -> dict:
    """The pairs' changes combined: their weighted mean (weights 1 / error^2) with its error, and,
    from three pairs on, that error scaled by sqrt(chi^2 / dof) when the pairs scatter more than
    their errors allow (each run's error, from its autocorrelation time, misses fluctuations slower
    than the run: the scatter between pairs measures them). ``change_stderr`` is the larger one."""
    w = [1.0 / e ** 2 if e > 0 else 0.0 for e in errors]
    if not values or sum(w) <= 0:
        return {"change": math.nan, "change_stderr": math.nan, "change_stderr_runs": math.nan,
                "chi2_per_dof": math.nan}
    mean = sum(wi * v for wi, v in zip(w, values)) / sum(w)
    sigma = 1.0 / math.sqrt(sum(w))
    chi2_dof = sum(wi * (v - mean) ** 2 for wi, v in zip(w, values)) / (len(values) - 1) if len(values) > 1 else math.nan
    scaled = sigma * math.sqrt(max(chi2_dof, 1.0)) if len(values) >= 3 else sigma
    return {"change": mean, "change_stderr": scaled, "change_stderr_runs": sigma, "chi2_per_dof": chi2_dof}


def report_text(result: dict, args) -> str:
    if args.runfiles:
        title = (f"# Grain sleeping from developed states ({', '.join(os.path.basename(f) for f in args.runfiles)}), "
                 f"{args.until:g} sqrt(d/g) per run from the checkpoint, {args.threads} thread(s) per run")
    else:
        title = (f"# Grain sleeping: {args.preset} at Shields {args.shields:g}, size {args.size}, "
                 f"{args.until:g} sqrt(d/g) per run, {args.threads} thread(s) per run")
    lines = [title, "", f"| {'state' if args.runfiles else 'seed'} | q_sat off | q_sat on | change | wall off [s] | "
             "wall on [s] |", "|---|---|---|---|---|---|"]
    for p in result["pairs"]:
        lines.append(f"| {p['seed']} | {p['off']['q_sat']:.4g} +- {p['off']['q_sat_stderr']:.2g} | "
                     f"{p['on']['q_sat']:.4g} +- {p['on']['q_sat_stderr']:.2g} | "
                     f"{100 * p['change']:+.2f} % +- {100 * p['change_stderr']:.2f} | "
                     f"{p['off']['wall_seconds']:.0f} | {p['on']['wall_seconds']:.0f} |"
                     + (" bed eroded: left out" if p["bed_eroded"] else "")
                     + "".join(f" {side} failed: {p[side]['error']}" for side in ("off", "on") if p[side].get("error")))
    lines += ["", f"Over all pairs: {100 * result['change']:+.2f} % +- {100 * result['change_stderr']:.2f} "
              f"(1 sigma), tolerance {100 * result['tolerance']:g} %: **{result['verdict']}**",
              "", f"(the runs' own errors give +- {100 * result['change_stderr_runs']:.2f} %; the pairs scatter with "
              f"chi^2/dof = {result['chi2_per_dof']:.2f}, and from three pairs on the error is scaled by "
              "sqrt(chi^2/dof) when that exceeds 1)"]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-water")
    ap.add_argument("--shields", type=float, default=0.3)
    ap.add_argument("--size", default="paper")
    ap.add_argument("--until", type=float, default=1000.0, help="simulated time per run [sqrt(d/g)]")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1], help="bed seeds (one off/on pair each)")
    ap.add_argument("--from", dest="runfiles", nargs="+", metavar="RUNFILE",
                    help="instead of fresh beds, one pair from each run file's checkpoint (a developed state: "
                    "paper-air's saltation takes ~300 sqrt(d/g) to build up); --until counts from its time")
    ap.add_argument("--sample-interval", type=float, default=0.5)
    ap.add_argument("--tolerance", type=float, default=0.02, help="the allowed change of q_sat (fraction)")
    ap.add_argument("--threads", type=int, default=1, help="threads per run")
    ap.add_argument("--workers", type=int, default=None, help="Dask workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler address (default: a local cluster)")
    ap.add_argument("-o", "--output", default=None, help="default: bench/results/sleeping-PRESET (its summaries are "
                    "meant to be committed: a later session goes on from them)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.output is None:
        args.output = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f"sleeping-{args.preset}")
    os.makedirs(args.output, exist_ok=True)
    if args.runfiles:
        result = analyse_from(args)
    else:
        ds = pysed.sweep(spec_for(args), output=os.path.join(args.output, "runs"), scheduler=args.scheduler,
                         workers=args.workers, progress=not args.json)
        result = analyse(ds, args.tolerance)
    if args.runfiles:  # each state's own scene, not the command line's --preset/--shields/--size
        result["states"] = {}
        for path in args.runfiles:
            scene = load_checkpoint(path)[0]
            result["states"][os.path.splitext(os.path.basename(path))[0]] = {
                "preset": scene.preset, "shields": scene.fluid.shields, "size": scene.size,
                "normal_stiffness": scene.bed.contact.normal_stiffness}
    else:
        result.update(preset=args.preset, shields=args.shields, size=args.size)
    result.update(until=args.until, threads=args.threads, pysed=pysed.__version__)
    report = "sleeping-from" if args.runfiles else "sleeping"
    with open(os.path.join(args.output, report + ".json"), "w") as f:
        json.dump(_nan_to_none(result), f, indent=1)  # strict JSON: NaN as null
    text = report_text(result, args)
    with open(os.path.join(args.output, report + ".md"), "w") as f:
        f.write(text)
    print(json.dumps(result, indent=1) if args.json else text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
