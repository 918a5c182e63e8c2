"""Parameter sweeps on Dask distributed: the same sweep on two local workers or on a cluster
(:func:`pysed.sweep`; this module is ``pysed.sweeps``).

A sweep is a base scene, a set of points (scene parameters) and how to run each point::

    pysed.sweep({
        "scene": {"preset": "paper-water", "size": "small"},
        "grid": {"shields": [0.2, 0.3, 0.4], "seed": [1, 2]},   # the Cartesian product
        "run": {"until": "converged", "rtol": 0.05},
    }, output="flux-curve")

or, from a file, ``pysed sweep sweep.toml`` with the same tables (``[scene]``, ``[grid]``,
``[[points]]``, ``[run]``). Parameters are scene fields: ``shields``, ``preset``, ``size``,
``launch_speed``, ``launch_fraction``, ``seed`` (the bed's seed: an ensemble), or any field of a
section, dotted: ``"fluid.density_ratio"``, ``"bed.thickness"``, ``"contact.friction"``,
``"fluid.closure.gamma"``. ``points`` is an explicit list of parameter tables; with both
``points`` and ``grid`` every point is combined with every grid node.

``start_from`` (``[start_from]`` in a file) starts points from another point's final state
instead of a bed at rest: ``{"shields-0.05": "shields-0.035"}`` runs shields-0.05 once
shields-0.035 has finished, from its last checkpoint (:func:`pysed.from_checkpoint` with the
point's own scene, which must have the same bed and fluid grid). Saltation in air takes hundreds of
sqrt(d/g) to develop from rest; from a developed state at a nearby Shields number the transient is
shorter, and the statistics cut whatever transient there is. Such a point's clock starts at 0
from that state (``until`` and ``max_time`` count from it), its run file records where it
started (``started_from``: the file and the time of the state), and it is never another point's
twin; a finished or interrupted run of it stands for it only if it started from a point of the
start point's scene (a run from the bed, or from another start, is rerun, its file kept as
``.stale.h5``). A point whose start point stopped unfinished waits for the next run of the sweep;
one whose start point failed, or left no final state (its run file deleted and no carried state
in ``start-states/``, which :func:`keep` writes for the start points that unfinished points still
need), fails and says why: it is not run from the bed instead. The start point and its point must
share their bed and fluid grid (refused with the specification otherwise).

``run`` holds the arguments of :meth:`pysed.Simulation.run` (``until`` a time or
``"converged"``, ``rtol``, ``min_time``, ``max_time``, ``sample_interval``,
``checkpoint_interval``, ``snapshot_interval``) and ``threads`` (OpenMP threads per point,
default 1: one point per worker thread).

Where it runs (``scheduler``):
  - ``None``: a ``dask.distributed.LocalCluster`` with one single-threaded worker process per core
    (``workers`` to choose), its housekeeping slowed down by :data:`OWN_CLUSTER_CONFIG`;
  - an address ``"tcp://host:8786"``: an existing scheduler, for example one started by
    dask-jobqueue (``SLURMCluster(...).scheduler_address``) or ``dask scheduler`` by hand; the
    workers must have pysed installed and see the output folder (a shared file system);
  - a ``distributed.Client`` or a cluster object (``SLURMCluster``, ``LocalCluster``): used as is.

On disk, under ``output``::

    sweep.json          the specification, and per point its parameters, file, status and error
    points/<name>.h5    one run file per point (layout in :mod:`pysed.runfile`)
    points/<name>.summary.json a finished point's scene, run options, summary and CPU time: it
                        stands for the point when the run file is deleted (keep a sweep's
                        results, for example in version control, without its run files; the
                        profiles and snapshots are then gone, the table of results is not),
                        and its time series as block means (``series``, see
                        :func:`block_series`), enough to average it again over another window
    points/<name>.error.json   why a point failed (message and traceback)
    sweep.nc            the gathered results (``xarray.Dataset``, netCDF4/HDF5 via h5netcdf)
    in-progress/<name>.h5  an unfinished point carried for another machine (:func:`keep`,
                        :mod:`pysed.carry`): copied into points/ and resumed by the next run there

An interim look: :func:`results` gathers what a sweep has so far (finished points, the others
marked unfinished or missing) without running or writing anything, safe beside a running sweep.

Resuming: running the same sweep again skips every point whose file (or, without one, whose
summary) is finished with the same scene, resumes interrupted points from their checkpoints
(bit-identical to an uninterrupted run), extends a finished point from its checkpoint when a later
``until`` asks for a longer run, and reruns a point whose scene changed (its old file kept as
``<name>.stale.h5``; one whose file cannot be resumed, torn by a hard kill for example, is run
again and its file kept as ``<name>.unresumable.h5``, the reason in the manifest's ``action``; a
later one of the same point is kept as ``<name>.stale-2.h5`` and so on, never over an earlier one).
Two points that are the same run (:func:`point_identity`: the same resolved
scene and run options, for example a parameter set to its preset's value) run once: the second
copies the first's file (attribute ``copied_from``), and the validation suite does the same
across its cases. The specification and every point's scene are checked before any point
runs (a bad value is refused at once, naming the point); a point that fails when it runs (a run
refused when it is built, an instability) is recorded with its error and the others go on; a
worker that dies mid-point is replaced and its point continues from its last checkpoint on
another worker. A point whose workers all die (Dask's ``allowed-failures`` times over:
``KilledWorker``, typically memory) is recorded as failed, its ``action`` saying it was lost and
its checkpoint kept; the points that waited on it (its start point's dependants, its twins'
copies) are failed by Dask without running and say so; the next run of the sweep runs them all.
"""
from __future__ import annotations

import itertools
import json
import math
import os
import re
import sys
import threading
import time as _time
import traceback
from typing import Any, Mapping, Optional, Sequence, Union

from . import _core

RUN_KEYS = ("until", "rtol", "quantity", "min_time", "max_time", "sample_interval", "checkpoint_interval",
            "snapshot_interval", "threads")
QUANTITIES = ("q_sat", "n", "ubar")
SPEC_KEYS = ("scene", "grid", "points", "run", "name", "start_from")


# --- the specification -----------------------------------------------------------------------

def load_spec(path: Union[str, os.PathLike]) -> dict:
    """Reads a sweep file (TOML)."""
    try:
        import tomllib  # Python >= 3.11
    except ModuleNotFoundError:  # pragma: no cover
        import tomli as tomllib
    with open(path, "rb") as f:
        return tomllib.load(f)


