"""Where a suite's runs stand, point by point, without running anything (``pysed validate --status``).

A full case takes hours and goes on over several sessions; this reads its runs folder
(``report/runs/<case>-<mode>/points/``) and its record (``validation/results/<mode>/<case>/``)
and says for each point whether it is finished (and recorded), in progress (the time of its last
checkpoint, against the time it may run to; a point carried in the record, :data:`pysed.validation.record.IN_PROGRESS`,
counts), failed (and why), or not started; a point that is the
same run as another case's (:func:`pysed.sweeps.point_identity`) says where that run stands.
"""
from __future__ import annotations

import json
import math
import os
from typing import Optional

#: The states of a point, in the order a case's summary lists them.
STATES = ("finished", "in progress", "failed", "not started")


def _read(path: str) -> Optional[dict]:
    """A run file's status, scene, wall and CPU time, checkpoint and end times (None if unreadable:
    missing, or torn while a run writes it)."""
    import h5py
    from ..runfile import checkpoint_group
    try:
        with h5py.File(path, "r", locking=False) as h5:
            a = h5.attrs
            times = h5["timeseries/time"][()] if "timeseries/time" in h5 else []
            peaks = h5["timeseries/peak_overlap"][()] if "timeseries/peak_overlap" in h5 else []
            peaks = [float(p) for p in peaks if math.isfinite(float(p))]
            return {"status": str(a.get("status")), "scene": a.get("scene"),
                    "peak_overlap": max(peaks) if peaks else math.nan,
                    "soft_contact_warning": bool(a.get("soft_contact_warning")),
                    "copied_from": str(a["copied_from"]) if "copied_from" in a else None,
                    "wall_seconds": float(a.get("wall_seconds", math.nan)),
                    "cpu_seconds": float(a.get("cpu_seconds", math.nan)),
                    "checkpoint_time": (float(h5[checkpoint_group(h5)].attrs["time"]) if checkpoint_group(h5)
                                        else math.nan),
                    "time": float(times[-1]) if len(times) else math.nan}
    except (OSError, KeyError, RuntimeError, ValueError):
        return None


def _point_state(name: str, identity: Optional[str], run: dict, runs: str, record: Optional[str]) -> dict:
    from ..sweeps import identity_scene, same_scene
    scene_json = identity_scene(identity) if identity else None
    state = {"name": name, "state": "not started", "time": math.nan, "wall_seconds": math.nan,
             "cpu_seconds": math.nan, "recorded": False, "detail": ""}
    here = _read(os.path.join(runs, name + ".h5")) if os.path.exists(os.path.join(runs, name + ".h5")) else None
    kept = None
    if record and os.path.exists(os.path.join(record, name + ".h5")):
        kept = _read(os.path.join(record, name + ".h5"))
    if kept is not None and scene_json and same_scene(kept["scene"], scene_json) and kept["status"] == "finished":
        state["recorded"] = True
    if here is not None and scene_json and not same_scene(here["scene"], scene_json):
        state["detail"] = "its run file is for another scene (it runs again)"
        here = None
    source = here if here is not None else (kept if state["recorded"] else None)
    if record and not state["recorded"] and (here is None or not math.isfinite(here["checkpoint_time"])):
        from .record import IN_PROGRESS
        path = os.path.join(os.path.dirname(record), IN_PROGRESS, name + ".h5")
        carried = _read(path) if os.path.exists(path) else None
        if carried is not None and scene_json and same_scene(carried["scene"], scene_json):
            source, state["carried"] = carried, True
    if source is not None:
        state.update(wall_seconds=source["wall_seconds"], cpu_seconds=source["cpu_seconds"])
        if source["status"] == "finished":
            state.update(state="finished", time=source["time"])
        elif math.isfinite(source["checkpoint_time"]):
            limit = run.get("max_time") if run.get("until", "converged") == "converged" else run.get("until")
            pace = source["wall_seconds"] / source["checkpoint_time"] if source["checkpoint_time"] > 0 else math.nan
            state.update(state="in progress", time=source["checkpoint_time"],
                         detail="t: its last checkpoint" + (f"; runs to t = {float(limit):g} at most" if limit is not None else "")
                         + (f"; {pace:.3g} s wall per sqrt(d/g) so far" if math.isfinite(pace) else "")
                         + (f"; largest overlap so far {source['peak_overlap']:.3g} d"
                            if math.isfinite(source["peak_overlap"]) else ""))
        else:
            state["detail"] = "started, no checkpoint yet"
    if state.get("carried") and state["state"] == "in progress":
        state["detail"] += "; carried in the record (in-progress/): the next run resumes from it"
    if source is not None and source.get("copied_from"):
        state["detail"] = f"a copy of {source['copied_from']}"
    if source is not None and source.get("soft_contact_warning"):
        state["detail"] += ("; " if state["detail"] else "") + "built with a SoftContactWarning (see pysed info)"
    if state["state"] != "finished":
        error = os.path.join(runs, name + ".error.json")
        if os.path.exists(error):
            try:
                with open(error) as f:
                    state.update(state="failed", detail=json.load(f).get("error") or "")
            except (OSError, ValueError):
                pass
    return state


