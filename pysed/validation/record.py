"""A case's record: what one of its runs measured, small enough to commit to the repository.

A full validation run takes hours per case and the machine it ran on may not be there the next day:
the record keeps its outcome where the suite lives (``validation/results/<mode>/<case>/``, written
by ``pysed validate --full``), so the report shows every case measured so far, on whatever machine
it is rendered. A record folder holds

``record.json``
    the case's sweep specification (the record is used only while it equals the case's current
    one), what the analysis measured (the checks are evaluated again from these values, so a changed
    tolerance or known deviation takes effect without a rerun), the cost, the points left out of
    the fits and why, the figures' captions, and the provenance: pysed version, git commits (of the
    report and of the point runs), date, machine.
``sweep.nc``
    the per-point results (``pysed.open_sweep``): Q, n, ubar with their standard errors, wall time,
    status, the time transport ceased or the bed eroded.
``points.csv``
    the same, one row per point, for a spreadsheet.
``*.png``
    the figures as drawn when the record was written (a data set added later appears in them only
    after a rerun).

The run files themselves (several MB a point) are not kept: a record can be shown, not re-analysed.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import shutil
from typing import Any, Optional

#: The format version of ``record.json``.
RECORD_FORMAT = 1
RECORD_FILE = "record.json"


def folder(records: str, mode: str, case_name: str) -> str:
    """Where a case's record lives under a records folder."""
    return os.path.join(records, mode, case_name)


def _finite(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _point_commits(results: dict) -> list[str]:
    commits = set()
    for r in results.values():
        c = r.attrs.get("git_commit")
        if c:
            commits.add(str(c))
    return sorted(commits)


def _points_csv(ds, path: str) -> None:
    """One row per point: the swept parameters and the point's scalar results."""
    ds[[v for v in ds.data_vars if ds[v].dims == ds["status"].dims]].to_dataframe().reset_index().to_csv(
        path, index=False, float_format="%.10g")


def write(records: str, case, mode: str, section: dict, runs: str, commit: str) -> str:
    """Writes (replaces) ``case``'s record from a report section rendered from its runs; returns the folder."""
    from .. import __version__
    out = folder(records, mode, case.name)
    tmp = out + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    figures = []
    for path, caption in section["figures"]:
        name = os.path.basename(path)
        shutil.copy2(path, os.path.join(tmp, name))
        figures.append({"file": name, "caption": caption})
    ds = section["ds"]
    shutil.copy2(os.path.join(runs, "sweep.nc"), os.path.join(tmp, "sweep.nc"))
    _points_csv(ds, os.path.join(tmp, "points.csv"))
    cost = {k: _finite(v) for k, v in section["cost"].items() if k != "elapsed_this_call"}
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
        "cost": cost,
        "failed_points": [list(p) for p in section["failed_points"]],
        "eroded_points": [list(p) for p in section.get("eroded_points", [])],
        "rest_points": [list(p) for p in section.get("rest_points", [])],
        "drifting_points": [list(p) for p in section.get("drifting_points", [])],
        "figures": figures,
        "provenance": {
            "pysed_version": __version__,
            "git_commit": commit,
            "point_git_commits": _point_commits(section.get("results", {})),
            "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{platform.node()}, {platform.machine()}, {os.cpu_count()} cores, "
                       f"Python {platform.python_version()}",
        },
    }
    with open(os.path.join(tmp, RECORD_FILE), "w") as f:
        json.dump(rec, f, indent=1, sort_keys=False)
        f.write("\n")
    shutil.rmtree(out, ignore_errors=True)
    os.replace(tmp, out)
    return out


def read(records: Optional[str], mode: str, case_name: str) -> Optional[dict]:
    """A case's record (with ``folder`` added), or None when there is none or it cannot be read."""
    if not records:
        return None
    where = folder(records, mode, case_name)
    try:
        with open(os.path.join(where, RECORD_FILE)) as f:
            rec = json.load(f)
    except (OSError, ValueError):
        return None
    if rec.get("pysed-record") != RECORD_FORMAT or rec.get("case") != case_name or rec.get("mode") != mode:
        return None
    rec["folder"] = where
    return rec


def section_from(rec: dict, case, output: str, datasets: list) -> dict:
    """A report section from a record: its figures copied into the report, its measures as recorded
    (the checks are evaluated by the caller from them)."""
    figdir = os.path.join(output, "figures", case.name)
    os.makedirs(figdir, exist_ok=True)
    figures = []
    for fig in rec.get("figures", []):
        src = os.path.join(rec["folder"], fig["file"])
        if os.path.exists(src):
            dst = os.path.join(figdir, fig["file"])
            shutil.copy2(src, dst)
            figures.append((dst, fig["caption"]))
    measured = {k: (math.nan if v is None else v) for k, v in rec.get("measured", {}).items()}
    cost = {"wall_seconds": 0.0, "cpu_seconds": math.nan, "points": 0, **{k: (math.nan if v is None else v)
                                                                            for k, v in rec.get("cost", {}).items()}}
    return {"case": case, "record": rec, "measured": measured, "figures": figures, "cost": cost,
            "datasets": [d for d in datasets if case.name in d.cases], "error": None,
            "failed_points": [tuple(p) for p in rec.get("failed_points", [])],
            "eroded_points": [tuple(p) for p in rec.get("eroded_points", [])],
            "rest_points": [tuple(p) for p in rec.get("rest_points", [])],
            "drifting_points": [tuple(p) for p in rec.get("drifting_points", [])]}


__all__ = ["RECORD_FILE", "RECORD_FORMAT", "folder", "read", "section_from", "write"]