def _check_spec(spec: Mapping[str, Any]) -> dict:
    if not isinstance(spec, Mapping):
        raise _core.ParameterError(f"sweep: the specification must be a table, got {type(spec).__name__}")
    unknown = set(spec) - set(SPEC_KEYS)
    if unknown:
        raise _core.ParameterError(f"sweep: unknown table(s) {', '.join(sorted(unknown))}; valid: "
                                   f"{', '.join(SPEC_KEYS)}")
    spec = {k: spec[k] for k in spec}
    for key in ("scene", "grid", "run"):
        if spec.get(key) is not None and not isinstance(spec[key], Mapping):
            raise _core.ParameterError(f"sweep: {key} = {spec[key]!r} is invalid: expected a table")
    if spec.get("points") is not None and (isinstance(spec["points"], (str, bytes, Mapping))
                                           or not isinstance(spec["points"], Sequence)):
        raise _core.ParameterError(f"sweep: points = {spec['points']!r} is invalid: expected a list of tables")
    grid = dict(spec.get("grid") or {})
    for key, values in grid.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or len(values) == 0:
            raise _core.ParameterError(f"sweep: grid.{key} = {values!r} is invalid: a non-empty list of values")
    points = list(spec.get("points") or [])
    for k, p in enumerate(points):
        if not isinstance(p, Mapping):
            raise _core.ParameterError(f"sweep: points[{k}] = {p!r} is invalid: a table of parameters")
    if not grid and not points:
        raise _core.ParameterError("sweep: no points: give a grid (e.g. grid.shields = [0.2, 0.3]) or a list of points")
    run = dict(spec.get("run") or {})
    bad = set(run) - set(RUN_KEYS)
    if bad:
        raise _core.ParameterError(f"sweep: unknown run option(s) {', '.join(sorted(bad))}; valid: {', '.join(RUN_KEYS)}")
    run.setdefault("until", "converged")
    run.setdefault("threads", 1)
    from ._options import as_int
    from .simulation import check_run_arguments
    as_int("sweep: run.threads", run["threads"], 1, 256)
    check_run_arguments(run["until"], **{k: v for k, v in run.items() if k not in ("until", "threads")})
    start_from = spec.get("start_from") or {}
    if not isinstance(start_from, Mapping) or not all(isinstance(k, str) and isinstance(v, str)
                                                       for k, v in start_from.items()):
        raise _core.ParameterError(f"sweep: start_from = {start_from!r} is invalid: a table of point names, "
                                   "{point: the point whose final state it starts from}")
    spec.update(grid=grid, points=points, run=run, scene=dict(spec.get("scene") or {}))
    spec.pop("start_from", None)
    if start_from:  # (only when given: a stored specification without it stays the same one)
        spec["start_from"] = dict(start_from)
        _check_start_from(spec["start_from"], [point_name(p) for p in _expand(spec)])
    return spec


def start_scenes(spec: Mapping[str, Any]) -> dict:
    """{point: the scene (JSON) of the point it starts from} for the points of ``start_from``: what a
    warm-started point's run file must have started from (its ``started_from``) to stand for it."""
    from .runfile import scene_to_json
    spec = _check_spec(spec)
    if not spec.get("start_from"):
        return {}
    by_name = {point_name(p): p for p in _expand(spec)}
    threads = int(spec["run"].get("threads", 1))
    return {point: scene_to_json(_point_scene(point_spec(spec["scene"], by_name[source]), threads))
            for point, source in spec["start_from"].items()}


def _same_start(started_from: Any, start_scene: Optional[str]) -> bool:
    """Whether a run that records ``started_from`` (a run file's attribute or a summary's entry:
    JSON or a dict with the start state's ``scene``; None for a run from the bed) started as a point
    whose start point has the scene ``start_scene`` (None: a point that starts from the bed)."""
    if isinstance(started_from, (str, bytes)):
        try:
            started_from = json.loads(started_from)
        except ValueError:
            return False
    started = started_from.get("scene") if isinstance(started_from, Mapping) else None
    if start_scene is None or started is None:
        return start_scene is None and started is None
    return same_scene(started, start_scene)


def _check_start_from(start_from: Mapping[str, str], names: Sequence[str]) -> None:
    """A ParameterError unless every point of ``start_from`` and every point it starts from is a point
    of the sweep (``names``) and no point depends on itself through others."""
    for point, source in start_from.items():
        for what, name in (("point", point), ("start point", source)):
            if name not in names:
                raise _core.ParameterError(f"sweep: start_from: {what} {name!r} is not a point of the sweep; its points: "
                                           f"{', '.join(names)}")
        seen, at = [point], source
        while at in start_from:
            if at in seen:
                raise _core.ParameterError(f"sweep: start_from: {' -> '.join(seen + [at])} is a cycle")
            seen.append(at)
            at = start_from[at]


def expand(spec: Mapping[str, Any]) -> list[dict]:
    """The points of a sweep: a list of parameter tables (grid nodes in row-major order, each explicit
    point combined with every grid node)."""
    return _expand(_check_spec(spec))


def _expand(spec: Mapping[str, Any]) -> list[dict]:
    grid = spec["grid"]
    nodes = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())] if grid else [{}]
    points = spec["points"] or [{}]
    return [{**dict(p), **node} for p in points for node in nodes]


def point_spec(base: Mapping[str, Any], parameters: Mapping[str, Any]) -> dict:
    """The scene specification of one point: the base scene with the point's parameters set."""
    import copy
    spec = copy.deepcopy(dict(base))
    for key, value in parameters.items():
        if key == "seed":
            spec.setdefault("bed", {})["seed"] = value
            continue
        parts = str(key).split(".")
        target = spec
        for part in parts[:-1]:
            target = target.setdefault(part, {})
            if not isinstance(target, dict):
                raise _core.ParameterError(f"sweep: parameter {key!r}: {part} is not a section")
        target[parts[-1]] = value
    return spec


def point_name(parameters: Mapping[str, Any]) -> str:
    """A file name for a point, readable and unique for its parameters (``shields-0.3__seed-2``)."""
    def fmt(v):
        return repr(v) if isinstance(v, float) else str(v)
    text = "__".join(f"{k}-{fmt(v)}" for k, v in sorted(parameters.items())) or "base"
    text = re.sub(r"[^A-Za-z0-9._+-]+", "_", text)
    if len(text) > 120:
        import hashlib
        text = text[:100] + "-" + hashlib.sha1(text.encode()).hexdigest()[:12]
    return text


# --- one point (runs on a worker) --------------------------------------------------------------

def _reaches(summary: Mapping[str, Any], until: Any) -> bool:
    """Whether a finished run went as far as ``until`` asks: a time it reached (a longer one asked
    later extends the run), or "converged" (its own stopping rule ended it)."""
    if isinstance(until, str):
        return True
    return float(summary.get("time", 0.0)) >= float(until) - 1e-6


def summary_path(folder: str, name: str) -> str:
    """``<name>.summary.json``: a finished point's scene and summary, kept beside its run file. It
    stands for the point when the run file is gone (a sweep's results can be kept, for example in
    version control, without its run files): such a point is not rerun for the same scene."""
    return os.path.join(folder, name + ".summary.json")


def _without_threads(scene: dict) -> str:
    """A scene's JSON without its thread counts (``simulation.threads``, ``bed.threads``): results
    do not depend on them (bit for bit, ``test_same_seed_same_bytes_any_thread_count``). Nor its
    ``settings`` label, provenance only: the numbers it sets are compared field by field (a result
    written before the label existed is not stale for it)."""
    scene = {k: (dict(v) if isinstance(v, dict) else v) for k, v in scene.items() if k != "settings"}
    for section in ("simulation", "bed"):
        if isinstance(scene.get(section), dict):
            scene[section].pop("threads", None)
    return json.dumps(scene, sort_keys=True)


