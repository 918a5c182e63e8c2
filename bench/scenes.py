#!/usr/bin/env python3
"""Throughput of whole scenes, fluid coupling and output included (issue 6's benchmark 1; not a test).

Runs a preset (default: the two reference scenes, paper-water at Shields 0.3 and paper-air at 0.01,
at the paper's size, ~15000 grains) for a stretch of simulated time after a warm-up, for each
thread count, writing a run file as a real run does, and prints particle-steps per second and the
share of wall time per phase: neighbours, contacts, fluid_forces (drag, Archimedes shear, coupling
sums), fluid_solve (the column), integration, output (measurements, run file, checkpoints: the
rest of the wall time).
    python bench/scenes.py --json --threads 1 2
    python bench/scenes.py --preset paper-water --shields 0.3 --size small --time 20
A settled bed is not a transporting one (saltation in air takes hundreds of sqrt(d/g) to develop,
and its fast grains set how often the neighbour list is rebuilt): --from RUNFILE measures from a
run file's checkpoint instead (bench/time_to_solution.py --keep RUNFILE writes one), and --skin
compares Verlet skins on the same state; --rebuild compares searching only the moved grains again
with rebuilding the whole list (SimulationOptions.neighbour_rebuild).
    python bench/scenes.py --from air.h5 --threads 1 --skin 0.1 0.2 0.3 0.5
    python bench/scenes.py --from air.h5 --threads 1 --rebuild all moved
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

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = [("paper-water", 0.3), ("paper-air", 0.01)]
PHASES = ("neighbours", "contacts", "fluid_forces", "fluid_solve", "integration", "output")


def measure_simulation(sim: pysed.Simulation, warmup: float, duration: float) -> dict:
    """Runs ``sim`` to ``warmup``, then for ``duration`` more into a run file as a real run does, and
    returns particle-steps per second and the wall time per phase."""
    sim.run_until(warmup)
    sim.reset_phase_times()
    steps0, t0 = sim.steps, sim.time
    with tempfile.TemporaryDirectory() as tmp:
        wall0, cpu0 = time.perf_counter(), time.process_time()
        sim.run(warmup + duration, output=os.path.join(tmp, "run.h5"), sample_interval=0.5,
                checkpoint_interval=max(duration / 2, 0.5))
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    p = sim.phase_times()
    core = p["neighbours"] + p["contacts"] + p["integration"] + p["external"]
    times = {"neighbours": p["neighbours"], "contacts": p["contacts"],
             "fluid_forces": p.get("fluid_forces", p["external"]), "fluid_solve": p.get("fluid_solve", 0.0),
             "integration": p["integration"], "output": max(wall - core, 0.0)}
    steps = sim.steps - steps0
    grains = len(sim.grains)
    return {"grains": grains, "simulated_time": sim.time - t0, "steps": steps, "wall_seconds": wall,
            "cpu_seconds": cpu, "particle_steps_per_second": grains * steps / wall,
            "fluid_updates": sim.fluid.updates if sim.fluid is not None else 0,
            "phase_seconds": times, "phase_share": {k: v / wall for k, v in times.items()},
            "time_step": sim.time_step}


def repeated(records: list) -> dict:
    """One record for ``records``, repeats of one measurement (the same bed, scene and thread count:
    the same work, so they differ only by the machine): the median repeat's record, with every
    repeat's rate in ``repeats_particle_steps_per_second``. On a shared machine one lone run can
    be off by a factor of 2 (the memory the neighbours use varies; docs/speed-accuracy.md), so
    compare medians of repeats interleaved in time (--repeat), never one run with another."""
    rates = [r["particle_steps_per_second"] for r in records]
    median = sorted(records, key=lambda r: r["particle_steps_per_second"])[(len(records) - 1) // 2]
    out = dict(median)
    out["repeats_particle_steps_per_second"] = rates
    return out


def shares_text(r: dict) -> str:
    """The share of wall time per phase of a measured record, as one line."""
    return "  ".join(f"{k} {100 * r['phase_share'][k]:.0f}%" for k in PHASES)


def print_json(results: list) -> None:
    """The records with the machine and the version (the bench scripts' --json output)."""
    print(json.dumps({"machine": platform.node(), "cpus": os.cpu_count(), "pysed": pysed.__version__,
                      "results": results}, indent=2))


def scene_and_bed(preset: str, shields: float, length: float | None, threads: int, size: str = "paper"):
    """The preset's scene (with the box length ``length``, or the size's own) and its prepared bed,
    settled once and cached in bench/.cache/ (settling the paper's bed takes minutes)."""
    domain = {"length_x": length} if length is not None else {}
    scene = pysed.scenes.preset(preset, shields=shields, size=size, domain=domain or None)
    length = scene.bed.domain.length_x
    cache = os.path.join(HERE, ".cache")
    os.makedirs(cache, exist_ok=True)
    b = scene.bed
    path = os.path.join(cache, f"scene-bed_{preset}_L{length:g}_h{b.thickness:g}_seed{b.seed}_v{pysed.__version__}.h5")
    if os.path.exists(path):
        return scene, pysed.load_bed(path)
    t0 = time.perf_counter()
    sim = pysed.Simulation(scene, threads=threads)
    pysed.save_bed(path, sim.bed)
    print(f"# settled {len(sim.bed.grains)} grains in {time.perf_counter() - t0:.1f} s (cached in {path})",
          file=sys.stderr)
    return scene, sim.bed


def list_record(sim: pysed.Simulation, builds0: int = 0, refreshes0: int = 0) -> dict:
    """The neighbour list's settings and how often it was rebuilt or refreshed."""
    return {"skin": sim.options.skin, "neighbour_rebuild": sim.options.neighbour_rebuild,
            "neighbour_builds": sim.neighbour_builds - builds0, "neighbour_refreshes": sim.neighbour_refreshes - refreshes0}


def measure(preset: str, shields: float, size: str, threads: int, warmup: float, duration: float,
            overrides: dict | None = None) -> dict:
    scene, bed = scene_and_bed(preset, shields, None, threads, size)
    if overrides:
        o = scene.simulation
        for k, v in overrides.items():
            setattr(o, k, v)
        scene.simulation = o
    sim = pysed.Simulation(scene, bed=bed, threads=threads)
    r = measure_simulation(sim, warmup, duration)
    return {"preset": preset, "shields": shields, "size": size, "threads": threads, **r, **list_record(sim)}


def measure_from(path: str, threads: int, warmup: float, duration: float, overrides: dict | None = None) -> dict:
    sim = pysed.from_checkpoint(path, threads=threads, simulation=overrides or None)
    builds0, refreshes0, t0 = sim.neighbour_builds, sim.neighbour_refreshes, sim.time
    r = measure_simulation(sim, t0 + warmup, duration)
    return {"from": os.path.abspath(path), "start_time": t0, "threads": threads, **r,
            **list_record(sim, builds0, refreshes0)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", help="one preset instead of the two reference scenes")
    ap.add_argument("--shields", type=float, default=None)
    ap.add_argument("--size", default="paper", help="paper | small")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--warmup", type=float, default=2.0, help="simulated time before measuring [sqrt(d/g)]")
    ap.add_argument("--time", type=float, default=4.0, help="simulated time measured [sqrt(d/g)]")
    ap.add_argument("--from", dest="runfile", metavar="RUNFILE",
                    help="measure from this run file's checkpoint (a developed state) instead of a settled bed; "
                    "--warmup then counts from the checkpoint's time")
    ap.add_argument("--skin", type=float, nargs="+", default=[None],
                    help="Verlet skins [d] to compare (default: the scene's)")
    ap.add_argument("--rebuild", nargs="+", default=[None], choices=["moved", "all", None],
                    help="neighbour_rebuild settings to compare (default: the scene's, 'moved')")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    cases = [(args.preset, args.shields if args.shields is not None else 0.3)] if args.preset else REFERENCE
    if args.runfile:
        cases = [(None, None)]
    results = []
    for preset, shields in cases:
        for threads in args.threads:
            for skin in args.skin:
                for rebuild in args.rebuild:
                    overrides = {k: v for k, v in (("skin", skin), ("neighbour_rebuild", rebuild)) if v is not None}
                    if args.runfile:
                        r = measure_from(args.runfile, threads, args.warmup, args.time, overrides)
                        label = f"{os.path.basename(args.runfile)} from t = {r['start_time']:.0f}"
                    else:
                        r = measure(preset, shields, args.size, threads, args.warmup, args.time, overrides)
                        label = f"{preset} Shields {shields:g}"
                    results.append(r)
                    if not args.json:
                        print(f"{label} ({r['grains']} grains), {threads} thread(s), skin {r['skin']:g}, "
                              f"rebuild {r['neighbour_rebuild']}: {r['particle_steps_per_second']:.3g} particle-steps/s, "
                              f"{r['wall_seconds']:.1f} s for {r['simulated_time']:.1f} sqrt(d/g), "
                              f"{r['neighbour_builds']} list builds, {r['neighbour_refreshes']} refreshes  |  "
                              f"{shares_text(r)}", flush=True)
    if args.json:
        print_json(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
