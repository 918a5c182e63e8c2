#!/usr/bin/env python3
"""What each piece of physics costs (issue 6: a scene pays only for the physics it asks for; not a test).

Runs the reference water scene (paper-water, Shields 0.3) with everything the preset has, then with
one piece switched off (rotation, the Archimedes shear force, the turbulent closure: laminar, the
fluid altogether), or one optional piece switched on (hindered drag n = 3, grain sleeping), and
prints particle-steps per second and the cost relative to the preset. Off must never cost more.
    python bench/switches.py --json --size paper --threads 2
    python bench/switches.py --threads 1 --repeat 3    # a shared machine: the median of 3, interleaved
"""
from __future__ import annotations

import argparse
import os
import sys

import pysed

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from scenes import measure_simulation, print_json, repeated, scene_and_bed, shares_text  # noqa: E402

VARIANTS = {
    "preset": {},
    "rotation off": {"simulation": {"rotation": False}},
    "Archimedes shear off": {"fluid": {"archimedes_shear": False}},
    "turbulent closure off (laminar)": {"fluid": {"closure": {"closure": "laminar"}}},
    "fluid off (buoyancy kept)": {"with_fluid": False},
    "hindered drag on (n = 3)": {"fluid": {"drag": {"hindrance_exponent": 3.0}}},
    "sleeping on": {"simulation": {"sleep": {"enabled": True}}},
}


def scene_for(variant: dict, shields: float, size: str):
    fields = {k: v for k, v in variant.items() if k != "with_fluid"}
    scene = pysed.scenes.paper_water(shields, size=size, **fields)
    if variant.get("with_fluid") is False:
        scene.with_fluid = False
        o = scene.simulation
        o.density_ratio = scene.fluid.density_ratio
        scene.simulation = o
    return scene


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shields", type=float, default=0.3)
    ap.add_argument("--size", default="paper")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--warmup", type=float, default=2.0)
    ap.add_argument("--time", type=float, default=3.0)
    ap.add_argument("--only", nargs="+", choices=list(VARIANTS), help="a subset of the variants")
    ap.add_argument("--repeat", type=int, default=1,
                    help="measure each variant this many times, the variants interleaved, and report the median")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat} is invalid: at least 1")
    names = args.only or list(VARIANTS)
    if "preset" not in names:
        names = ["preset"] + names
    results = []
    base = None
    # Every variant starts from the same prepared bed (settled once, cached in bench/.cache/): the
    # variants change the physics of the run, not the bed.
    _, bed = scene_and_bed("paper-water", args.shields, None, args.threads, args.size)
    records = {name: [] for name in names}
    for _ in range(args.repeat):  # interleaved: a slow minute of the machine falls on every variant alike
        for name in names:
            sim = pysed.Simulation(scene_for(VARIANTS[name], args.shields, args.size), bed=bed, threads=args.threads)
            records[name].append(measure_simulation(sim, args.warmup, args.time))
            records[name][-1]["sleeping_at_end"] = sim.sleeping
            print(f"# {name}: {records[name][-1]['particle_steps_per_second']:.3g} particle-steps/s", file=sys.stderr,
                  flush=True)
    for name in names:
        r = repeated(records[name])
        r.update(variant=name, threads=args.threads, size=args.size, shields=args.shields)
        base = base or r
        r["cost_relative_to_preset"] = base["particle_steps_per_second"] / r["particle_steps_per_second"]
        results.append(r)
        if not args.json:
            rates = r["repeats_particle_steps_per_second"]
            spread = f" (median of {len(rates)}: {min(rates):.3g} to {max(rates):.3g})" if len(rates) > 1 else ""
            print(f"{name:34s} {r['particle_steps_per_second']:.3g} particle-steps/s, cost x{r['cost_relative_to_preset']:.2f}"
                  f"{spread}  |  {shares_text(r)}", flush=True)
    if args.json:
        print_json(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