def same_scene(stored: Optional[str], scene_json: str) -> bool:
    """Whether a scene stored with a result (its JSON) is the scene ``scene_json``: the same text, or
    the same once read by this version, where a field added since the result was written takes its
    default (a result does not go stale because an option appeared; one whose value differs from
    the stored scene's, a changed default included, does). The thread counts are not compared:
    a point run on 2 threads is the same result on 1."""
    if stored is None:
        return False
    if stored == scene_json:
        return True
    from .runfile import scene_from_json, scene_to_json
    try:
        wanted = _without_threads(json.loads(scene_json))
        return (_without_threads(json.loads(stored)) == wanted
                or _without_threads(json.loads(scene_to_json(scene_from_json(stored)))) == wanted)
    except Exception:  # noqa: BLE001 - a scene this version cannot read (a field removed): not the same
        return False


def _finished_summary(folder: str, name: str, scene_json: str, until: Any = "converged",
                      start_scene: Optional[str] = None) -> Optional[dict]:
    """The summary of a finished run of this exact scene that reached ``until``, started as the point
    starts (from the bed, or from the final state of a point of the scene ``start_scene``): from the
    run file, or without one, from its summary file; else None."""
    from .runfile import Result
    path = os.path.join(folder, name + ".h5")
    if os.path.exists(path):
        try:
            r = Result(path)
        except Exception:  # noqa: BLE001 - unreadable: not finished
            return None
        if (not same_scene(r.attrs.get("scene"), scene_json) or r.attrs.get("status") != "finished"
                or not _same_start(r.attrs.get("started_from"), start_scene)):
            return None
        summary = r.summary()
        return summary if _reaches(summary, until) else None
    try:
        with open(summary_path(folder, name)) as f:
            kept = json.load(f)
    except (OSError, ValueError):
        return None
    if (not same_scene(kept.get("scene"), scene_json) or kept.get("summary", {}).get("status") != "finished"
            or not _same_start(kept.get("started_from"), start_scene)):
        return None
    summary = {k: (math.nan if v is None else v) for k, v in kept["summary"].items()}
    return summary if _reaches(summary, until) else None


#: The width [sqrt(d/g)] of the blocks a summary keeps a point's time series in (block_series):
#: 150 blocks a 1500 sqrt(d/g) run, a few kB, while q_sat's correlation time at the paper's size
#: is 20 to 110 sqrt(d/g), so averages and errors over any window of whole blocks can be had again.
SERIES_BLOCK = 10.0
#: The series kept (measure.SCALARS' flux, grains in motion, mean velocity and bed surface).
SERIES_KEPT = ("q_sat", "n", "ubar", "bed_surface")


def block_series(timeseries: Mapping[str, Any], block: float = SERIES_BLOCK) -> dict:
    """A run's time series as block means: the samples with time in [k block, (k + 1) block)
    averaged, for each block holding any. Returns ``{"block": block, "start": [...], "samples":
    [...], name: [...] for name in SERIES_KEPT}`` (block starts [sqrt(d/g)], samples per block):
    sum(mean * samples) / sum(samples) over any blocks is the mean of their samples (a summary
    keeps this, so that a point can be averaged again over a later window, as when a slow
    relaxation makes the early part differ: see docs/speed-accuracy.md)."""
    import numpy as np
    if not (isinstance(block, (int, float)) and math.isfinite(block) and block > 0):
        raise _core.ParameterError(f"block = {block!r} is invalid: the block width [sqrt(d/g)] must be a finite "
                                   "number > 0")
    t = np.asarray(timeseries["time"], dtype=float)
    index = np.floor(t / block + 1e-9).astype(np.int64)
    blocks, inverse, counts = np.unique(index, return_inverse=True, return_counts=True)
    out: dict = {"block": float(block), "start": [float(b * block) for b in blocks], "samples": counts.tolist()}
    for name in SERIES_KEPT:
        if name in timeseries:
            v = np.asarray(timeseries[name], dtype=float)
            out[name] = (np.bincount(inverse, weights=v, minlength=len(blocks)) / counts).tolist()
    return out


def _write_summary(folder: str, name: str, scene_json: str, run: Mapping[str, Any], summary: Mapping[str, Any],
                   cpu_seconds: float, started_from: Any = None, series: Optional[dict] = None) -> None:
    from .runfile import git_commit
    record = {"name": name, "scene": scene_json, "run": dict(run), "summary": dict(summary),
              "cpu_seconds": cpu_seconds, "pysed_version": _core.__version__, "git_commit": git_commit()}
    if series is not None:
        record["series"] = series
    if started_from:  # (the run file's attribute: where a point started from another's state)
        record["started_from"] = json.loads(started_from) if isinstance(started_from, (str, bytes)) else started_from
    tmp = summary_path(folder, name) + ".tmp"
    with open(tmp, "w") as f:  # NaN and inf as null: strict JSON
        f.write(json.dumps(_nan_to_none(record), indent=1, default=str))
    os.replace(tmp, summary_path(folder, name))


