#!/usr/bin/env python3
"""Core DEM throughput on the paper's reference bed (issue 2's benchmark; not a test).

Scene: L_x = 1000 d x 1 d quasi-2-D bed of ~15000 grains (diameters d(1 +- 0.2)), `linear` law with
k_n = 1e4 m g/d, dt = t_c/50, the grains above the bed surface driven by a horizontal body force
so that the top layers move. The bed is settled once and cached in bench/.cache/.

Prints particle-steps per second and the time per phase (neighbours, contacts, integration,
external forces). --grains N scales L_x with N (same thickness).
    python bench/throughput.py --json --threads 2
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import pysed

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE_GRAINS = 15000
REFERENCE_LENGTH = 1000.0
THICKNESS = 11.0


def reference_bed(grains: int, seed: int, threads: int) -> pysed.Bed:
    length = max(20.0, REFERENCE_LENGTH * grains / REFERENCE_GRAINS)
    cache = os.path.join(HERE, ".cache")
    os.makedirs(cache, exist_ok=True)
    path = os.path.join(cache, f"bed_L{length:g}_seed{seed}_v{pysed.__version__}.h5")
    if os.path.exists(path):
        return pysed.load_bed(path)
    t0 = time.perf_counter()
    bed = pysed.prepare_bed(domain={"length_x": length, "width_y": 1.0, "height_z": 200.0},
                            thickness=THICKNESS, seed=seed, threads=threads)
    print(f"# settled {len(bed.grains)} grains in {time.perf_counter() - t0:.1f} s (cached in {path})",
          file=sys.stderr)
    pysed.save_bed(path, bed)
    return bed


def measure(bed: pysed.Bed, threads: int, steps: int, warmup: int, drive: float) -> dict:
    sim = pysed.Simulation(bed, contact={"normal_stiffness": 1e4}, time_step_fraction=1.0 / 50,
                           threads=threads)
    sim.add_body_force(z_min=bed.surface_height - 1.5, acceleration_x=drive)
    sim.step(warmup)
    sim.reset_phase_times()
    builds0 = sim.neighbour_builds
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    n = len(sim.grains)
    return {
        "grains": n,
        "mobile_grains": int(sim.grains.mobile_count()),
        "threads": threads,
        "steps": steps,
        "time_step": sim.time_step,
        "wall_seconds": wall,
        "particle_steps_per_second": n * steps / wall,
        "time_to_solution_per_unit_time_seconds": wall / (steps * sim.time_step),
        "phases": sim.phase_times(),
        "pairs": sim.pair_count,
        "neighbour_builds": sim.neighbour_builds - builds0,
        "kinetic_energy_per_grain": sim.kinetic_energy() / n,
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print one JSON object per thread count")
    p.add_argument("--grains", type=int, default=REFERENCE_GRAINS, help="approximate grain count (15000)")
    p.add_argument("--threads", type=int, nargs="*", default=None, help="thread counts (default: 1 2)")
    p.add_argument("--steps", type=int, default=2000, help="timed steps (2000)")
    p.add_argument("--warmup", type=int, default=500, help="untimed steps first (500)")
    p.add_argument("--drive", type=float, default=0.6, help="body force on the top layers [m g]")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    threads = a.threads or [1, 2]
    bed = reference_bed(a.grains, a.seed, max(threads))
    for t in threads:
        r = measure(bed, t, a.steps, a.warmup, a.drive)
        r["machine"] = platform.processor() or platform.machine()
        r["version"] = pysed.__version__
        if a.json:
            print(json.dumps(r))
        else:
            ph = r["phases"]
            tot = sum(ph.values())
            print(f"{r['grains']} grains, {t} thread(s): {r['particle_steps_per_second']:.3g} particle-steps/s, "
                  f"{r['wall_seconds']:.2f} s for {r['steps']} steps; "
                  + ", ".join(f"{k} {100 * v / tot:.0f}%" for k, v in ph.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
