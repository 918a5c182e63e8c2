#!/usr/bin/env python3
"""Time to solution: wall time until the saturated flux q_sat is known to a relative standard error
(issue 6's benchmark 3; not a test).

Runs a preset from a fresh bed until q_sat's standard error over its steady part (the initial
transient detected and dropped, the error from the autocorrelation time: pysed.statistics) is below
``--rtol`` of its mean, and prints what it cost. The bed preparation is timed apart.
    python bench/time_to_solution.py --preset paper-water --shields 0.3 --size paper --rtol 0.05 --json
    python bench/time_to_solution.py --preset paper-air --shields 0.01 --size paper --rtol 0.05 --json
    python bench/time_to_solution.py --preset paper-water --settings accurate --json   # the issue's target
``--settings`` picks the preset's numerical settings (paper, accurate, fast: pysed.scenes.preset).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time

import pysed


def measure(preset: str, shields: float, size: str, rtol: float, threads: int, max_time: float,
            min_time: float, sample_interval: float, output: bool, keep: str | None = None,
            settings: str = "paper") -> dict:
    scene = pysed.scenes.preset(preset, shields=shields, size=size, settings=settings)
    wall0 = time.perf_counter()
    sim = pysed.Simulation(scene, threads=threads)  # prepares (settles) the scene's bed
    bed_seconds = time.perf_counter() - wall0
    with tempfile.TemporaryDirectory() as tmp:
        wall1 = time.perf_counter()
        path = keep or (os.path.join(tmp, "run.h5") if output else None)
        summary = sim.run("converged", rtol=rtol, min_time=min_time, max_time=max_time,
                          sample_interval=sample_interval, checkpoint_interval=max_time, output=path)
        run_seconds = time.perf_counter() - wall1
    q, err = summary["q_sat"], summary["q_sat_stderr"]
    converged = summary["converged"]  # the stopping rule ended it (error below rtol, no drift)
    return {"preset": preset, "shields": shields, "size": size, "settings": settings, "threads": threads, "grains": len(sim.grains),
            "rtol": rtol, "converged": bool(converged), "q_sat": q, "q_sat_stderr": err,
            "relative_error": err / q if q > 0 else None, "simulated_time": sim.time,
            "steps": sim.steps, "particle_steps": sim.steps * len(sim.grains), "time_step": sim.time_step,
            "wall_seconds": run_seconds, "bed_seconds": bed_seconds,
            "particle_steps_per_second": sim.steps * len(sim.grains) / run_seconds,
            "bed_eroded_at": summary.get("bed_eroded_at")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-water", help="a preset (pysed.scenes.names())")
    ap.add_argument("--shields", type=float, default=None, help="default: 0.3 for water, 0.01 for air")
    ap.add_argument("--size", default="paper", help="paper | small")
    ap.add_argument("--settings", default="paper", help="paper | accurate | fast (pysed.scenes.settings_names())")
    ap.add_argument("--rtol", type=float, default=0.05, help="relative standard error of q_sat to reach")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--max-time", type=float, default=5000.0, help="give up at this simulated time [sqrt(d/g)]")
    ap.add_argument("--min-time", type=float, default=20.0, help="sample at least this long [sqrt(d/g)]")
    ap.add_argument("--sample-interval", type=float, default=0.5)
    ap.add_argument("--no-output", action="store_true", help="do not write a run file (it is written by default, "
                    "as a real run does)")
    ap.add_argument("--keep", metavar="RUNFILE", help="write the run file here and keep it (its checkpoint is the "
                    "developed state bench/scenes.py --from measures from)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    shields = args.shields if args.shields is not None else (0.01 if args.preset == "paper-air" else 0.3)
    r = measure(args.preset, shields, args.size, args.rtol, args.threads, args.max_time, args.min_time,
                args.sample_interval, not args.no_output, args.keep, args.settings)
    if args.json:
        print(json.dumps({"machine": platform.node(), "cpus": os.cpu_count(), "pysed": pysed.__version__, **r},
                         indent=2))
    else:
        state = "converged" if r["converged"] else f"NOT converged by t = {args.max_time:g}"
        print(f"{args.preset} Shields {shields:g}, {args.settings} settings ({r['grains']} grains, {args.threads} thread(s)): q_sat = "
              f"{r['q_sat']:.4g} +- {r['q_sat_stderr']:.2g} ({state}) after {r['simulated_time']:.1f} sqrt(d/g), "
              f"{r['wall_seconds']:.1f} s wall ({r['particle_steps_per_second']:.3g} particle-steps/s; "
              f"bed {r['bed_seconds']:.1f} s)")
    return 0 if r["converged"] else 1


if __name__ == "__main__":
    sys.exit(main())