def _nan_to_none(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {k: _nan_to_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_nan_to_none(v) for v in value]
    return value


#: Set in a worker process of a LocalCluster that got SIGTERM (_GracefulSigterm): its points
#: checkpoint at the end of their sample and stop, as on the sweep's own stop event.
_TERMINATING = threading.Event()


def _on_worker_sigterm(signum, frame) -> None:
    _TERMINATING.set()


def _graceful_sigterm(dask_worker=None) -> bool:
    """Run in a LocalCluster worker's main thread (``Client.run``): SIGTERM (a batch scheduler's
    time limit sends it to every process of the job) no longer kills the worker mid-point; its
    points checkpoint and stop instead, and the sweep's client (which got it too) interrupts the
    sweep as on Ctrl-C. Returns whether the handler is installed."""
    import signal
    if threading.current_thread() is not threading.main_thread():
        return False
    signal.signal(signal.SIGTERM, _on_worker_sigterm)
    return True


def _stop_poller(event_name: Optional[str]):
    """A ``stop()`` for Simulation.run: True once the sweep's Dask Event is set (polled at most
    every half second of wall time, each poll being a round trip to the scheduler) or the worker
    got SIGTERM."""
    if not event_name:
        return None
    from distributed import Event
    event = Event(event_name)
    last = [0.0, False]

    def stop() -> bool:
        if _TERMINATING.is_set():
            return True
        now = _time.monotonic()
        if not last[1] and now - last[0] > 0.5:
            last[0] = now
            try:
                last[1] = bool(event.is_set())
            except Exception:  # noqa: BLE001 - scheduler gone: stop
                last[1] = True
        return last[1]
    return stop


# Run files a sweep set aside (its scene changed, or it could not be resumed): kept beside the
# points' files to look at, never a point's file. A second one of a point does not replace the
# first: <name>.stale.h5, then <name>.stale-2.h5, and so on.
_SET_ASIDE = re.compile(r"\.(stale|unresumable)(-[0-9]+)?\.h5$")


def is_set_aside(filename: str) -> bool:
    """Whether ``filename`` (a name in a sweep's points folder) is a run file the sweep set aside
    (``<name>.stale.h5``, ``<name>.unresumable-2.h5``, ...), not a point's own."""
    return _SET_ASIDE.search(os.path.basename(filename)) is not None


def _set_aside(folder: str, name: str, kind: str) -> str:
    """Renames the point ``name``'s run file in ``folder`` to ``<name>.<kind>.h5``, or, where one
    is there already, to the first free ``<name>.<kind>-N.h5`` (N = 2, 3, ...); returns the new
    file's name."""
    kept, n = f"{name}.{kind}.h5", 1
    while os.path.exists(os.path.join(folder, kept)):
        n += 1
        kept = f"{name}.{kind}-{n}.h5"
    os.replace(os.path.join(folder, name + ".h5"), os.path.join(folder, kept))
    return kept


def _point_scene(scene_spec: Mapping[str, Any], threads: int):
    """The scene of a point, run with ``threads`` OpenMP threads unless its spec sets them."""
    from . import scenes
    spec = dict(scene_spec)
    spec["simulation"] = {"threads": threads, **dict(spec.get("simulation") or {})}
    spec["bed"] = {"threads": threads, **dict(spec.get("bed") or {})}
    return scenes.from_spec(spec)


def _add_cpu_seconds(path: str, seconds: float) -> float:
    """Adds to the run file's ``cpu_seconds`` attribute (the worker process's CPU time, all threads,
    summed over the calls that ran or resumed the point) and returns the new total."""
    import h5py
    with h5py.File(path, "r+", locking=False) as h5:
        total = float(h5.attrs.get("cpu_seconds", 0.0)) + float(seconds)
        h5.attrs["cpu_seconds"] = total
    return total


def run_point(name: str, scene_spec: dict, run: dict, folder: str, stop_event: Optional[str] = None,
              start: Optional[Mapping[str, Any]] = None, start_scene: Optional[str] = None) -> dict:
    """Runs (or resumes, or skips) one point into ``folder/<name>.h5``; never raises: a failure is
    returned (and written to ``<name>.error.json``) with its message and traceback. With
    ``stop_event`` (the name of a Dask Event) the run checkpoints and stops when it is set. With
    ``start`` (the record of the point it starts from, once that one has run) and ``start_scene``
    (that point's scene, JSON) a new run starts from that point's final checkpoint
    (:func:`pysed.from_checkpoint` with this point's scene); if that point stopped unfinished this
    one does not start; if it failed, or left no final state of that scene, this one fails and says
    why (it is not run from the bed instead: its result would then stand for a warm start)."""
    from .runfile import Result, resume_info, scene_to_json
    from .simulation import Simulation, from_checkpoint, resume
    path = os.path.join(folder, name + ".h5")
    error_path = os.path.join(folder, name + ".error.json")
    record: dict[str, Any] = {"name": name, "file": path, "status": "failed", "error": None, "action": None}
    wall0 = _time.perf_counter()
    stop = _stop_poller(stop_event)
    if stop is not None and stop():
        record.update(status="interrupted", action="not started: the sweep was stopped")
        return record
    try:
        run = dict(run)
        scene = _point_scene(scene_spec, int(run.pop("threads", 1)))
        scene_json = scene_to_json(scene)
        until = run.pop("until", "converged")
        done = _finished_summary(folder, name, scene_json, until, start_scene)
        if done is not None:
            record.update(status="finished", action="skipped", summary=done)
            return record
        sim = None
        if os.path.exists(path):
            try:
                # (its attributes and checkpoint only: the samples after the checkpoint, which a
                # resume drops, may be torn by the kill that stopped it)
                attrs, checkpoint_time = resume_info(path)
                same = same_scene(attrs.get("scene"), scene_json) and _same_start(attrs.get("started_from"),
                                                                                  start_scene)
                if same and math.isfinite(checkpoint_time):
                    sim = resume(path, threads=scene.simulation.threads)  # the requested threads
                    record["action"] = f"resumed at t = {checkpoint_time:g}"
                    for key in ("sample_interval", "checkpoint_interval"):
                        run.setdefault(key, float(attrs[key]))
                    snap = float(attrs.get("snapshot_interval", 0.0) or 0.0)
                    run.setdefault("snapshot_interval", snap or None)
                elif not same:
                    kept = _set_aside(folder, name, "stale")
                    record["action"] = f"rerun: the scene or its start changed (old file kept as {kept})"
            except Exception as err:  # noqa: BLE001 - e.g. a file torn by a kill mid-flush
                if "unable to lock file" in str(err):
                    # another process writes it: most likely this point still running elsewhere (a
                    # scheduler that took a slow worker for a dead one and ran the task again).
                    # Neither renamed nor run again: the point fails, the other run goes on
                    raise _core.IoError(f"{path} is open for writing in another process (is this point still running "
                                        f"elsewhere?): left alone ({err})") from None
                # kept, not deleted: the reason goes into the record, and the file is there to look
                # at (a run that cannot go on from it starts again)
                sim = None
                kept = _set_aside(folder, name, "unresumable")
                record["action"] = (f"run: its run file could not be resumed ({type(err).__name__}: "
                                    f"{str(err)[:300]}; kept as {kept})")
            if sim is None and os.path.exists(path):  # (a file with no checkpoint yet: nothing to go on from)
                os.remove(path)
                record["action"] = record["action"] or "run: its run file had no checkpoint yet"
        cpu0 = _time.process_time()
        if sim is None:
            if start is not None and start.get("status") == "interrupted":
                record.update(status="interrupted", action=f"not started: {start.get('name')}, its start point, was stopped")
                return record
            if start is not None:
                source = _start_state(start, start_scene, os.path.dirname(os.path.abspath(folder)))
                if source is None:
                    why = (f"failed ({start.get('error')})" if start.get("status") == "failed" else
                           "left no final state of its scene (neither its run file nor one carried in start-states/)"
                           if start.get("status") == "finished" else f"is {start.get('status')}")
                    raise _core.ParameterError(
                        f"start_from: {name} starts from {start.get('name')}, which {why}: run {start.get('name')} "
                        "again (or carry its state: pysed sweep --keep, pysed validate --keep), or drop this start")
                sim = from_checkpoint(source, scene=scene, restart_clock=True)
                record["action"] = (f"run from the state of {start.get('name')} at t = "
                                    f"{sim._started_from['time']:g}")
            else:
                sim = Simulation(scene)
                record["action"] = record["action"] or "run"
            summary = sim.run(until, output=path, stop=stop, **run)
        else:
            summary = sim.run(until, stop=stop, **run)
        cpu = _add_cpu_seconds(path, _time.process_time() - cpu0)
        result = Result(path)
        record.update(status=summary["status"], summary=result.summary())
        if record["status"] == "finished":
            _write_summary(folder, name, scene_json, {"until": until, **run}, record["summary"], cpu,
                           result.attrs.get("started_from"), block_series(result.timeseries))
        if os.path.exists(error_path):
            os.remove(error_path)
    except Exception as err:  # noqa: BLE001 - a failed point is data, not a crash of the sweep
        record.update(status="failed", error=f"{type(err).__name__}: {err}", traceback=traceback.format_exc())
        with open(error_path + ".tmp", "w") as f:  # (whole or not at all, like the manifest)
            json.dump({"name": name, "scene": scene_spec, "error": record["error"],
                       "traceback": record["traceback"]}, f, indent=2, default=str)
        os.replace(error_path + ".tmp", error_path)
    record["wall_seconds_this_call"] = _time.perf_counter() - wall0
    return record


def _start_state(start: Optional[Mapping[str, Any]], start_scene: Optional[str], output: str) -> Optional[str]:
    """The run file whose checkpoint a point starts from, when its start point finished: that
    point's run file, or else its final state carried into ``output/start-states/``
    (:func:`pysed.carry.keep_start_states`), either only with a checkpoint and the start point's
    scene ``start_scene``; None when neither is there (a summary or a digest holds no state)."""
    if start is None or start.get("status") != "finished":
        return None
    from .carry import START_FOLDER, _checkpoint_time
    from .runfile import Result
    for path in (start.get("file"), os.path.join(output, START_FOLDER, f"{start.get('name')}.h5")):
        if not path or not math.isfinite(_checkpoint_time(path, finished=True)):
            continue
        try:
            if start_scene is None or same_scene(Result(path).attrs.get("scene"), start_scene):
                return path
        except Exception:  # noqa: BLE001 - unreadable: no state there
            continue
    return None


# --- the sweep (client side) ------------------------------------------------------------------

#: Dask settings for a LocalCluster the sweep makes itself (not for a scheduler or cluster it is
#: given). A point runs for minutes to hours in one task, so the cluster's housekeeping at Dask's
#: defaults only takes CPU from the points: with two single-threaded workers each running a task,
#: the scheduler, client and nannies took 6.1 to 7.8 % of a core at the defaults and 2.7 to 3.0 %
#: with these (20 s of two busy tasks on 2 cores, 2026-12-17); the 20 ms event-loop tick alone
#: cost 4.5 %. The tick only watches for a blocked event loop; the system monitor samples memory
#: and CPU for the dashboard, which is off. Work stealing stays on: it lets a free worker take a
#: point queued behind another worker's long one. A worker silent for ``worker-ttl`` is restarted by
#: the scheduler (Dask's default 5 minutes), losing its point's work since the last checkpoint: a
#: machine suspended, or workers paused (SIGSTOP) to free the cores for a benchmark, for 8 minutes
#: cost two points 20 minutes each on 2026-12-21 and put one behind a 7-hour point. A worker that
#: dies is replaced at once whatever this is (its nanny sees the process end).
OWN_CLUSTER_CONFIG = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.scheduler.worker-ttl": "2 hours",
}