def suite_status(suite: str, mode: str = "full", output: str = "report", records: Optional[str] = None,
                 cases: Optional[list] = None) -> list[dict]:
    """Per case (all of the suite's, or ``cases``): its points' states (:data:`STATES`; with the
    time reached, wall and CPU seconds, whether recorded, and a detail: the checkpoint, the error,
    the twin in another case) and the case's totals. Reads files only; runs nothing."""
    from .. import sweeps
    from . import load_cases
    from .record import folder as record_folder
    every = [c for c in load_cases(suite) if mode in c.spec]
    table = []
    for case in every:
        spec = sweeps._check_spec(case.sweep_spec(mode))
        runs = os.path.join(output, "runs", f"{case.name}-{mode}", "points")
        record = os.path.join(record_folder(records, mode, case.name), "points") if records else None
        points = []
        start_from = spec.get("start_from") or {}
        for params in sweeps.expand(spec):
            name = sweeps.point_name(params)
            identity = sweeps.point_identity(sweeps.point_spec(spec["scene"], params), spec["run"])
            state = _point_state(name, identity, spec["run"], runs, record)
            if name in start_from:  # a run from another point's state: its own, never another case's twin
                identity = None
                if state["state"] == "not started":
                    state["detail"] = f"starts from the final state of {start_from[name]}"
            points.append((identity, state))
        table.append({"case": case.name, "points": points})
    # a point not finished that is the same run as another case's says where that one stands
    rank = {"finished": 0, "in progress": 1, "failed": 2, "not started": 3}
    where: dict = {}
    for entry in table:
        for identity, p in entry["points"]:
            if identity is not None:
                where.setdefault(identity, []).append((entry["case"], p))
    for twins in where.values():  # the furthest along first, then the first case in the suite
        twins.sort(key=lambda t: rank[t[1]["state"]])
    out = []
    wanted = set(cases) if cases else None
    for entry in table:
        if wanted is not None and entry["case"] not in wanted:
            continue
        points = []
        for identity, p in entry["points"]:
            other = next((t for t in where.get(identity, []) if t[0] != entry["case"]), None)
            if p["state"] != "finished" and other is not None:
                there = other[1]["state"] + (f", t = {other[1]['time']:.6g}" if other[1]["state"] == "in progress" else "")
                twin = (f"the same run as {other[0]}/{other[1]['name']}: {there} there"
                        + ("; copied when this case runs" if other[1]["state"] == "finished" else ""))
                p["detail"] = f"{p['detail']}; {twin}" if p["detail"] else twin
            points.append(p)
        counts = {s: sum(p["state"] == s for p in points) for s in STATES}
        wall = sum(p["wall_seconds"] for p in points if math.isfinite(p["wall_seconds"]))
        cpu = sum(p["cpu_seconds"] for p in points if math.isfinite(p["cpu_seconds"]))
        out.append({"case": entry["case"], "mode": mode, "points": points, "counts": counts,
                    "recorded": sum(p["recorded"] for p in points), "wall_seconds": wall, "cpu_seconds": cpu})
    return out


def format_status(table: list[dict]) -> str:
    """The status as text: a line per case, then a line per point."""
    lines = []
    for c in table:
        n = len(c["points"])
        counts = ", ".join(f"{v} {k}" for k, v in c["counts"].items() if v and k != "finished")
        lines.append(f"{c['case']} ({c['mode']}): {c['counts']['finished']} of {n} points finished "
                     f"({c['recorded']} recorded)" + (f", {counts}" if counts else "")
                     + f"; {c['wall_seconds']:.0f} s wall, {c['cpu_seconds']:.0f} s CPU so far")
        for p in c["points"]:
            t = f"t = {p['time']:.4g}" if math.isfinite(p["time"]) else ""
            wall = f"{p['wall_seconds']:.0f} s" if math.isfinite(p["wall_seconds"]) else ""
            extra = "; ".join(x for x in ("recorded" if p["recorded"] else "", p["detail"]) if x)
            lines.append(f"  {p['state']:<12} {t:<11} {wall:>8}  {p['name']}" + (f"  ({extra})" if extra else ""))
    return "\n".join(lines)


__all__ = ["STATES", "format_status", "suite_status"]
