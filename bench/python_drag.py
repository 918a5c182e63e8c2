"""Cost of a drag law written in Python against the same law built in (particle-steps per second).

    python bench/python_drag.py [--json] [--length 40] [--until 2]

Runs paper-water (Shields 0.3, small bed) twice on the same bed: with the built-in
ferguson-church law and with the same law as a Python function (pysed.drag.user).
"""
from __future__ import annotations

import argparse
import json
import math
import time

import pysed
from pysed import scenes


def ferguson_church(re):
    a = math.sqrt(0.5 * re) + math.sqrt(24.0)
    return a * a


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--length", type=float, default=40.0)
    p.add_argument("--until", type=float, default=2.0)
    p.add_argument("--threads", type=int, default=1)
    a = p.parse_args()
    base = dict(domain={"length_x": a.length})
    bed = pysed.Simulation(scenes.paper_water(0.3, **base)).bed
    out = {"grains": len(bed.grains), "threads": a.threads}
    for name, fluid in (("built_in", {}), ("python", {"drag": pysed.drag.user(ferguson_church)})):
        sim = pysed.Simulation(scenes.paper_water(0.3, fluid=fluid, **base), bed=bed, threads=a.threads)
        t0 = time.perf_counter()
        sim.run_until(a.until)
        wall = time.perf_counter() - t0
        out[f"{name}_particle_steps_per_second"] = len(sim.grains) * sim.steps / wall
        out[f"{name}_wall_seconds"] = wall
    out["slowdown"] = out["built_in_particle_steps_per_second"] / out["python_particle_steps_per_second"]
    if a.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
