"""The ``pysed`` command line.

  pysed run scene.toml -o out.h5 [--until T | --until converged --rtol 0.05]
  pysed run --preset paper-water --shields 0.3 --size small --until 50 -o out.h5 [--fluid.dz 0.2 ...]
  pysed resume out.h5 [--until T]
  pysed info out.h5 [--json]
  pysed plot out.h5 [-o DIR]          (a sweep folder: its flux curve)
  pysed sweep sweep.toml [-o DIR] [--scheduler tcp://host:8786 | --workers N] [--keep]
  pysed validate --quick | --full [-o report/] [--suite validation/] [--case NAME ...] [--status | --keep]
  pysed scenes
  pysed demo | version

A scene file (TOML) holds ``preset``, ``shields``, ``size``, ``settings`` (``--settings``: paper,
accurate or fast, see :func:`pysed.scenes.preset`) and tables of fields to change, e.g.
``[bed] thickness = 4`` or ``[fluid] dz = 0.2``; on the command line ``--fluid.dz 0.2`` (or
``--set fluid.dz=0.2``) does the same, for any field of any section (bed, domain, fluid, contact,
simulation; nested: ``--fluid.closure.gamma 0.5``). Ctrl-C writes a checkpoint and exits, printing how to resume.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from . import _core


def _parse_value(text: str) -> Any:
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _load_toml(path: str) -> dict:
    try:
        import tomllib  # Python >= 3.11
    except ModuleNotFoundError:  # pragma: no cover
        import tomli as tomllib
    with open(path, "rb") as f:
        return tomllib.load(f)


def scene_from_arguments(args) -> _core.Scene:
    from . import scenes
    spec: dict[str, Any] = _load_toml(args.scene) if args.scene else {}
    preset = args.preset or spec.pop("preset", None)
    if preset is None:
        raise _core.ParameterError("a scene needs a preset: give --preset NAME or preset = NAME in the scene file "
                                   f"(presets: {', '.join(scenes.names())})")
    shields = args.shields if args.shields is not None else spec.pop("shields", None)
    if shields is None:
        raise _core.ParameterError("shields: missing (give --shields X or shields = X in the scene file)")
    size = args.size or spec.pop("size", "small")
    spec.pop("preset", None), spec.pop("shields", None), spec.pop("size", None)
    for item in args.set or []:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise _core.ParameterError(f"--set {item!r}: expected section.field=value, e.g. fluid.dz=0.2")
        key, value = item.split("=", 1)
        section, field = key.split(".", 1)
        target = spec.setdefault(section, {})
        if "." in field:  # fluid.closure.gamma=0.5
            sub, field = field.split(".", 1)
            target = target.setdefault(sub, {})
        target[field] = _parse_value(value)
    spec["preset"], spec["shields"], spec["size"] = preset, shields, size
    if args.settings is not None:
        spec["settings"] = args.settings
    return scenes.from_spec(spec)


def _until(text: str):
    if text == "converged":
        return "converged"
    try:
        return float(text)
    except ValueError:
        raise _core.ParameterError(f"--until {text!r} is invalid: a time [sqrt(d/g)] or 'converged'") from None


def _print_summary(s: dict) -> None:
    print(f"Q = {s['q_sat']:.4g} +- {s['q_sat_stderr']:.2g}   n = {s['n']:.4g} +- {s['n_stderr']:.2g} 1/d^2   "
          f"ubar = {s['ubar']:.4g} +- {s['ubar_stderr']:.2g} sqrt(g d)   (t = {s['time']:.1f} sqrt(d/g), "
          f"{s['steps']} steps, {s['wall_seconds']:.1f} s wall)")


def cmd_run(args) -> int:
    from .simulation import Simulation, check_run_arguments
    run = dict(rtol=args.rtol, max_time=args.max_time, sample_interval=args.sample_interval,
               checkpoint_interval=args.checkpoint_interval, snapshot_interval=args.snapshot_interval)
    check_run_arguments(_until(args.until), **run)  # before the bed is prepared (minutes at the paper's size)
    scene = scene_from_arguments(args)
    sim = Simulation(scene, threads=args.threads)
    summary = sim.run(_until(args.until), output=args.output, progress=not args.quiet, **run)
    _print_summary(summary)
    return 0


def cmd_resume(args) -> int:
    from .runfile import Result
    from .simulation import resume
    attrs = Result(args.file).attrs
    sim = resume(args.file, threads=args.threads)
    until = _until(args.until) if args.until else None
    if until is None:
        raise _core.ParameterError("resume: give --until T (a time beyond the checkpoint) or --until converged")
    summary = sim.run(until, rtol=args.rtol, max_time=args.max_time,
                      sample_interval=float(attrs["sample_interval"]),
                      checkpoint_interval=float(attrs["checkpoint_interval"]),
                      snapshot_interval=float(attrs["snapshot_interval"]) or None, progress=not args.quiet)
    _print_summary(summary)
    return 0


def cmd_info(args) -> int:
    from .runfile import Result
    s = Result(args.file).summary()
    if args.json:
        print(json.dumps(s, indent=2, default=lambda v: None if isinstance(v, float) and math.isnan(v) else str(v)))
    else:
        settings = f", {s['settings']} settings" if s.get("settings") else ""
        print(f"{args.file}: {s['preset']} ({s['size']}{settings}), Shields {s['shields']:g}, s = {s['density_ratio']:g}, "
              f"R = {s['grain_reynolds']:g}, status {s['status']}")
        _print_summary(s)
        soft = Result(args.file).attrs.get("soft_contact_warning")
        if soft:
            print(f"warning when built: {soft}")
    return 0


def cmd_plot(args) -> int:
    import os
    from .plot import plot_run, plot_sweep
    if os.path.isdir(args.file) or args.file.endswith(".nc"):
        out = None
        if args.output:
            os.makedirs(args.output, exist_ok=True)
            out = os.path.join(args.output, f"sweep-{args.quantity}.png")
        print(plot_sweep(args.file, out, x=args.x, quantity=args.quantity))
        return 0
    for path in plot_run(args.file, args.output):
        print(path)
    return 0


def cmd_validate(args) -> int:
    import os
    from .validation import run_suite
    suite = args.suite or ("validation" if os.path.isdir("validation") else None)
    if suite is None:
        raise _core.ParameterError("validate: no validation/ folder here; give --suite PATH (the repository's validation/)")
    mode = "full" if args.full else "quick"
    records = None if args.no_records else args.records or (os.path.join(suite, "results") if mode == "full" else None)
    if args.keep:
        from .validation import keep_records
        for case, (digested, carried) in keep_records(suite, mode, args.output, records, cases=args.case or None).items():
            print(f"{case}: {digested} finished point(s) digested, {carried} unfinished point(s) carried into "
                  f"{os.path.join(records, mode, case)}")
        return 0
    if args.status:
        from .validation.status import format_status, suite_status
        print(format_status(suite_status(suite, mode, args.output, records, cases=args.case or None)))
        return 0
    checks = run_suite(suite, mode, args.output, cases=args.case or None, scheduler=args.scheduler,
                       workers=args.workers, progress=not args.quiet, render_only=args.render_only,
                       records=records)
    if args.case:  # the report shows every case it has; the verdict is on the cases asked for
        checks = [c for c in checks if c["case"] in args.case]
    provisional = [c for c in checks if c.get("provisional")]  # of cases not finished: no verdict yet
    checks = [c for c in checks if not c.get("provisional")]
    failed = [c for c in checks if not c["passed"]]
    print(f"{len(checks) - len(failed)} of {len(checks)} checks passed"
          + (f" ({len(provisional)} provisional checks of partly run cases not counted: "
             f"{', '.join(sorted({c['case'] for c in provisional}))})" if provisional else "")
          + f"; report: {os.path.join(args.output, 'index.html')}")
    for c in failed:
        known = f" (known: {c['known_deviation']})" if c.get("known_deviation") else ""
        print(f"  FAILED {c['case']}: {c['name']}: measured {c['measured']}, expected {c['expected_text']}{known}")
    return 1 if any(not c.get("known_deviation") for c in failed) else 0


def cmd_sweep(args) -> int:
    import os

    from .sweeps import keep, sweep
    if args.keep:
        output = args.output or args.file.rsplit('.', 1)[0]
        kept = keep(output)
        from .carry import START_FOLDER
        starts = os.path.join(output, START_FOLDER)
        held = sorted(f for f in os.listdir(starts) if f.endswith(".h5")) if os.path.isdir(starts) else []
        print(f"{kept} unfinished point(s) carried into {output}/in-progress/"
              + (f"; {len(held)} start state(s) in {starts}/" if held else ""))
        return 0
    ds = sweep(args.file, output=args.output, scheduler=args.scheduler, workers=args.workers,
               progress=not args.quiet)
    failed = [str(v) for v in ds["error"].values.ravel() if str(v)]
    total = int(ds["status"].size)
    print(f"{total - len(failed)} of {total} points finished; results: "
          f"{(args.output or args.file.rsplit('.', 1)[0])}/sweep.nc")
    for message in failed:
        print(f"  failed: {message}", file=sys.stderr)
    return 1 if failed else 0


def cmd_scenes(args) -> int:
    from . import scenes
    for name in scenes.names():
        s = scenes.preset(name, shields=0.1, size="paper")
        print(f"{name:14s} s = {s.fluid.density_ratio:g}, R = {s.fluid.galileo_number:g}; sizes: "
              + ", ".join(scenes.sizes()))
    print("settings: " + ", ".join(scenes.settings_names()) + " (fast: paper-water only)")
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    p = argparse.ArgumentParser(prog="pysed", description="grain-resolved sediment transport")
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="the default scene: a small water-like bed at Shields 0.3", add_help=False)
    sub.add_parser("version", help="print the version")
    sub.add_parser("scenes", help="list the preset scenes")

    def run_options(q, with_scene: bool):
        if with_scene:
            q.add_argument("scene", nargs="?", help="scene file (TOML)")
            q.add_argument("--preset", help="paper-water | paper-air | paper-viscous")
            q.add_argument("--shields", type=float, help="Shields number")
            q.add_argument("--size", help="small | paper")
            q.add_argument("--settings", help="paper | accurate | fast: the numerical settings (paper)")
            q.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE", help="change a scene field")
            q.add_argument("-o", "--output", required=True, help="the run file (HDF5)")
            q.add_argument("--sample-interval", type=float, default=0.5, help="[sqrt(d/g)] (0.5)")
            q.add_argument("--checkpoint-interval", type=float, default=50.0, help="[sqrt(d/g)] (50)")
            q.add_argument("--snapshot-interval", type=float, default=None, help="[sqrt(d/g)] (none)")
        q.add_argument("--until", default=None if not with_scene else "100",
                       help="end time [sqrt(d/g)] or 'converged' (run: 100)")
        q.add_argument("--rtol", type=float, default=0.05, help="with --until converged: relative stderr of Q (0.05)")
        q.add_argument("--max-time", type=float, default=1e4, help="with --until converged: give up at (1e4)")
        q.add_argument("--threads", type=int, default=2)
        q.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    run_options(sub.add_parser("run", help="run a scene into a run file"), True)
    r = sub.add_parser("resume", help="continue a run file from its checkpoint")
    r.add_argument("file")
    run_options(r, False)
    i = sub.add_parser("info", help="what a run file measured")
    i.add_argument("file")
    i.add_argument("--json", action="store_true")
    pl = sub.add_parser("plot", help="PNGs of the time series and the profiles")
    pl.add_argument("file")
    pl.add_argument("-o", "--output", default=None, help="folder (default: next to the file)")
    pl.add_argument("--x", default=None, help="for a sweep: the parameter on the x axis (default shields)")
    pl.add_argument("--quantity", default="q_sat", help="for a sweep: q_sat | n | ubar")
    va = sub.add_parser("validate", help="the validation suite and its report")
    g = va.add_mutually_exclusive_group(required=True)
    g.add_argument("--quick", action="store_true", help="small beds, short runs (minutes)")
    g.add_argument("--full", action="store_true", help="the paper-size science runs (hours; resumable)")
    va.add_argument("-o", "--output", default="report", help="the report folder (default report/)")
    va.add_argument("--suite", default=None, help="the suite folder (default ./validation)")
    va.add_argument("--case", action="append", help="run only this case (repeatable: the cases run in the order given); the report still shows "
                    "the others' cached results, the exit status is this case's")
    va.add_argument("--scheduler", default=None, help="a Dask scheduler address (default: a LocalCluster)")
    va.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    va.add_argument("--render-only", action="store_true", help="re-render the report from the cached runs")
    va.add_argument("--status", action="store_true", help="where each case's points stand (finished, recorded, "
                    "in progress at which time, failed, not started); runs nothing")
    va.add_argument("--keep", action="store_true", help="bring the records up to date with the runs: digest the "
                    "finished points, carry the unfinished ones' checkpoints (in-progress/) so another machine "
                    "resumes them; runs and renders nothing, safe while the runs go on (then commit the records)")
    va.add_argument("--records", default=None, help="the cases' records folder (their finished points, "
                    "digested, and what they measured; pysed.validation.record): recorded points are not rerun "
                    "(default with --full: the suite's results/; with --quick: none)")
    va.add_argument("--no-records", action="store_true", help="neither read nor write records")
    va.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    sw = sub.add_parser("sweep", help="run a parameter sweep on Dask (one run file per point)")
    sw.add_argument("file", help="sweep file (TOML): [scene], [grid] and/or [[points]], [run]")
    sw.add_argument("-o", "--output", default=None, help="folder (default: the file's name without .toml)")
    sw.add_argument("--scheduler", default=None, help="a Dask scheduler address (default: a LocalCluster)")
    sw.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    sw.add_argument("--keep", action="store_true", help="carry the unfinished points (their checkpoints, a few MB "
                    "each) into the folder's in-progress/ for another machine to resume; runs nothing, safe while "
                    "the sweep runs")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    fields: list[str] = []
    if argv[:1] == ["run"]:
        # any scene field as an option: --fluid.dz 0.2 or --bed.thickness=4 (same as --set)
        kept, k = [], 0
        while k < len(argv):
            token = argv[k]
            if token.startswith("--") and "." in token.split("=", 1)[0]:
                if "=" in token:
                    fields.append(token[2:])
                elif k + 1 < len(argv):
                    fields.append(f"{token[2:]}={argv[k + 1]}")
                    k += 1
                else:
                    p.error(f"{token}: needs a value")
            else:
                kept.append(token)
            k += 1
        argv = kept
    args, rest = p.parse_known_args(argv)
    if args.command == "run":
        args.set = (args.set or []) + fields
    if args.command == "demo":
        from . import demo
        return demo.main(rest)
    if rest:
        p.error(f"unrecognised arguments: {' '.join(rest)}")
    import signal
    import threading

    def on_sigterm(signum, frame):  # SIGTERM (a batch scheduler's limit, a shutdown) stops like Ctrl-C
        from .simulation import Terminated
        raise Terminated
    previous = signal.signal(signal.SIGTERM, on_sigterm) if threading.current_thread() is threading.main_thread() else None
    try:
        if args.command == "version":
            from . import __version__
            print(__version__)
            return 0
        return {"run": cmd_run, "resume": cmd_resume, "info": cmd_info, "plot": cmd_plot,
                "scenes": cmd_scenes, "sweep": cmd_sweep, "validate": cmd_validate}[args.command](args)
    except KeyboardInterrupt as stop:
        from .simulation import Terminated
        return 143 if isinstance(stop, Terminated) else 130
    except (_core.ParameterError, _core.IoError, OSError, ValueError) as err:
        print(f"pysed {args.command}: {str(err) or type(err).__name__}", file=sys.stderr)  # never an empty message
        return 2
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    raise SystemExit(main())
