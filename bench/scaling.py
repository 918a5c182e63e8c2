#!/usr/bin/env python3
"""Scaling with the number of grains (issue 6's benchmark 2; not a test).

Runs the reference scene (default paper-water at Shields 0.3, fluid coupling and output included) on
beds of the paper's thickness and 1/10, 1 and 10 times the paper's length (about 1.5e3, 1.5e4 and
1.5e5 grains), and prints the wall time per particle-step for each and its ratio to the paper-size
bed's: flat (within 20 %) means the cost is linear in the number of grains. Beds are settled once
and cached in bench/.cache/.
    python bench/scaling.py --json --threads 2
    python bench/scaling.py --lengths 100 1000 --time 2
    python bench/scaling.py --threads 1 --repeat 3    # a shared machine: the median of 3, interleaved
    python bench/scaling.py --tile --threads 1 --repeat 5
--tile makes each bed longer than the paper's (1000 d) of copies of the paper-size bed side by side
instead of settling it (the box is periodic in x, so the copies make a settled bed of that length,
the same packing repeated; the 10000 d bed would take about an hour to settle on a 2-core machine).
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import pysed

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from scenes import measure_simulation, print_json, repeated, scene_and_bed, shares_text  # noqa: E402


def spread(r: dict) -> str:
    """The repeats' range, when there were several."""
    rates = r["repeats_particle_steps_per_second"]
    return f" (median of {len(rates)}: {min(rates):.3g} to {max(rates):.3g})" if len(rates) > 1 else ""


PAPER_LENGTH = 1000.0


def tiled_scene_and_bed(preset: str, shields: float, length: float, threads: int, base_length: float = PAPER_LENGTH):
    """The preset's scene with a box ``length`` long (a whole multiple of ``base_length``) and a bed
    of that many copies of the settled bed ``base_length`` long (:func:`scenes.scene_and_bed`'s,
    cached), side by side in x, in spatial order as a settled bed's grains are (by 1 d column in x,
    each copy in turn). The base bed was settled in a box periodic in x: each copy's last grains
    touch the next copy's first as they touched the base's own first, so the copies make one settled bed."""
    import numpy as np
    copies = length / base_length
    if not (copies >= 1 and abs(copies - round(copies)) < 1e-9):
        raise SystemExit(f"--tile: length {length:g} d is not a whole multiple of {base_length:g} d")
    base_scene, base = scene_and_bed(preset, shields, base_length, threads)
    if round(copies) == 1:
        return base_scene, base
    scene = pysed.scenes.preset(preset, shields=shields, size="paper", domain={"length_x": length})
    state = base.grains.state()
    tiled = {k: np.concatenate([np.asarray(v) + (c * base_length if k == "x" else 0) for c in range(round(copies))])
             if len(v) else np.asarray(v) for k, v in state.items()}
    bed = pysed.Bed.from_state(scene.bed.domain, tiled, base.volume_fraction, base.surface_height, base.bottom_height,
                               base.seed)
    return scene, bed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-water")
    ap.add_argument("--shields", type=float, default=0.3)
    ap.add_argument("--lengths", type=float, nargs="+", default=[100.0, 1000.0, 10000.0], help="bed lengths [d]")
    ap.add_argument("--threads", type=int, nargs="+", default=[2])
    ap.add_argument("--warmup", type=float, default=1.0, help="simulated time before measuring [sqrt(d/g)]")
    ap.add_argument("--time", type=float, default=2.0, help="simulated time measured [sqrt(d/g)]")
    ap.add_argument("--repeat", type=int, default=1,
                    help="measure each length this many times, the lengths interleaved, and report the median")
    ap.add_argument("--tile", action="store_true",
                    help="beds longer than the paper's made of copies of the paper-size bed (see above)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat} is invalid: at least 1")
    results = []
    for threads in args.threads:
        make = (lambda length: tiled_scene_and_bed(args.preset, args.shields, length, threads)
                if length > PAPER_LENGTH else scene_and_bed(args.preset, args.shields, length, threads)) \
            if args.tile else (lambda length: scene_and_bed(args.preset, args.shields, length, threads))
        beds = {length: make(length) for length in args.lengths}
        records = {length: [] for length in args.lengths}
        for _ in range(args.repeat):  # interleaved: a slow minute of the machine falls on every length alike
            for length, (scene, bed) in beds.items():
                sim = pysed.Simulation(scene, bed=bed, threads=threads)
                records[length].append(measure_simulation(sim, args.warmup, args.time))
                print(f"# L = {length:g} d, {threads} thread(s): "
                      f"{records[length][-1]['particle_steps_per_second']:.3g} particle-steps/s", file=sys.stderr, flush=True)
        rows = []
        for length in args.lengths:
            r = repeated(records[length])
            r.update(preset=args.preset, shields=args.shields, length=length, threads=threads,
                     seconds_per_particle_step=1.0 / r["particle_steps_per_second"])
            rows.append(r)
        ref = min(rows, key=lambda r: abs(r["length"] - 1000.0))
        for r in rows:
            r["cost_ratio_to_paper_size"] = r["seconds_per_particle_step"] / ref["seconds_per_particle_step"]
            if not args.json:
                print(f"{args.preset} L = {r['length']:g} d ({r['grains']} grains), {threads} thread(s): "
                      f"{r['particle_steps_per_second']:.3g} particle-steps/s, {1e9 * r['seconds_per_particle_step']:.1f} "
                      f"ns per particle-step, x{r['cost_ratio_to_paper_size']:.2f} of the paper size's{spread(r)}  |  "
                      f"{shares_text(r)}",
                      flush=True)
        results += rows
    if args.json:
        print_json(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
