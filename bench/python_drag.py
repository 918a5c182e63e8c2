"""Cost of a drag law and a closure written in Python against the same models built in
(particle-steps per second).

    python bench/python_drag.py [--json] [--length 40] [--until 2]

Runs paper-water (Shields 0.3, small bed) on the same bed: with the built-in ferguson-church law
and the same law as a Python function (pysed.drag.user); with the built-in van-driest closure and
the same closure in Python (pysed.closure.user).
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


def van_driest(z, ustar, nu):
    return 0.4 * z * -math.expm1(-z * ustar / (nu * 26.0))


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
    runs = (("built_in", {}), ("python", {"drag": pysed.drag.user(ferguson_church)}),
            ("van_driest_built_in", {"closure": {"closure": "van-driest"}}),
            ("van_driest_python", {"closure": pysed.closure.user(van_driest)}))
    for name, fluid in runs:
        sim = pysed.Simulation(scenes.paper_water(0.3, fluid=fluid, **base), bed=bed, threads=a.threads)
        t0 = time.perf_counter()
        sim.run_until(a.until)
        wall = time.perf_counter() - t0
        out[f"{name}_particle_steps_per_second"] = len(sim.grains) * sim.steps / wall
        out[f"{name}_wall_seconds"] = wall
    out["drag_slowdown"] = out["built_in_particle_steps_per_second"] / out["python_particle_steps_per_second"]
    out["closure_slowdown"] = (out["van_driest_built_in_particle_steps_per_second"]
                               / out["van_driest_python_particle_steps_per_second"])
    if a.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
