"""The built-in demo: the default scene, a small water-like bed (paper-water, s = 2, R = 10) at
Shields 0.3, run into ``demo/out.h5`` with ``demo/summary.png``; prints Q +- its error, n and ubar.
Run with ``make demo`` or ``pysed demo``.
"""
from __future__ import annotations

import argparse
import os
import time


def run(output: str = "demo/out.h5", shields: float = 0.3, until: float = 60.0, threads: int = 2,
        length_x: float = 40.0, quiet: bool = False) -> dict:
    from . import scenes
    from .plot import summary_figure
    from .simulation import Simulation
    say = (lambda *a: None) if quiet else print
    os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    scene = scenes.paper_water(shields, size="small", domain={"length_x": length_x})
    t0 = time.perf_counter()
    sim = Simulation(scene, threads=threads)
    bed = sim.bed
    say(f"bed: {len(bed.grains)} grains in {length_x:g} d x 1 d, phi_b = {bed.volume_fraction:.3f}, surface at "
        f"z = {bed.surface_height:.2f} d ({time.perf_counter() - t0:.1f} s to settle)")
    say(f"fluid: s = {scene.fluid.density_ratio:g}, R = {scene.fluid.galileo_number:g}, Shields {shields:g}, "
        f"column {scene.fluid.height:g} d, {scene.fluid.column}")
    summary = sim.run(until, output=output, snapshot_interval=10.0, checkpoint_interval=30.0, progress=not quiet)
    png = summary_figure(output, os.path.join(os.path.dirname(os.path.abspath(output)), "summary.png"))
    say(f"Q = {summary['q_sat']:.4g} +- {summary['q_sat_stderr']:.2g}   n = {summary['n']:.4g} 1/d^2   "
        f"ubar = {summary['ubar']:.4g} sqrt(g d)")
    say(f"{summary['steps']} steps to t = {summary['time']:.1f} sqrt(d/g) in {summary['wall_seconds']:.1f} s; "
        f"wrote {output} and {png}")
    summary["summary_png"] = png
    return summary


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="pysed demo", description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", default="demo/out.h5")
    p.add_argument("--shields", type=float, default=0.3)
    p.add_argument("--until", type=float, default=60.0, help="simulated time [sqrt(d/g)] (60)")
    p.add_argument("--length", type=float, default=40.0, help="box length [d] (40)")
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args(argv)
    run(a.output, a.shields, a.until, a.threads, a.length)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