class _Connection:
    """A dask.distributed Client for ``scheduler`` (see the module doc), closed on exit if we made it."""

    def __init__(self, scheduler, workers: Optional[int]) -> None:
        try:
            from distributed import Client, LocalCluster
        except ModuleNotFoundError as err:  # pragma: no cover - the [sweep] extra is missing
            raise ModuleNotFoundError("pysed.sweep needs Dask distributed: pip install 'pysed[sweep]'") from err
        self.owned: list = []
        if scheduler is None:
            from ._options import as_int
            n = as_int("workers", workers, 1, 4096) if workers is not None else (os.cpu_count() or 1)
            import dask
            with dask.config.set(OWN_CLUSTER_CONFIG):  # read as the servers start (workers get a copy)
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
                self.client = Client(cluster)
            self.owned = [self.client, cluster]
            self.client.run(_graceful_sigterm, on_error="ignore")  # workers started later keep SIGTERM's default
        elif isinstance(scheduler, Client):
            self.client = scheduler
        elif isinstance(scheduler, str):
            self.client = Client(scheduler)
            self.owned = [self.client]
        else:  # a cluster object (LocalCluster, dask-jobqueue)
            self.client = Client(scheduler)
            self.owned = [self.client]

    def close(self) -> None:
        for thing in self.owned:
            try:
                thing.close()
            except Exception:  # noqa: BLE001
                pass


def sweep(spec: Union[Mapping[str, Any], str, os.PathLike], *, output: Optional[Union[str, os.PathLike]] = None,
          scheduler: Any = None, workers: Optional[int] = None, progress: bool = True):
    """Runs a sweep (a dict, or the path of a sweep TOML file; see the module doc) on Dask and returns
    the gathered results, an ``xarray.Dataset`` also saved as ``output/sweep.nc``.

    Parameters
    ----------
    output: the folder (default: the sweep file's name without ``.toml``, or ``sweep``).
    scheduler: None (a LocalCluster of ``workers`` processes, default one per core), an address
        ``tcp://host:port``, a ``distributed.Client`` or a cluster object.
    progress: a tqdm bar across points.

    Finished points are skipped, interrupted ones resumed; failures are recorded (``status`` and
    ``error`` in the dataset and ``sweep.json``) without stopping the others.
    """
    job = _SweepJob(spec, output=output, progress=progress)
    try:
        job.submit(scheduler, workers)
        return job.finish()
    except KeyboardInterrupt:
        job.interrupt()
        raise
    finally:
        job.close()


def keep(output: Union[str, os.PathLike]) -> int:
    """Carries a sweep's unfinished points (those with a checkpoint) into ``output/in-progress/``
    (:mod:`pysed.carry`: a few MB each), for another machine to resume: copy or commit that folder
    with the sweep's ``sweep.json`` and summaries, and the next run of the sweep there goes on from
    them. Also carries, into ``output/start-states/``, the final states of finished start points
    that unfinished points still start from (``start_from``; not counted in the return value).
    Runs nothing; safe while the sweep runs. Returns how many unfinished points it wrote."""
    from .carry import FOLDER, START_FOLDER, keep_start_states, keep_unfinished
    output = os.fspath(output)
    keep_start_states(output, os.path.join(output, START_FOLDER))
    return keep_unfinished(os.path.join(output, "points"), os.path.join(output, FOLDER))


#: The Dask priorities one sweep's points take below its own (:meth:`_SweepJob.submit`): sweeps at
#: priorities p and p - 1 keep their order for up to this many points each.
POINT_PRIORITIES = 1_000_000


