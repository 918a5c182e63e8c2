"""The validation suite: cases (``validation/cases/*.toml``), data sets with provenance
(``validation/data/*.csv``, format in :mod:`pysed.validation.data`), and the report.

A case file::

    title = "Saturated flux, water-like (s = 2, R = 10)"
    reference = "Duran et al. 2014, Fig. 2a: Q ~ Theta^1.5, Theta_d ~ 0.12"
    analysis = "flux-curve"            # pysed.validation.analyses.names()
    [analysis_options]                 # passed to the analysis (exponent, laws, ...)
    exponent = 1.5
    [quick]                            # a sweep (pysed.sweep): scene, grid / points, run
    [full]
    [[checks]]                         # each: a measured quantity against a stated tolerance
    name = "dynamical threshold Theta_d"
    quantity = "threshold"             # a key of what the analysis measures
    expected = 0.12
    tolerance = 0.04                   # |measured - expected| <= tolerance; or range = [lo, hi]
    modes = ["full"]                   # default: both

``pysed validate --quick | --full -o report/`` runs every case through :func:`pysed.sweep` into
``report/runs/<case>-<mode>/`` (cached: a point already finished for the same scene is not rerun,
an interrupted one resumes; a point that is the same run as another case's, the same scene and
run options, runs once and is copied), then writes ``report/index.html``, its figures and
``report/checks.json`` (name, measured, expected, tolerance, passed per check).
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import time as _time
from dataclasses import dataclass, field
from typing import Any, Optional

from .. import _core
from . import analyses, data

MODES = ("quick", "full")


@dataclass
class Case:
    name: str
    path: str
    spec: dict
    title: str = ""
    reference: str = ""
    analysis_name: str = "flux-curve"
    analysis: dict = field(default_factory=dict)
    checks: list = field(default_factory=list)

    def sweep_spec(self, mode: str) -> dict:
        if mode not in self.spec:
            raise _core.ParameterError(f"case {self.name}: no [{mode}] table in {self.path}")
        return self.spec[mode]

    def base_scene(self, mode: str = "quick"):
        """The case's base scene with its first point's (or grid node's) parameters, so that fields
        that are only set per point (shields, or an open channel's slope and depth) have a value."""
        from .. import scenes
        from ..sweeps import expand, point_spec
        spec = self.sweep_spec(mode if mode in self.spec else "full")
        first = expand(spec)[0]
        scene = point_spec(spec.get("scene", {}), first)
        if scene.get("preset") != "open-channel":
            scene.setdefault("shields", 0.1)
        return scenes.from_spec(scene)

    def scene_value(self, section: str, key: str, mode: str = "quick"):
        """A field of the case's base scene (the preset's value when the case does not set it)."""
        return getattr(getattr(self.base_scene(mode), section), key)


def load_case(path: str) -> Case:
    from ..sweeps import load_spec
    spec = load_spec(path)
    name = os.path.splitext(os.path.basename(path))[0]
    known = {"title", "reference", "analysis", "analysis_options", "quick", "full", "checks", "notes"}
    unknown = set(spec) - known
    if unknown:
        raise _core.ParameterError(f"{path}: unknown key(s) {', '.join(sorted(unknown))}; valid: {', '.join(sorted(known))}")
    analysis = spec.get("analysis", "flux-curve")
    if analysis not in analyses.ANALYSES:
        raise _core.ParameterError(f"{path}: analysis = {analysis!r} is unknown; valid: {', '.join(analyses.names())}")
    options = spec.get("analysis_options", {})
    if not isinstance(options, dict):
        raise _core.ParameterError(f"{path}: analysis_options must be a table, got {options!r}")
    options = analyses.check_options(analysis, options, f"{path}: [analysis_options]")
    checks = list(spec.get("checks", []))
    for c in checks:
        _check_check(path, c)
    return Case(name=name, path=path, spec=spec, title=spec.get("title", name), reference=spec.get("reference", ""),
                analysis_name=analysis, analysis=options, checks=checks)


#: The keys a ``[[checks]]`` entry may have.
CHECK_KEYS = ("name", "quantity", "expected", "tolerance", "range", "source", "modes", "known_deviation")


def _check_check(path: str, c: Any) -> None:
    """Raises ParameterError naming the check, the key and its value when a ``[[checks]]`` entry is malformed."""
    if not isinstance(c, dict):
        raise _core.ParameterError(f"{path}: a [[checks]] entry must be a table, got {c!r}")
    label = f"{path}: check {c.get('name', '(unnamed)')!r}"
    missing = [k for k in ("name", "quantity") if k not in c]
    if missing or not (("expected" in c and "tolerance" in c) or "range" in c):
        raise _core.ParameterError(f"{label} needs name, quantity and expected + tolerance or range = [lo, hi]")
    unknown = sorted(set(c) - set(CHECK_KEYS))
    if unknown:
        raise _core.ParameterError(f"{label}: unknown key(s) {', '.join(unknown)}; valid: {', '.join(CHECK_KEYS)}")
    for key in ("name", "quantity", "source", "known_deviation"):
        if key in c and not isinstance(c[key], str):
            raise _core.ParameterError(f"{label}: {key} = {c[key]!r}: expected a string")
    number = analyses.is_number
    if "range" in c:
        r = c["range"]
        if not (isinstance(r, list) and len(r) == 2 and all(number(v) for v in r) and r[0] <= r[1]):
            raise _core.ParameterError(f"{label}: range = {r!r}: expected [lo, hi], two numbers with lo <= hi")
        if "expected" in c or "tolerance" in c:
            raise _core.ParameterError(f"{label}: give either range or expected + tolerance, not both")
    else:
        if not number(c["expected"]):
            raise _core.ParameterError(f"{label}: expected = {c['expected']!r}: expected a finite number")
        if not number(c["tolerance"]) or c["tolerance"] < 0:
            raise _core.ParameterError(f"{label}: tolerance = {c['tolerance']!r}: expected a number >= 0")
    modes = c.get("modes", list(MODES))
    if not (isinstance(modes, list) and modes and all(m in MODES for m in modes)):
        raise _core.ParameterError(f"{label}: modes = {modes!r}: expected a non-empty list of {', '.join(MODES)}")


def load_cases(suite: str, names: Optional[list] = None) -> list[Case]:
    folder = os.path.join(suite, "cases")
    if not os.path.isdir(folder):
        raise _core.ParameterError(f"validation suite {suite!r}: no cases/ folder (give --suite PATH)")
    cases = [load_case(os.path.join(folder, f)) for f in sorted(os.listdir(folder)) if f.endswith(".toml")]
    if names:
        valid = [c.name for c in cases]
        bad = [n for n in names if n not in valid]
        if bad:
            raise _core.ParameterError(f"case(s) {', '.join(bad)} unknown; valid: {', '.join(valid)}")
        cases = [c for c in cases if c.name in names]
    return cases


def evaluate(check: dict, measured: dict, mode: str) -> Optional[dict]:
    """One check's record (None when it does not apply to this mode)."""
    if mode not in check.get("modes", MODES):
        return None
    value = measured.get(check["quantity"], math.nan)
    value = float(value) if value is not None else math.nan
    if "range" in check:
        lo, hi = (float(v) for v in check["range"])
        expected, tolerance = 0.5 * (lo + hi), 0.5 * (hi - lo)
        passed = math.isfinite(value) and lo <= value <= hi
        expected_text = f"in [{lo:g}, {hi:g}]"
    else:
        expected, tolerance = float(check["expected"]), float(check["tolerance"])
        passed = math.isfinite(value) and abs(value - expected) <= tolerance
        expected_text = f"{expected:g} +- {tolerance:g}"
    rec = {"name": check["name"], "quantity": check["quantity"], "measured": value if math.isfinite(value) else None,
           "expected": expected, "tolerance": tolerance, "expected_text": expected_text, "passed": bool(passed),
           "source": check.get("source", "")}
    if check.get("known_deviation"):
        rec["known_deviation"] = check["known_deviation"]
    return rec


def _results(ds, folder):
    from ..runfile import Result
    out = {}
    for name, status in zip(ds["file"].values.ravel(), ds["status"].values.ravel()):
        if str(status) == "finished":
            out[str(name)] = Result(os.path.join(folder, str(name)))
    return out


def _leave_out_eroded(ds):
    """The sweep's Dataset with the points whose bed was eroded down to the fixed bottom masked (their
    flux is supply-limited), and those points as (file, time) pairs for the report."""
    import numpy as np
    if "bed_eroded_at" not in ds:
        return ds, []
    at = ds["bed_eroded_at"]
    mask = np.isfinite(at.values)
    if not mask.any():
        return ds, []
    eroded = [(str(f), float(t)) for f, t in zip(ds["file"].values.ravel(), at.values.ravel()) if np.isfinite(t)]
    ds = ds.copy()
    for name in list(ds.data_vars):
        if ds[name].dtype.kind == "f" and name != "bed_eroded_at":
            ds[name] = ds[name].where(~np.isfinite(at))
    return ds, eroded


def _at_rest(ds):
    """The points whose bed came to rest (transport ceased: Q = 0, kept in the fits' data but not in
    the threshold fits, which use Q > 0) as (file, time) pairs for the report."""
    import numpy as np
    if "transport_ceased_at" not in ds:
        return []
    at = ds["transport_ceased_at"].values.ravel()
    return [(str(f), float(t)) for f, t in zip(ds["file"].values.ravel(), at) if np.isfinite(t)]


def _same_spec(stored, spec) -> bool:
    """Whether a cached sweep (its Dataset's ``spec`` attribute, JSON) was run for ``spec``, the
    case's current sweep (thread counts and checkpoint intervals aside: results do not depend on
    them, pysed.sweeps.RESULT_NEUTRAL_RUN_KEYS)."""
    import json

    from ..sweeps import RESULT_NEUTRAL_RUN_KEYS, _check_spec
    if not stored:
        return False
    try:
        a, b = json.loads(stored), json.loads(json.dumps(_check_spec(spec), default=str))
    except Exception:  # noqa: BLE001 - unreadable: not the same
        return False
    for d in (a, b):
        for key in RESULT_NEUTRAL_RUN_KEYS:
            (d.get("run") or {}).pop(key, None)
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


#: A point whose flux's two halves (of its steady part) differ by more than this many standard
#: errors was still drifting when it ended (pysed.statistics.drift_score).
DRIFT_LIMIT = 2.0


def _drifting(ds):
    """The points whose flux was still drifting at the end of their run (its steady part's two
    halves apart by more than DRIFT_LIMIT standard errors) as (file, drift, end time) for the report."""
    import numpy as np
    if "q_sat_drift" not in ds:
        return []
    drift, end = ds["q_sat_drift"].values.ravel(), ds["time"].values.ravel()
    return [(str(f), float(d), float(t)) for f, d, t in zip(ds["file"].values.ravel(), drift, end)
            if np.isfinite(d) and abs(d) > DRIFT_LIMIT]


def _soft_contact_points(results: dict) -> list[tuple[str, str]]:
    """The finished points whose scene drew a SoftContactWarning when built (the run file's or its
    digest's attribute ``soft_contact_warning``), as (file, message) pairs for the report."""
    return [(name, str(r.attrs["soft_contact_warning"])) for name, r in results.items()
            if r.attrs.get("soft_contact_warning")]


def _cost(results: dict) -> dict:
    import h5py
    wall = cpu = 0.0
    copied = 0
    for r in results.values():
        wall += float(r.attrs.get("wall_seconds", 0.0))
        with h5py.File(r.path, "r", locking=False) as h5:
            cpu += float(h5.attrs.get("cpu_seconds", math.nan))
            copied += "copied_from" in h5.attrs
    return {"wall_seconds": wall, "cpu_seconds": cpu, "points": len(results), "copied_points": copied}


def _finished_elsewhere(suite: str, mode: str, output: str, records: Optional[str]) -> dict:
    """Every case's finished points in this mode, from its runs folder or its record, as
    {point identity: the point's record} (pysed.sweeps.finished_points): what another case need not rerun."""
    from .. import sweeps
    from .record import folder as record_folder
    found: dict = {}
    for case in load_cases(suite):
        if mode not in case.spec:
            continue
        spec = case.sweep_spec(mode)
        places = [os.path.join(output, "runs", f"{case.name}-{mode}", "points")]
        if records:
            places.append(os.path.join(record_folder(records, mode, case.name), "points"))
        for place in places:
            for key, point in sweeps.finished_points(spec, place).items():
                found.setdefault(key, point)
    return found


#: What a partly run case's points not finished yet say in its report (``pysed validate --status``
#: says which are in progress and where).
NOT_FINISHED_YET = "not finished yet (in progress or not started: pysed validate --status)"


def _partial(case, mode: str, runs: str, records: Optional[str]):
    """A case not finished (no gathered sweep, or one for another specification of the case): its
    points finished for their current scene, from its runs folder or else its record, gathered as
    its sweep with the others :data:`NOT_FINISHED_YET`; as (dataset, {file: Result}, finished,
    total), or None when none has finished."""
    from .. import sweeps
    from ..runfile import Result
    from .record import folder as record_folder
    spec = sweeps._check_spec(case.sweep_spec(mode))
    places = [os.path.join(runs, "points")]
    if records:
        places.append(os.path.join(record_folder(records, mode, case.name), "points"))
    points = sweeps.expand(spec)
    names = [sweeps.point_name(p) for p in points]
    starts = sweeps.start_scenes(spec)
    recs: dict = {}
    results: dict = {}
    for name, params in zip(names, points):
        scene = sweeps.point_spec(spec["scene"], params)
        for place in places:
            if not os.path.exists(os.path.join(place, name + ".h5")):
                continue
            rec = sweeps._skip_if_finished(name, scene, spec["run"], place, starts.get(name))
            if rec is not None:
                recs[name] = rec
                results[os.path.join("points", name + ".h5")] = Result(rec["file"])
                break
    if not recs:
        return None
    finished = len(recs)
    for name in names:
        recs.setdefault(name, {"name": name, "status": "not finished", "error": NOT_FINISHED_YET})
    return sweeps.gather(spec, names, points, recs), results, finished, len(names)


def run_suite(suite: str, mode: str = "quick", output: str = "report", *, cases: Optional[list] = None,
              scheduler: Any = None, workers: Optional[int] = None, progress: bool = True, render_only: bool = False,
              records: Optional[str] = None):
    """Runs (or reuses) every case, evaluates the checks, writes the report; returns the checks.

    ``records``: a folder of the cases' records (:mod:`pysed.validation.record`; the CLI's default
    for ``--full`` is the suite's ``results/``): a case's recorded points are copied into its runs
    folder before it runs (the sweep skips them; render-only renders a case without runs from its
    record), and every case rendered or interrupted digests its finished points into it."""
    from ..sweeps import _Connection, _SweepJob, interrupt_all, open_sweep
    from . import record as _record
    if mode not in MODES:
        raise _core.ParameterError(f"mode = {mode!r} is invalid; valid: {', '.join(MODES)}")
    suite = os.path.abspath(suite)
    all_cases = load_cases(suite, cases)
    datasets = data.discover(os.path.join(suite, "data"))
    valid_cases = {c.name for c in load_cases(suite)}
    for d in datasets:
        if not d.cases or any(c not in valid_cases for c in d.cases):
            raise data.DataFormatError(f"{d.path}: case = {d.case!r} is not a case of the suite; valid: "
                                       f"{', '.join(sorted(valid_cases))}")
        if d.panel not in analyses.PANELS:
            raise data.DataFormatError(f"{d.path}: panel = {d.panel!r} is unknown; valid: {', '.join(analyses.PANELS)}")
    os.makedirs(output, exist_ok=True)
    conn = None if render_only else _Connection(scheduler, workers)
    sections = []
    checks = []
    selected = {c.name for c in all_cases}
    # The report shows every case of the suite: the ones asked for are run (or re-rendered), the
    # others are re-rendered from their cached runs, and a case never run is listed as such (a full
    # suite run case by case over several sessions shows all it has so far).
    # The cases asked for send all their points to the cluster at once, each case at a lower
    # priority than the one before (in the order of ``cases`` when given, else the suite's): the
    # points run case by case, and when a case's last points run
    # the idle workers already start the next case's.
    t0 = _time.perf_counter()
    jobs: dict = {}
    try:
        if not render_only:
            for case in all_cases:  # the recorded points: the sweep skips them
                _record.seed(records, mode, case.name, os.path.join(output, "runs", f"{case.name}-{mode}"))
            # in the order asked for (``cases``), else the suite's
            order = list(cases) if cases else [c.name for c in all_cases]
            for case in sorted(all_cases, key=lambda c: order.index(c.name)):
                jobs[case.name] = _SweepJob(case.sweep_spec(mode), output=os.path.join(
                    output, "runs", f"{case.name}-{mode}"), progress=progress)
            # A point that is the same run as another case's (the same scene and run options) runs
            # once: finished in another case's runs or record, it is copied; sent by two cases now,
            # the later one waits for the earlier one's and copies it.
            finished = _finished_elsewhere(suite, mode, output, records)
            twins: dict = {}
            for k, job in enumerate(jobs.values()):
                job.adopt(finished)
                job.submit(conn.client, priority=-k, twins=twins)
        # rendered (and recorded) in the order the cases run, each as soon as its points are done:
        # a case finished early is in its record even if a later one is interrupted
        suite_order = [c.name for c in load_cases(suite)]
        render_order = [c.name for c in sorted(all_cases, key=lambda c: order.index(c.name))] if jobs else []
        render_order += [n for n in suite_order if n not in render_order]
        by_name = {c.name: c for c in load_cases(suite)}
        for case in (by_name[n] for n in render_order):
            runs = os.path.join(output, "runs", f"{case.name}-{mode}")
            if (render_only or case.name not in selected) and not os.path.exists(os.path.join(runs, "sweep.nc")):
                _record.seed(records, mode, case.name, runs, with_sweep=True)
            cached = os.path.exists(os.path.join(runs, "sweep.nc"))
            partial = None  # (finished, total) for a case not finished: analysed from what it has
            gathered_here = False  # every point found finished, the sweep gathered here (and recorded)
            if render_only or case.name not in selected:
                ds = open_sweep(runs) if cached else None
                if ds is None or not _same_spec(ds.attrs.get("spec"), case.sweep_spec(mode)):
                    found = _partial(case, mode, runs, records)
                    if found is None:
                        have = _record.recorded_points(records, mode, case.name)
                        sections.append({"case": case, "pending": (
                            "its cached runs are for another specification of the case: run it again" if cached else
                            "not run yet" + (f" (its record holds {have} finished point(s) of another scene)"
                                             if have else ""))})
                        continue
                    ds, all_results, *partial = found
                    if partial[0] == partial[1]:  # every point finished (a run stopped before gathering): complete
                        partial = None
                        ds.to_netcdf(os.path.join(runs, "sweep.nc"), engine="h5netcdf")
                        gathered_here = True
            else:
                ds = jobs[case.name].finish()
            elapsed = _time.perf_counter() - t0  # since the call began: the cases run side by side
            if partial is None:
                all_results = _results(ds, runs)
            ds, eroded = _leave_out_eroded(ds)
            results = {k: r for k, r in all_results.items() if k not in dict(eroded)}
            figdir = os.path.join(output, "figures", case.name)
            os.makedirs(figdir, exist_ok=True)
            mine = [d for d in datasets if case.name in d.cases]
            try:
                measured, figures = analyses.ANALYSES[case.analysis_name](case, ds, results, mine, figdir)
                error = None
            except Exception as err:  # noqa: BLE001 - an analysis that fails is reported, not hidden
                import traceback
                measured, figures, error = {}, [], f"{type(err).__name__}: {err}\n{traceback.format_exc()}"
            case_checks = [r for r in (evaluate(c, measured, mode) for c in case.checks) if r is not None]
            for r in case_checks:
                r["case"] = case.name
                if partial is not None:  # from some of the case's points only: not a verdict yet
                    r["provisional"] = True
            checks += case_checks
            not_finished = [(str(n), str(e)) for n, st, e in zip(ds["file"].values.ravel(), ds["status"].values.ravel(),
                                                                  ds["error"].values.ravel()) if str(st) != "finished"]
            failed_points = [p for p in not_finished if p[1] != NOT_FINISHED_YET]
            sections.append({"case": case, "ds": ds, "measured": measured, "figures": figures, "checks": case_checks,
                             "cost": {**_cost(all_results), "elapsed_this_call": elapsed}, "datasets": mine,
                             "error": error, "failed_points": failed_points, "eroded_points": eroded,
                             "rest_points": _at_rest(ds), "drifting_points": _drifting(ds), "results": all_results,
                             "from_record": sum(1 for r in all_results.values() if r.attrs.get("digest")),
                             "soft_contact_points": _soft_contact_points(all_results),
                             "partial": partial,
                             "unfinished_points": [n for n, e in not_finished if e == NOT_FINISHED_YET]})
            if records and (error is None or partial is not None):
                if (render_only or case.name not in selected) and not gathered_here:  # nothing ran: the record stands
                    _record.keep(records, mode, case.name, runs)
                else:
                    _record.write(records, case, mode, sections[-1], runs)
    except KeyboardInterrupt:
        interrupt_all(list(jobs.values()))
        if records:  # what finished is kept
            for name in jobs:
                _record.keep(records, mode, name, os.path.join(output, "runs", f"{name}-{mode}"))
        raise
    finally:
        for job in jobs.values():
            job.close()
        if conn is not None:
            conn.close()
    from .report import write_report
    position = {c.name: k for k, c in enumerate(load_cases(suite))}  # the report in the suite's order
    sections.sort(key=lambda sec: position[sec["case"].name])
    checks.sort(key=lambda c: position[c["case"]])
    write_report(output, mode, sections, checks, datasets)
    return checks


def keep_records(suite: str, mode: str = "full", output: str = "report", records: Optional[str] = None,
                 cases: Optional[list] = None) -> dict:
    """Brings the cases' records up to date with their runs folders without running or rendering
    anything (``pysed validate --keep``): digests the finished points and carries the unfinished
    points' checkpoints (:func:`pysed.validation.record.keep`). Safe while the runs go on: run it,
    then commit the records, before a session (and its machine) ends. Returns {case: (digested,
    carried)} for the cases with a runs folder."""
    from . import record as _record
    if mode not in MODES:
        raise _core.ParameterError(f"mode = {mode!r} is invalid; valid: {', '.join(MODES)}")
    if not records:
        raise _core.ParameterError("records: keeping the records needs a records folder (--records)")
    done = {}
    for case in load_cases(os.path.abspath(suite), cases):
        runs = os.path.join(output, "runs", f"{case.name}-{mode}")
        if os.path.isdir(os.path.join(runs, "points")):
            done[case.name] = _record.keep(records, mode, case.name, runs)
    return done


__all__ = ["Case", "MODES", "evaluate", "keep_records", "load_case", "load_cases", "run_suite"]
