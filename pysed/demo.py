"""The built-in demo: settle a small bed, shear its top layers, print what was measured.

Until the fluid column lands, the shear is a horizontal body force on the grains above the bed
surface (the fluid's role). Run with ``make demo`` or ``pysed demo``.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from .bed import prepare_bed
from .simulation import Simulation


def run(length_x: float = 100.0, thickness: float = 10.0, drive: float = 0.6, duration: float = 20.0,
        threads: int = 2, seed: int = 1, quiet: bool = False) -> dict:
    say = (lambda *a: None) if quiet else print
    t0 = time.perf_counter()
    bed = prepare_bed(domain={"length_x": length_x, "width_y": 1.0, "height_z": 200.0},
                      thickness=thickness, seed=seed, threads=threads)
    t_bed = time.perf_counter() - t0
    g = bed.grains
    say(f"bed: {len(g)} grains ({g.mobile_count()} mobile) in {length_x:g} d x 1 d, "
        f"settled={bed.settled} after t = {bed.settle_time:.1f} sqrt(d/g) ({t_bed:.1f} s wall)")
    say(f"     volume fraction phi_b = {bed.volume_fraction:.3f}, surface at z = {bed.surface_height:.2f} d, "
        f"rough bottom top at {bed.bottom_height:.2f} d, rattlers {bed.rattlers}")

    sim = Simulation(bed, threads=threads)
    z_drive = bed.surface_height - 2.0
    sim.add_body_force(z_min=z_drive, acceleration_x=drive)
    t1 = time.perf_counter()
    sim.run_until(duration)
    wall = time.perf_counter() - t1
    g = sim.grains
    mobile = g.fixed == 0
    volume = np.pi / 6 * g.diameter ** 3
    area = length_x * 1.0
    # The paper's Eq. 12: volumetric flux per unit width at the bed volume fraction.
    flux = float(np.sum(volume[mobile] * g.vx[mobile]) / (area * bed.volume_fraction))
    edges = np.arange(0.0, bed.surface_height + 4.0, 1.0)
    profile = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = mobile & (g.z >= lo) & (g.z < hi)
        if np.any(sel):
            profile.append((lo, hi, float(np.mean(g.vx[sel])), int(np.sum(sel))))
    pps = len(g) * sim.steps / wall
    say(f"shear: body force {drive:g} m g on grains above z = {z_drive:.2f} d, "
        f"{sim.steps} steps of dt = {sim.time_step:.3g} to t = {sim.time:.1f} ({wall:.1f} s wall, "
        f"{pps:.3g} particle-steps/s on {threads} threads)")
    say(f"       grain flux q = {flux:.4g} d^2/sqrt(d/g) (Eq. 12 form), kinetic energy {sim.kinetic_energy():.4g} m g d")
    say("       mean grain velocity by height:")
    for lo, hi, u, n in profile:
        say(f"         z in [{lo:4.1f}, {hi:4.1f}) d: u_x = {u:8.4f} sqrt(g d)  ({n} grains)")
    return {"grains": len(g), "settled": bed.settled, "volume_fraction": bed.volume_fraction,
            "surface_height": bed.surface_height, "flux": flux, "profile": profile,
            "particle_steps_per_second": pps}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="pysed demo", description=__doc__.splitlines()[0])
    p.add_argument("--length", type=float, default=100.0, help="box length L_x [d] (100)")
    p.add_argument("--thickness", type=float, default=10.0, help="bed thickness [d] (10)")
    p.add_argument("--drive", type=float, default=0.6, help="body force on the top layers [m g] (0.6)")
    p.add_argument("--duration", type=float, default=20.0, help="sheared time [sqrt(d/g)] (20)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    run(a.length, a.thickness, a.drive, a.duration, a.threads, a.seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