class _SweepJob:
    """One sweep in three steps, so that several can share a cluster (the validation suite sends
    all its cases' points at once, and no worker waits while a case's last points run): the
    constructor skips the finished points; :meth:`submit` sends the others to Dask, each ``priority``
    (higher first; the suite gives its cases falling priorities, so they run in order); :meth:`finish`
    waits for them and gathers the dataset. :meth:`interrupt` (Ctrl-C) lets the points in flight
    checkpoint and stop, and cancels the ones not started."""

    def __init__(self, spec: Union[Mapping[str, Any], str, os.PathLike], *,
                 output: Optional[Union[str, os.PathLike]] = None, progress: bool = True) -> None:
        if isinstance(spec, (str, os.PathLike)):
            if output is None:
                output = os.path.splitext(os.fspath(spec))[0]
            spec = load_spec(spec)
        self.spec = spec = _check_spec(spec)
        self.output = output = os.fspath(output or "sweep")
        self.folder = folder = os.path.join(output, "points")
        os.makedirs(folder, exist_ok=True)
        from .carry import FOLDER, seed_unfinished
        seed_unfinished(os.path.join(output, FOLDER), folder)  # runs carried from another machine
        self.points = points = expand(spec)
        self.names = names = [point_name(p) for p in points]
        if len(set(names)) != len(names):
            raise _core.ParameterError("sweep: two points have the same parameters")
        self.start_from = dict(spec.get("start_from") or {})
        from . import scenes
        built = {}
        for name, params in zip(names, points):  # every point's scene, here rather than on a worker
            try:
                built[name] = scenes.from_spec(point_spec(spec["scene"], params))
            except _core.ParameterError as err:
                raise _core.ParameterError(f"sweep: point {name}: {err}") from None
        from .simulation import _check_same_state
        for name, source in self.start_from.items():  # a start that cannot work: refused now, not hours later
            try:
                _check_same_state(built[source], built[name], f"start point {source}")
            except _core.ParameterError as err:
                raise _core.ParameterError(f"sweep: start_from: point {name}: {err}") from None
        self.start_scenes = start_scenes(spec)
        self.records: dict[str, dict] = {}
        self.manifest = {"spec": spec, "points": [{"name": n, "parameters": p} for n, p in zip(names, points)]}
        self.bar = None
        if progress:
            from tqdm import tqdm
            self.bar = tqdm(total=len(points), unit="point", desc="sweep")
        # points already finished for the same scene are not even sent to a worker
        self.todo = []
        for name, params in zip(names, points):
            rec = _skip_if_finished(name, point_spec(spec["scene"], params), spec["run"], folder,
                                    self.start_scenes.get(name))
            if rec is not None:
                self.records[name] = rec
                if self.bar is not None:
                    self.bar.update(1)
            else:
                self.todo.append((name, params))
        self.futures: dict = {}
        self.task_names: dict = {}  # Dask key -> point name (the points sent by this job)
        self.conn = None
        self.stop_name = f"pysed-sweep-stop-{os.getpid()}-{_time.time_ns()}"
        self.save_manifest()

    def save_manifest(self) -> None:
        for entry in self.manifest["points"]:
            rec = self.records.get(entry["name"])
            if rec:
                entry.update(status=rec["status"], error=rec.get("error"), action=rec.get("action"),
                             file=os.path.relpath(rec["file"], self.output))
        tmp = os.path.join(self.output, f"sweep.json.{os.getpid()}.tmp")  # (two clients never share one)
        with open(tmp, "w") as f:
            json.dump(self.manifest, f, indent=2, default=str)
        os.replace(tmp, os.path.join(self.output, "sweep.json"))

    def adopt(self, finished: Mapping[str, str]) -> int:
        """Takes over the points not finished yet that are the same run as one in ``finished``
        ({:func:`point_identity`: that point's record}, from :func:`finished_points`, e.g. another
        sweep's): their files are copied, not rerun. Returns how many."""
        adopted = 0
        for name, params in list(self.todo):
            if name in self.start_from:  # (a run from another point's state is its own)
                continue
            key = point_identity(point_spec(self.spec["scene"], params), self.spec["run"])
            source = finished.get(key) if key is not None else None
            if source is None or os.path.abspath(source["file"]) == os.path.abspath(os.path.join(self.folder, name + ".h5")):
                continue
            self.records[name] = copy_point(source, name, self.folder)
            self.todo.remove((name, params))
            adopted += 1
            if self.bar is not None:
                self.bar.update(1)
        if adopted:
            self.save_manifest()
        return adopted

    def submit(self, scheduler: Any = None, workers: Optional[int] = None, priority: int = 0,
               twins: Optional[dict] = None) -> None:
        """Sends the points not finished yet to the cluster (a connection made here is closed by
        :meth:`close`). A point that is the same run (:func:`point_identity`) as one sent before it
        is not run twice: it waits for that one and copies its file (:func:`copy_point`), unless it
        has a run of its own to resume. ``twins`` ({identity: future}) carries the points sent
        across the jobs of one cluster (the validation suite's cases); the points sent here join it."""
        if not self.todo:
            return
        self.conn = _Connection(scheduler, workers)
        twins = {} if twins is None else twins
        token = self.stop_name.removeprefix("pysed-sweep-stop-")
        folder = os.path.abspath(self.folder)
        todo = []
        for name, params in self.todo:
            scene = point_spec(self.spec["scene"], params)
            key = point_identity(scene, self.spec["run"])
            todo.append((name, scene, key, _resumable(os.path.join(folder, name + ".h5"), key,
                                                      self.start_scenes.get(name))))
        # the points with a run to resume first (their results come soonest), then in the sweep's
        # order; each its own priority below ``priority`` (Dask does not keep the order of equal ones)
        todo.sort(key=lambda t: not t[3])
        # a point started from another's state is sent after it, with that point's future (Dask runs
        # it once that one has run) or, when that one is done already, its record
        todo = _after_their_start_points(todo, self.start_from)
        sent = {}
        for rank, (name, scene, key, resumable) in enumerate(todo):
            order = priority * POINT_PRIORITIES - rank
            warm = name in self.start_from
            if key in twins and not resumable and not warm:
                task = f"pysed-copy-{name}-{token}"
                fut = self.conn.client.submit(copy_point, twins[key], name, folder, key=task, pure=False,
                                              priority=order)
            else:
                start = None
                if warm:
                    source = self.start_from[name]
                    start = sent.get(source) or self.records.get(source) or {"name": source, "status": "missing"}
                task = f"pysed-point-{name}-{token}"
                fut = self.conn.client.submit(run_point, name, scene, self.spec["run"], folder, self.stop_name, start,
                                              self.start_scenes.get(name), key=task, pure=False, priority=order)
                if key is not None and not warm:
                    twins.setdefault(key, fut)
            sent[name] = fut
            self.futures[fut] = name
            self.task_names[task] = name

    def _collect(self, fut) -> None:
        name = self.futures[fut]
        try:
            rec = fut.result()
        except Exception as err:  # noqa: BLE001 - e.g. KilledWorker after repeated worker deaths
            rec = {"name": name, "file": os.path.join(self.folder, name + ".h5"), "status": "failed",
                   "error": f"{type(err).__name__}: {err}", "action": lost_action(err, name, self.task_names)}
        self.records[name] = rec
        self.save_manifest()
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix_str(f"{name}: {rec['status']}")

    def finish(self):
        """Waits for the submitted points, then gathers (and saves) the dataset."""
        if self.futures:
            from distributed import as_completed
            for fut in as_completed([f for f in self.futures if self.futures[f] not in self.records]):
                self._collect(fut)
        if self.bar is not None:
            self.bar.close()
        self.save_manifest()
        ds = gather(self.spec, self.names, self.points, self.records)
        ds.to_netcdf(os.path.join(self.output, "sweep.nc"), engine="h5netcdf")
        from .carry import FOLDER, drop_finished
        drop_finished(os.path.join(self.output, FOLDER), [n for n, r in self.records.items() if r["status"] == "finished"])
        return ds

    def interrupt(self) -> None:
        """Ctrl-C: the points in flight checkpoint and stop (resumed by the next run of the sweep),
        the points not started are cancelled; a second Ctrl-C stops at once."""
        interrupt_all([self])

    def _pending(self) -> list:
        return [f for f in self.futures if self.futures[f] not in self.records]

    def _collect_done(self) -> None:
        for f in self._pending():
            if f.status in ("finished", "error"):
                self._collect(f)
        self.save_manifest()

    def close(self) -> None:
        if self.conn is not None:
            self.conn.close()
            self.conn = None
        if self.bar is not None:
            self.bar.close()


def lost_action(err: BaseException, name: str, task_names: Mapping[Any, str]) -> str:
    """What a point whose future raised ``err`` instead of returning its record went through, for
    its ``action``: Dask's KilledWorker names the task whose workers died, this point's own or
    that of the point it waited on (its start point, or the same run it copies), which Dask
    then fails too without running this one. ``task_names`` maps Dask keys to point names."""
    task = getattr(err, "task", None) if type(err).__name__ == "KilledWorker" else None
    if task is None:
        return "lost"
    dead = getattr(err, "allowed_failures", None)
    times = f"{dead + 1} workers" if isinstance(dead, int) else "the workers"
    other = task_names.get(task)
    if other is not None and other != name:
        return (f"not started: it waited on point {other}, which was lost ({times} died running it); "
                "run the sweep again to run both")
    return (f"lost: {times} died running it (out of memory, or a crash: see the worker logs); its last "
            "checkpoint is kept, so running the sweep again resumes it")


