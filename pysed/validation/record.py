"""A case's record: its finished points and what they measured, small enough to commit.

A full validation case takes hours, longer than a working session, and the machine it ran on may
not be there the next day. Its run files (several MB a point: particle snapshots, every profile,
a checkpoint) stay in ``report/runs/``; the record, ``validation/results/<mode>/<case>/``, keeps
what the analysis needs of every finished point, so a case accumulates its points over several
sessions and machines, and a report rendered anywhere re-analyses them:

``points/<point>.h5``
    a *digest* of the point's run file (:func:`digest`, ~100 kB): the same format, with all its
    attributes (scene, status, provenance, wall and CPU time, the time transport ceased or the bed
    eroded), its whole time series, and its profiles averaged over the steady part of the run (the
    one profile the analyses use) in place of every snapshot; no particles, no checkpoint.
    Written as soon as the case is rendered or interrupted (Ctrl-C).
``record.json``, ``sweep.nc``, ``points.csv``
    written when the whole case has run: its sweep specification, what it measured and its checks
    as measured then, the cost, the provenance (pysed version, git commits of the report and of the
    points, date, machine); the per-point results (``pysed.open_sweep``) and the same as a table.

``in-progress/<point>.h5``
    a point not finished yet, carried to the next machine (:func:`pysed.carry.carry`, a few MB): its run file up
    to its last checkpoint (attributes, time series, profiles, the bed, the checkpoint), so a point
    that takes longer than a session goes on where it stopped instead of starting again. Written by
    ``pysed validate --keep`` (runs nothing; safe while the runs go on), ``--render-only`` and an
    interrupt; removed once the point is finished and digested. Commit them at the end of a
    session; they are replaced, not accumulated, from one session to the next.
``start-states/<point>.h5``
    the final state of a finished point that a point not finished yet starts from (the case's
    ``start_from``; :func:`pysed.carry.keep_start_states`, a few MB): its digest holds no
    checkpoint. Written (or replaced, when its start point ran again) with the digests and removed
    once no unfinished point needs it; copied back into the runs folder's ``start-states/`` before
    the case runs (replacing what is there).

Before a case runs, its recorded points are copied into its runs folder (:func:`seed`) where that
has no finished run of them: the sweep skips them (a digest is a finished run of the same scene),
and only the points not recorded yet run. A digest made for another scene is not used: the sweep
runs that point again. A carried point is copied where the runs folder has no run of it, or one
checkpointed earlier: the sweep resumes it from its checkpoint (bit-identically to the run that
wrote it on the same build; on another machine or build, a realisation of the same scene that
differs after the checkpoint in the rounding, as any rerun there would). ``--render-only`` renders
a case with no runs folder from its record.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import shutil
from typing import Optional

from ..carry import FOLDER, START_FOLDER, copy_files, drop_finished, keep_start_states, keep_unfinished, seed_unfinished
from ..sweeps import is_set_aside

#: The format version of ``record.json``.
RECORD_FORMAT = 1
RECORD_FILE = "record.json"
#: The record's folder of carried unfinished points: the same name as a sweep's (:data:`pysed.carry.FOLDER`).
IN_PROGRESS = FOLDER


def folder(records: str, mode: str, case_name: str) -> str:
    """Where a case's record lives under a records folder."""
    return os.path.join(records, mode, case_name)


def _status(path: str) -> Optional[str]:
    import h5py
    try:
        with h5py.File(path, "r", locking=False) as h5:
            return str(h5.attrs.get("status"))
    except OSError:
        return None


def is_digest(path: str) -> bool:
    import h5py
    try:
        with h5py.File(path, "r", locking=False) as h5:
            return bool(h5.attrs.get("digest", False))
    except OSError:
        return False


