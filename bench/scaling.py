#!/usr/bin/env python3
"""Scaling with the number of grains (issue 6's benchmark 2; not a test).

Runs the reference scene (default paper-water at Shields 0.3, fluid coupling and output included) on
beds of the paper's thickness and 1/10, 1 and 10 times the paper's length (about 1.5e3, 1.5e4 and
1.5e5 grains), and prints the wall time per particle-step for each and its ratio to the paper-size
bed's: flat (within 20 %) means the cost is linear in the number of grains. Beds are settled once
and cached in bench/.cache/.
    python bench/scaling.py --json --threads 2
    python bench/scaling.py --lengths 100 1000 --time 2
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import pysed

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from scenes import measure_simulation, print_json, scene_and_bed, shares_text  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-water")
    ap.add_argument("--shields", type=float, default=0.3)
    ap.add_argument("--lengths", type=float, nargs="+", default=[100.0, 1000.0, 10000.0], help="bed lengths [d]")
    ap.add_argument("--threads", type=int, nargs="+", default=[2])
    ap.add_argument("--warmup", type=float, default=1.0, help="simulated time before measuring [sqrt(d/g)]")
    ap.add_argument("--time", type=float, default=2.0, help="simulated time measured [sqrt(d/g)]")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    results = []
    for threads in args.threads:
        rows = []
        for length in args.lengths:
            scene, bed = scene_and_bed(args.preset, args.shields, length, threads)
            sim = pysed.Simulation(scene, bed=bed, threads=threads)
            r = measure_simulation(sim, args.warmup, args.time)
            r.update(preset=args.preset, shields=args.shields, length=length, threads=threads,
                     seconds_per_particle_step=1.0 / r["particle_steps_per_second"])
            rows.append(r)
        ref = min(rows, key=lambda r: abs(r["length"] - 1000.0))
        for r in rows:
            r["cost_ratio_to_paper_size"] = r["seconds_per_particle_step"] / ref["seconds_per_particle_step"]
            if not args.json:
                print(f"{args.preset} L = {r['length']:g} d ({r['grains']} grains), {threads} thread(s): "
                      f"{r['particle_steps_per_second']:.3g} particle-steps/s, {1e9 * r['seconds_per_particle_step']:.1f} "
                      f"ns per particle-step, x{r['cost_ratio_to_paper_size']:.2f} of the paper size's  |  {shares_text(r)}",
                      flush=True)
        results += rows
    if args.json:
        print_json(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