def interrupt_all(jobs: list, timeout: float = 120.0) -> list:
    """Ctrl-C for sweeps sharing a cluster: every job's points are told to stop at once (the ones in
    flight checkpoint, the ones not started return), then all are waited for, ``timeout`` seconds
    in all. Stopping the jobs one after the other would let a later job's points start on a worker
    freed by an earlier one's, and an earlier job's point queued behind it on that worker would
    keep its wait past the timeout. Returns the points that did not stop in time, as
    ``<sweep folder>/<point>`` (they resume from their last regular checkpoint)."""
    from distributed import Event, wait
    jobs = [j for j in jobs if j._pending()]
    if not jobs:
        return []
    message = ("interrupted: the points in flight are writing their checkpoints (up to %g s; a second "
               "Ctrl-C stops at once), the others are cancelled ..." % timeout)
    bar = next((j.bar for j in jobs if j.bar is not None), None)
    if bar is not None:
        bar.write(message)
    else:  # quiet: still say why it has not stopped yet
        print(message, file=sys.stderr, flush=True)
    for job in jobs:
        Event(job.stop_name, client=job.conn.client).set()
    pending = [f for job in jobs for f in job._pending()]
    try:
        wait(pending, timeout=timeout)
    except TimeoutError:
        pass
    late = []
    for job in jobs:
        job._collect_done()
        late += [f"{os.path.basename(os.path.normpath(job.output))}/{job.futures[f]}" for f in job._pending()]
    if late:
        print(f"{len(late)} point(s) did not stop within {timeout:g} s ({', '.join(late)}): they resume from "
              "their last regular checkpoint", file=sys.stderr, flush=True)
    return late


def _after_their_start_points(todo: list, start_from: Mapping[str, str]) -> list:
    """``todo`` (tuples whose first item is a point's name) reordered so that every point comes after
    the point it starts from (when that one is in ``todo`` too), the order otherwise kept."""
    names = {t[0] for t in todo}
    done: set = set()
    ordered: list = []
    pending = list(todo)
    while pending:
        for t in pending:
            source = start_from.get(t[0])
            if source is None or source not in names or source in done:
                ordered.append(t)
                done.add(t[0])
                pending.remove(t)
                break
        else:  # pragma: no cover - cycles are refused with the specification
            raise _core.ParameterError("sweep: start_from has a cycle")
    return ordered


def _resumable(path: str, identity: Optional[str], start_scene: Optional[str] = None) -> bool:
    """Whether a point's run file holds a checkpoint of this point's scene (``identity``, from
    :func:`point_identity`), started as the point starts (``start_scene``, see
    :func:`_finished_summary`), to go on from."""
    if identity is None or not os.path.exists(path):
        return False
    from .runfile import Result
    try:
        r = Result(path)
        return same_scene(r.attrs.get("scene"), identity_scene(identity)) and \
            _same_start(r.attrs.get("started_from"), start_scene) and math.isfinite(r.checkpoint_time)
    except Exception:  # noqa: BLE001 - unreadable: nothing to resume
        return False


def _skip_if_finished(name: str, scene_spec: dict, run: dict, folder: str,
                      start_scene: Optional[str] = None) -> Optional[dict]:
    path = os.path.join(folder, name + ".h5")
    if not os.path.exists(path) and not os.path.exists(summary_path(folder, name)):
        return None
    from .runfile import scene_to_json
    try:
        scene_json = scene_to_json(_point_scene(scene_spec, int(run.get("threads", 1))))
    except Exception:  # noqa: BLE001 - an invalid point: let the worker report it
        return None
    done = _finished_summary(folder, name, scene_json, run.get("until", "converged"), start_scene)
    if done is None:
        return None
    return {"name": name, "file": path, "status": "finished", "action": "skipped", "summary": done}


#: Run options that do not change a run's results: thread counts (bit-identical for any count) and
#: how often it checkpoints (every sample is a state the run goes through whether it stops there
#: or not: resuming from any checkpoint is bit-identical).
RESULT_NEUTRAL_RUN_KEYS = ("threads", "checkpoint_interval")


def point_identity(scene_spec: Mapping[str, Any], run: Mapping[str, Any]) -> Optional[str]:
    """What makes two points the same run, whatever sweep or case they belong to: the resolved scene
    (every field, the preset's name included) and the run options, those that do not change the
    results aside (:data:`RESULT_NEUTRAL_RUN_KEYS`). None for a point whose scene cannot be built."""
    from .runfile import scene_to_json
    try:
        scene = json.loads(scene_to_json(_point_scene(scene_spec, int(run.get("threads", 1)))))
    except Exception:  # noqa: BLE001 - an invalid point has no twin
        return None
    return json.dumps({"scene": json.loads(_without_threads(scene)),
                       "run": {k: v for k, v in run.items() if k not in RESULT_NEUTRAL_RUN_KEYS}}, sort_keys=True,
                      default=str)


def identity_scene(identity: str) -> str:
    """The scene JSON (without thread counts) of a :func:`point_identity`, for :func:`same_scene`."""
    return json.dumps(json.loads(identity)["scene"])


def finished_points(spec: Mapping[str, Any], folder: str) -> dict:
    """The finished points of a sweep ``spec`` found in ``folder`` (a sweep's ``points/``, or a
    validation record's), as {point_identity: the point's record (its run file and summary)}."""
    spec = _check_spec(spec)
    found = {}
    if not os.path.isdir(folder):
        return found
    for params in expand(spec):
        name = point_name(params)
        if name in spec.get("start_from", {}):  # (a run from another point's state is no cold run's twin)
            continue
        path = os.path.join(folder, name + ".h5")
        scene = point_spec(spec["scene"], params)
        done = _skip_if_finished(name, scene, spec["run"], folder) if os.path.exists(path) else None
        if done is not None:
            key = point_identity(scene, spec["run"])
            if key is not None:
                found.setdefault(key, done)
    return found


def _copy_run(source: str, folder: str, name: str) -> str:
    """Copies a finished run file (and its summary file) to ``folder/<name>.h5``, noting where it
    came from (attribute ``copied_from``)."""
    import shutil

    import h5py
    path = os.path.join(folder, name + ".h5")
    tmp = path + ".copy.tmp"
    shutil.copy2(source, tmp)
    with h5py.File(tmp, "r+", locking=False) as h5:
        h5.attrs["copied_from"] = os.path.abspath(source)
    os.replace(tmp, path)
    kept = summary_path(os.path.dirname(source), os.path.splitext(os.path.basename(source))[0])
    if os.path.exists(kept):
        with open(kept) as f:
            record = json.load(f)
        record["name"] = name
        with open(summary_path(folder, name) + ".tmp", "w") as f:
            f.write(json.dumps(record, indent=1))
        os.replace(summary_path(folder, name) + ".tmp", summary_path(folder, name))
    return path