def digest(source: str, target: str) -> str:
    """Writes ``target``, the digest of the finished run file ``source``: its attributes, time series
    and steady-part mean profiles (one profile at the time the steady part begins, which is what
    :func:`pysed.validation.analyses.steady_profiles` averages), in the run-file format."""
    import h5py
    import numpy as np

    from ..statistics import mean_and_error
    tmp = target + ".tmp"
    os.makedirs(os.path.dirname(os.path.abspath(target)), exist_ok=True)
    with h5py.File(source, "r", locking=False) as src, h5py.File(tmp, "w") as dst:
        for k, v in src.attrs.items():
            dst.attrs[k] = v
        dst.attrs["digest"] = True
        dst.attrs["digest_of"] = os.path.basename(source)
        ts = dst.create_group("timeseries")
        series = {k: v[()] for k, v in src["timeseries"].items()}
        for k, v in series.items():
            ts.create_dataset(k, data=v, **({"compression": "gzip", "shuffle": True} if v.size else {}))
        pr = dst.create_group("profiles")
        sp = src["profiles"]
        if "z" in sp and "time" in sp and sp["time"].shape[0] > 0:
            t = series["time"]
            t0 = float(t[mean_and_error(series["q_sat"]).start]) if len(t) else 0.0
            times = sp["time"][()]
            sel = times >= t0
            if not sel.any():
                sel[:] = True
            pr.create_dataset("z", data=sp["z"][()])
            pr.create_dataset("time", data=np.array([t0]))
            for k in sp:
                if k not in ("z", "time"):
                    pr.create_dataset(k, data=sp[k][()][sel].mean(axis=0, keepdims=True), compression="gzip",
                                      shuffle=True)
            pr.attrs["averaged_over"] = (f"{int(sel.sum())} profiles from t = {float(times[sel][0]):.6g}"
                                         + (f"; {sp.attrs['carried']}" if "carried" in sp.attrs else ""))
    os.replace(tmp, target)
    return target


def keep_in_progress(records: str, mode: str, case_name: str, runs: str) -> int:
    """Carries every unfinished point of a runs folder that has a checkpoint into the case's record
    (``in-progress/``; :func:`pysed.carry.keep_unfinished`); returns how many it wrote."""
    return keep_unfinished(os.path.join(runs, "points"), os.path.join(folder(records, mode, case_name), IN_PROGRESS))


def keep_finished(records: str, mode: str, case_name: str, runs: str) -> int:
    """Digests every finished point of a runs folder into the case's record (those not digested yet,
    or rewritten since); returns how many it wrote."""
    points = os.path.join(runs, "points")
    if not os.path.isdir(points):
        return 0
    out = os.path.join(folder(records, mode, case_name), "points")
    written = 0
    for name in sorted(os.listdir(points)):
        if not name.endswith(".h5") or is_set_aside(name):  # (a stale or unresumable file: no point's)
            continue
        src = os.path.join(points, name)
        dst = os.path.join(out, name)
        if _status(src) != "finished":
            continue
        # recorded already: a digest seeded from this record keeps its time
        if not (os.path.exists(dst) and os.path.getmtime(dst) >= os.path.getmtime(src)):
            if is_digest(src):  # a digest from elsewhere: another case's record, copied (the same run)
                os.makedirs(out, exist_ok=True)
                shutil.copy2(src, dst)
            else:
                digest(src, dst)
            written += 1
        # finished and digested: the record holds its digest, not its carried run, whoever digested
        # it (a validation run of older code left carried runs of finished points behind)
        drop_finished(os.path.join(folder(records, mode, case_name), IN_PROGRESS), [name[:-len(".h5")]])
    # the final states of finished start points that unfinished points still need (start_from);
    # those no point needs any more go (a case run to the end keeps none)
    keep_start_states(runs, os.path.join(folder(records, mode, case_name), START_FOLDER))
    return written


def keep(records: str, mode: str, case_name: str, runs: str) -> tuple:
    """:func:`keep_finished` then :func:`keep_in_progress`: (digested, carried)."""
    return keep_finished(records, mode, case_name, runs), keep_in_progress(records, mode, case_name, runs)