def copy_point(source: dict, name: str, folder: str) -> dict:
    """Runs on a worker once the point it copies (``source``: that point's record, from
    :func:`run_point`) has run: the same run under this point's name, its file copied if it
    finished, its status and error taken over if not (the same scene fails, or stops, alike)."""
    path = os.path.join(folder, name + ".h5")
    record: dict[str, Any] = {"name": name, "file": path, "status": source.get("status", "failed"),
                              "error": source.get("error"), "action": f"the same run as {source.get('file')}"}
    try:
        if record["status"] == "finished":
            _copy_run(source["file"], folder, name)
            record.update(summary=source.get("summary"), action=f"copied from {source['file']} (the same run)")
    except Exception as err:  # noqa: BLE001 - like run_point: never raises
        record.update(status="failed", error=f"{type(err).__name__}: {err}", traceback=traceback.format_exc())
    return record


def gather(spec: Mapping[str, Any], names: list[str], points: list[dict], records: Mapping[str, dict]):
    """The results of the points as an ``xarray.Dataset``: for a pure grid, one dimension per swept
    parameter; otherwise a ``point`` dimension with each parameter as a coordinate."""
    import numpy as np
    import xarray as xr
    fields = [f"{q}{suffix}" for q in QUANTITIES for suffix in ("", "_stderr")] + [
        "time", "wall_seconds", "bed_eroded_at", "transport_ceased_at", "q_sat_drift", "peak_overlap"]
    values = {f: np.full(len(points), np.nan) for f in fields}
    status = np.array(["missing"] * len(points), dtype=object)
    error = np.array([""] * len(points), dtype=object)
    soft = np.array([""] * len(points), dtype=object)
    for k, name in enumerate(names):
        rec = records.get(name)
        if rec is None:
            continue
        status[k] = rec["status"]
        error[k] = rec.get("error") or ""
        summary = rec.get("summary") or {}
        soft[k] = summary.get("soft_contact_warning") or ""
        for f in fields:
            if f in summary and summary[f] is not None:
                values[f][k] = float(summary[f])
    grid = spec.get("grid") or {}
    attrs = {"spec": json.dumps(spec, default=str), "pysed_version": _core.__version__}
    if grid and not spec.get("points"):
        shape = tuple(len(v) for v in grid.values())
        dims = tuple(grid)
        data = {f: (dims, v.reshape(shape)) for f, v in values.items()}
        data["status"] = (dims, status.astype(str).reshape(shape))
        data["error"] = (dims, error.astype(str).reshape(shape))
        data["soft_contact_warning"] = (dims, soft.astype(str).reshape(shape))
        data["file"] = (dims, np.array([os.path.join("points", n + ".h5") for n in names]).reshape(shape))
        coords = {k: list(v) for k, v in grid.items()}
        ds = xr.Dataset(data, coords=coords, attrs=attrs)
    else:
        data = {f: ("point", v) for f, v in values.items()}
        data["status"] = ("point", status.astype(str))
        data["error"] = ("point", error.astype(str))
        data["soft_contact_warning"] = ("point", soft.astype(str))
        data["file"] = ("point", np.array([os.path.join("points", n + ".h5") for n in names]))
        keys = sorted({k for p in points for k in p})
        coords: dict[str, Any] = {"point": names}
        for key in keys:
            col = [p.get(key) for p in points]
            if all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in col):
                coords[key] = ("point", np.array(col, dtype=float))
            else:
                coords[key] = ("point", np.array([str(c) for c in col]))
        ds = xr.Dataset(data, coords=coords, attrs=attrs)
    ds["q_sat"].attrs.update(long_name="saturated flux Q = q_sat / sqrt((s-1) g d^3) (paper's Eq. 12)")
    ds["n"].attrs.update(long_name="moving-grain density (Eq. 14)", units="1/d^2")
    ds["ubar"].attrs.update(long_name="mean grain velocity (Eq. 14)", units="sqrt(g d)")
    ds["wall_seconds"].attrs.update(long_name="wall time of the run", units="s")
    ds["peak_overlap"].attrs.update(long_name="largest contact overlap reached in any step of the run (nan: not "
                                    "recorded)", units="d")
    ds["bed_eroded_at"].attrs.update(long_name="time the bed was eroded down to its fixed bottom (nan: it held); "
                                     "the flux of such a point is supply-limited", units="sqrt(d/g)")
    ds["q_sat_drift"].attrs.update(long_name="the two halves of q_sat's steady part apart, in standard errors: beyond "
                                   "2 the flux was still drifting when the run ended (pysed.statistics.drift_score)")
    ds["soft_contact_warning"].attrs.update(long_name="the pysed.SoftContactWarning the point's scene drew when "
                                            "built ('': none): its contacts may be too soft for a long run's "
                                            "fastest impacts")
    ds["transport_ceased_at"].attrs.update(long_name="time from which no grain moved: the bed came to rest and the "
                                           "saturated flux is 0 (nan: transport went on)", units="sqrt(d/g)")
    return ds


def results(spec: Union[Mapping[str, Any], str, os.PathLike], *,
            output: Optional[Union[str, os.PathLike]] = None):
    """A sweep's results so far, as the ``xarray.Dataset`` :func:`sweep` returns, without running
    or writing anything: safe beside the sweep while it runs, and on another machine from its
    committed summaries and carried runs. For an interim look at a sweep that takes days.

    ``spec`` and ``output`` as for :func:`sweep`. A finished point (its run file or summary, the
    same scene run to its ``until``) has status ``"finished"`` and its results; a point with a
    checkpoint of its scene to go on from (in ``points/`` or carried in ``in-progress/``) has
    ``"unfinished"`` and ``time`` the checkpoint's; every other point ``"missing"`` (not started,
    its scene changed since, or started from another point's state and not finished)."""
    from .carry import FOLDER
    from .runfile import Result
    if isinstance(spec, (str, os.PathLike)):
        if output is None:
            output = os.path.splitext(os.fspath(spec))[0]
        spec = load_spec(spec)
    spec = _check_spec(spec)
    output = os.fspath(output or "sweep")
    folder = os.path.join(output, "points")
    points = expand(spec)
    names = [point_name(p) for p in points]
    starts = start_scenes(spec)
    records = {}
    for name, params in zip(names, points):
        scene = point_spec(spec["scene"], params)
        rec = _skip_if_finished(name, scene, spec["run"], folder, starts.get(name))
        if rec is None and name not in (spec.get("start_from") or {}):
            key = point_identity(scene, spec["run"])
            for path in (os.path.join(folder, name + ".h5"), os.path.join(output, FOLDER, name + ".h5")):
                if _resumable(path, key):
                    try:
                        time = Result(path).checkpoint_time
                    except Exception:  # noqa: BLE001 - being written: the other copy, or nothing
                        continue
                    rec = {"name": name, "file": path, "status": "unfinished", "summary": {"time": time}}
                    break
        if rec is not None:
            records[name] = rec
    return gather(spec, names, points, records)


def open_sweep(path: Union[str, os.PathLike]):
    """The gathered results of a sweep folder (or its ``sweep.nc``) as an ``xarray.Dataset``."""
    import xarray as xr
    path = os.fspath(path)
    if os.path.isdir(path):
        path = os.path.join(path, "sweep.nc")
    return xr.load_dataset(path, engine="h5netcdf")


__all__ = ["block_series", "expand", "gather", "keep", "load_spec", "open_sweep", "point_name", "point_spec", "results", "run_point",
           "sweep"]