def seed(records: Optional[str], mode: str, case_name: str, runs: str, *, with_sweep: bool = False) -> int:
    """Copies the case's recorded points into its runs folder where that has no finished run of them,
    and its carried unfinished points where that has no run of them checkpointed as late (and, with
    ``with_sweep``, the record's ``sweep.nc`` where the folder has none); returns how many."""
    if not records:
        return 0
    where = folder(records, mode, case_name)
    points = os.path.join(runs, "points")
    copied = copy_files(os.path.join(where, "points"), points, lambda dst, src: _status(dst) == "finished")
    copied += seed_unfinished(os.path.join(where, IN_PROGRESS), points)
    # the carried final states of start points (start_from), for the points that start from them
    copied += copy_files(os.path.join(where, START_FOLDER), os.path.join(runs, START_FOLDER), lambda dst, src: False)
    sweep_nc = os.path.join(where, "sweep.nc")
    if with_sweep and os.path.exists(sweep_nc) and not os.path.exists(os.path.join(runs, "sweep.nc")):
        os.makedirs(runs, exist_ok=True)
        shutil.copy2(sweep_nc, os.path.join(runs, "sweep.nc"))
    return copied


def recorded_points(records: Optional[str], mode: str, case_name: str) -> int:
    """How many points a case's record holds."""
    if not records:
        return 0
    recorded = os.path.join(folder(records, mode, case_name), "points")
    return sum(n.endswith(".h5") and not is_set_aside(n) for n in os.listdir(recorded)) if os.path.isdir(recorded) else 0


def _finite(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _points_csv(ds, path: str) -> None:
    """One row per point: the swept parameters and the point's scalar results."""
    ds[[v for v in ds.data_vars if ds[v].dims == ds["status"].dims]].to_dataframe().reset_index().to_csv(
        path, index=False, float_format="%.10g")


def write(records: str, case, mode: str, section: dict, runs: str) -> str:
    """Writes the case's ``record.json``, ``sweep.nc`` and ``points.csv`` from a report section
    rendered from its runs (and digests its finished points); returns the record's folder."""
    from .. import __version__
    from ..runfile import git_commit
    out = folder(records, mode, case.name)
    keep_finished(records, mode, case.name, runs)
    os.makedirs(out, exist_ok=True)
    ds = section["ds"]
    shutil.copy2(os.path.join(runs, "sweep.nc"), os.path.join(out, "sweep.nc"))
    _points_csv(ds, os.path.join(out, "points.csv"))
    results = section.get("results", {})
    commits = sorted({str(r.attrs["git_commit"]) for r in results.values() if r.attrs.get("git_commit")})
    rec = {
        "pysed-record": RECORD_FORMAT,
        "case": case.name,
        "mode": mode,
        "title": case.title,
        "spec": json.loads(ds.attrs["spec"]),
        "measured": {k: _finite(float(v)) if isinstance(v, (int, float)) else v
                     for k, v in section["measured"].items()},
        "checks": [{k: _finite(c[k]) for k in ("name", "quantity", "measured", "expected_text", "passed")}
                   for c in section["checks"]],
        "cost": {k: _finite(v) for k, v in section["cost"].items() if k != "elapsed_this_call"},
        "points_not_finished": [list(p) for p in section["failed_points"]],
        "provenance": {
            "pysed_version": __version__,
            "git_commit": git_commit(),
            "point_git_commits": commits,
            "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{platform.node()}, {platform.machine()}, {os.cpu_count()} cores, "
                       f"Python {platform.python_version()}",
        },
    }
    with open(os.path.join(out, RECORD_FILE + ".tmp"), "w") as f:
        json.dump(rec, f, indent=1)
        f.write("\n")
    os.replace(os.path.join(out, RECORD_FILE + ".tmp"), os.path.join(out, RECORD_FILE))
    return out


__all__ = ["IN_PROGRESS", "RECORD_FILE", "RECORD_FORMAT", "digest", "folder", "is_digest", "keep",
           "keep_finished", "keep_in_progress", "recorded_points", "seed", "write"]
