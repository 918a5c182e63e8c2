"""The validation suite: the quick run (inside make test), its report in a real browser (headless
Chromium), the data format, and a digitised data set dropped in without code changes."""
import json
import os
import re
import shutil
import subprocess
import sys

import pytest
from conftest import interruptible, one_finished_one_in_flight

import pysed
from pysed.validation import data, evaluate, load_cases

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """`pysed validate --quick` once for the session (it runs every case's small scenes)."""
    out = tmp_path_factory.mktemp("validation") / "report"
    exe = os.path.join(os.path.dirname(sys.executable), "pysed")
    done = subprocess.run([exe, "validate", "--quick", "-o", str(out), "--suite", os.path.join(ROOT, "validation"),
                           "-q"], capture_output=True, text=True, timeout=1200, cwd=str(out.parent))
    return out, done


def test_quick_validation_passes_its_checks(quick_report):
    out, done = quick_report
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    checks = json.loads((out / "checks.json").read_text())
    assert len(checks) >= 15
    for c in checks:
        assert set(c) >= {"name", "measured", "expected", "tolerance", "passed"}
        assert c["passed"] or c.get("known_deviation"), c
    # the physics the quick suite must get right, by name
    by = {(c["case"], c["quantity"]): c for c in checks}
    assert by[("water-flux", "threshold")]["passed"]
    assert by[("water-flux", "mixing_length_slope")]["passed"]
    assert by[("viscous", "ratio_to_charru-2004")]["passed"]
    # the flume runs simulated as run: each point found its run, the open channel's stresses are right
    for quantity in ("matched_fraction", "surface_stress", "stress_line_error"):
        assert by[("mpm-flume-as-run", quantity)]["passed"], by[("mpm-flume-as-run", quantity)]
    assert by[("mpm-flume-as-run", "velocity_ratio")]["measured"] > 0


def test_the_report_renders_in_a_real_browser(quick_report):
    if CHROMIUM is None:
        pytest.fail("chromium is not installed (make test installs Debian's chromium package)")
    out, _ = quick_report
    index = out / "index.html"
    dom = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=10000",
                          "--dump-dom", index.as_uri()], capture_output=True, text=True, timeout=120).stdout
    total = re.search(r'data-images-total="(\d+)"', dom)
    loaded = re.search(r'data-images-loaded="(\d+)"', dom)
    assert total and loaded, dom[:2000]
    html = index.read_text()
    assert int(total.group(1)) == html.count("<img ") >= 10
    assert loaded.group(1) == total.group(1), "some figures did not load"
    assert 'id="checks"' in dom and "<th>measured</th>" in dom
    assert pysed.__version__ in dom and "git commit" in dom and "cost" in dom
    assert "Creyssels" in dom and "Meyer-Peter" in dom and "second-hand" in dom
    # each case's scene table says how close its points came to the overlap stop
    assert html.count("class='peak-overlap'") >= 5
    # air-flux's quick points (paper-air at Shields 0.06 and 0.1 on the preset's contacts) are built
    # with a SoftContactWarning (10 u*: 0.32 and 0.39 d against the 0.25 stop), and the report says so
    assert "class='note soft-contact'" in html and "may be too soft for a long run" in html
    assert re.search(r"class='peak-overlap'>of any step, per point \(Simulation.peak_overlap\): 0\.\d+ d \(", html)


def test_the_report_gives_each_finished_point_s_largest_overlap():
    import xarray as xr

    from pysed.validation.report import _peak_overlaps
    ds = xr.Dataset({"peak_overlap": ("point", [0.12, float("nan"), 0.2]),
                     "status": ("point", ["finished", "finished", "interrupted"]),
                     "file": ("point", ["points/shields-0.1.h5", "points/old.h5", "points/shields-0.3.h5"])})
    assert _peak_overlaps(ds) == [("shields-0.1", 0.12)]  # no record, or not finished: left out
    assert _peak_overlaps(ds.drop_vars("peak_overlap")) == []


def test_re_rendering_reuses_the_cached_runs_and_picks_up_a_new_data_set(quick_report, tmp_path, repo_root):
    out, _ = quick_report
    suite = tmp_path / "suite"
    shutil.copytree(os.path.join(repo_root, "validation"), suite)
    (suite / "data" / "charru-2004-flux.csv").write_text(
        "# pysed-data: 1\n# title: a test data set\n# source: made up for this test, not data\n# figure: none\n"
        "# digitised: no\n# uncertainty: none\n# status: test\n# case: viscous\n# panel: flux\n# x: Theta\n# y: Q\n"
        "# label: TEST-DATASET-LABEL\nTheta,Q\n0.2,0.001\n0.3,0.002\n")
    report = tmp_path / "report"
    shutil.copytree(out / "runs", report / "runs")
    mtimes = {p: p.stat().st_mtime_ns for p in (report / "runs").rglob("*.h5")}
    checks = pysed.validation.run_suite(str(suite), "quick", str(report), render_only=True, progress=False)
    assert {p: p.stat().st_mtime_ns for p in (report / "runs").rglob("*.h5")} == mtimes  # nothing rerun
    assert "TEST-DATASET-LABEL" in (report / "index.html").read_text()
    ratio = [c for c in checks if c["case"] == "viscous" and c["quantity"] == "ratio_to_charru-2004"]
    assert ratio and ratio[0]["passed"]


def test_data_sets_carry_their_provenance(repo_root):
    sets = data.discover(os.path.join(repo_root, "validation", "data"))
    names = {os.path.basename(d.path) for d in sets}
    assert {"meyer-peter-mueller-1948.csv", "creyssels-2009-aeolian-flux.csv"} <= names
    cases = {c.name for c in load_cases(os.path.join(repo_root, "validation"))}
    for d in sets:
        for key in data.REQUIRED:
            assert d.meta.get(key), (d.path, key)
        assert set(d.cases) <= set(cases) and len(d.x) == len(d.y) > 0
    mpm = next(d for d in sets if "meyer" in d.path)
    assert mpm.cases == ["mpm-flume", "mpm-flume-as-run"]  # one data set, two cases
    assert len(mpm.x) == 96  # the s = 2.68 runs (select), not the 8 runs with rho_s = 1250
    creyssels = next(d for d in sets if "creyssels" in d.path)
    assert creyssels.errors("y").shape == (2, 6) and (creyssels.errors("y") >= 0).all()


def test_bad_data_files_are_refused_with_the_reason(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("# pysed-data: 1\n# title: t\nx,y\n1,2\n")
    with pytest.raises(data.DataFormatError, match="missing header key"):
        data.load(str(bad))
    bad.write_text("# pysed-data: 1\n# title: t\n# source: s\n# figure: f\n# digitised: no\n# uncertainty: u\n"
                   "# status: s\n# case: c\n# panel: flux\n# x: theta\n# y: Q\nx,y\n1,2\n")
    with pytest.raises(data.DataFormatError, match="x = 'theta' is not a column"):
        data.load(str(bad))


def test_a_check_states_its_tolerance_and_can_fail():
    check = {"name": "threshold", "quantity": "threshold", "expected": 0.12, "tolerance": 0.04}
    assert evaluate(check, {"threshold": 0.15}, "quick")["passed"]
    assert not evaluate(check, {"threshold": 0.2}, "quick")["passed"]
    assert not evaluate(check, {}, "quick")["passed"]  # not measured: failed, never silently passed
    ranged = {"name": "r", "quantity": "q", "range": [1.0, 2.0], "modes": ["full"]}
    assert evaluate(ranged, {"q": 1.5}, "quick") is None
    assert evaluate(ranged, {"q": 2.5}, "full")["passed"] is False


def test_a_full_run_resumes_where_it_stopped(tmp_path):
    """`pysed validate --full` interrupted (Ctrl-C) and run again on another machine (a new runs
    folder, the suite's record only): finished points are kept, the one in flight continues from
    the checkpoint carried in the record (here a suite whose full run is tiny)."""
    import signal
    import time

    import h5py
    suite = tmp_path / "suite"
    (suite / "cases").mkdir(parents=True)
    (suite / "data").mkdir()
    (suite / "cases" / "tiny.toml").write_text("""
title = "tiny"
analysis = "flux-curve"
[quick]
scene = { preset = "paper-water", size = "small", bed = { thickness = 3.0 }, domain = { length_x = 8.0 } }
grid = { shields = [0.4] }
run = { until = 2.0 }
[full]
scene = { preset = "paper-water", size = "small", bed = { thickness = 3.0 } }
grid = { shields = [0.3, 0.5] }
run = { until = 40.0, sample_interval = 0.5, checkpoint_interval = 2.0 }
[[checks]]
name = "threshold"
quantity = "threshold"
range = [0.0, 1.0]
""")
    exe = os.path.join(os.path.dirname(sys.executable), "pysed")
    out = tmp_path / "report"
    cmd = [exe, "validate", "--full", "-o", str(out), "--suite", str(suite), "--workers", "1", "-q"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **interruptible())
    first = out / "runs" / "tiny-full" / "points" / "shields-0.3.h5"
    second = out / "runs" / "tiny-full" / "points" / "shields-0.5.h5"
    one_finished_one_in_flight(first, second, proc, timeout=180, min_checkpoint_time=4.0)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=60)
    assert proc.returncode != 0
    kept = first.stat().st_mtime_ns
    # interrupted: the finished point is in the suite's record already (results/full/<case>/points/),
    # the one in flight is carried there up to its checkpoint (in-progress/)
    record = suite / "results" / "full" / "tiny"
    assert os.listdir(record / "points") == ["shields-0.3.h5"]
    assert os.listdir(record / "in-progress") == ["shields-0.5.h5"]
    with h5py.File(second, "r") as h5:
        stopped_at = float(h5["checkpoint"].attrs["time"])
    with h5py.File(record / "in-progress" / "shields-0.5.h5", "r") as h5:
        assert float(h5["checkpoint"].attrs["time"]) == stopped_at and h5.attrs["status"] == "interrupted"
    # --keep has nothing new to keep; --status elsewhere (no runs folder) finds the carried point
    kept_now = subprocess.run(cmd[:7] + ["--keep"], capture_output=True, text=True, timeout=120)
    assert kept_now.returncode == 0 and "0 finished point(s) digested, 0 unfinished" in kept_now.stdout, kept_now
    there = tmp_path / "there"
    status = subprocess.run([exe, "validate", "--full", "-o", str(there), "--suite", str(suite), "--status"],
                            capture_output=True, text=True, timeout=120).stdout
    assert re.search(r"in progress\s+t = %.4g\s.*shields-0.5.*carried in the record" % stopped_at, status), status
    # on another machine (a new runs folder: the record is all it has), the run goes on from there
    done = subprocess.run(cmd[:4] + [str(there)] + cmd[5:], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert first.stat().st_mtime_ns == kept
    manifest = {p["name"]: p for p in json.loads((there / "runs" / "tiny-full" / "sweep.json").read_text())["points"]}
    assert manifest["shields-0.3"]["action"] == "skipped"
    assert manifest["shields-0.5"]["action"] == f"resumed at t = {stopped_at:g}"
    checks = json.loads((there / "checks.json").read_text())
    assert checks[0]["passed"] and (there / "index.html").exists()
    # --full records the finished points with the suite (results/full/<case>/); nothing is carried now
    assert sorted(os.listdir(record / "points")) == ["shields-0.3.h5", "shields-0.5.h5"]
    assert os.listdir(record / "in-progress") == []
    assert json.loads((record / "record.json").read_text())["cost"]["points"] == 2


def _small_suite(tmp_path, names, until):
    """A suite of small flux-curve cases (two quick points each, one check that passes)."""
    suite = tmp_path / "suite"
    (suite / "cases").mkdir(parents=True)
    (suite / "data").mkdir()
    for name in names:
        (suite / "cases" / f"{name}.toml").write_text(f"""
title = "case {name}"
analysis = "flux-curve"
[quick]
scene = {{ preset = "paper-water", size = "small", bed = {{ thickness = 3.0 }}, domain = {{ length_x = 8.0 }} }}
grid = {{ shields = [0.4, 0.6] }}
run = {{ until = {until} }}
[[checks]]
name = "{name}: threshold"
quantity = "threshold"
range = [-10.0, 10.0]
""")
    return suite


def test_a_suite_run_case_by_case_reports_every_case_it_has(tmp_path, capsys):
    """`--case` runs only that case, yet the report keeps the others' cached results and lists the
    cases not run yet (a full suite is run case by case over several sessions)."""
    suite = _small_suite(tmp_path, ("alpha", "beta", "gamma"), until=2.0)
    out = tmp_path / "report"
    kw = dict(progress=False, workers=1)
    checks = pysed.validation.run_suite(str(suite), "quick", str(out), cases=["alpha"], **kw)
    assert {c["case"] for c in checks} == {"alpha"}
    html = (out / "index.html").read_text()
    assert "id='pending'" in html and "beta, gamma" in html and "--case beta" in html
    runs = out / "runs" / "alpha-quick"
    mtimes = {p: p.stat().st_mtime_ns for p in runs.rglob("*.h5")}
    checks = pysed.validation.run_suite(str(suite), "quick", str(out), cases=["beta"], **kw)
    assert {c["case"] for c in checks} == {"alpha", "beta"}  # alpha re-rendered from its cached runs ...
    assert {p: p.stat().st_mtime_ns for p in runs.rglob("*.h5")} == mtimes  # ... not rerun
    html = (out / "index.html").read_text()
    assert "case alpha" in html and "case beta" in html and "Not run yet in this mode, or stale (1 of 3 cases" in html
    checks = pysed.validation.run_suite(str(suite), "quick", str(out), render_only=True, **kw)
    assert {c["case"] for c in checks} == {"alpha", "beta"}  # gamma: listed, no crash
    # a case whose cached runs were made for another grid is not shown as if current: with some of
    # its points still valid it is partly run, its figures and checks from those, provisional and
    # not counted (nor in the exit status); with none, it is to be run again
    toml = suite / "cases" / "alpha.toml"
    toml.write_text(toml.read_text().replace("[0.4, 0.6]", "[0.4, 0.7]"))
    checks = pysed.validation.run_suite(str(suite), "quick", str(out), render_only=True, **kw)
    assert {c["case"] for c in checks if not c.get("provisional")} == {"beta"}
    assert [c["case"] for c in checks if c.get("provisional")] == ["alpha"]
    html = (out / "index.html").read_text()
    assert "id='partial'" in html and "alpha (1 of 2 points)" in html and "1 of 1 checks passed</b> (and 1 provisional" in html
    assert "Partly run: 1 of 2 points finished" in html and "Not finished yet: shields-0.7." in html
    assert "provisional: fails so far" in html and "case-alpha" in html  # one point: no threshold fit yet
    assert [c.get("provisional", False) for c in json.loads((out / "checks.json").read_text())] == [True, False]
    from pysed.cli import main
    assert main(["validate", "--quick", "--render-only", "--suite", str(suite), "-o", str(out), "-q"]) == 0  # alpha's fails
    assert "1 of 1 checks passed (1 provisional checks of partly run cases not counted: alpha)" in capsys.readouterr().out
    # every point finished but the sweep not gathered (a run stopped between its last point and
    # gathering): complete, gathered here, its checks counted
    toml.write_text(toml.read_text().replace("[0.4, 0.7]", "[0.4, 0.6]"))
    (runs / "sweep.nc").unlink()
    checks = pysed.validation.run_suite(str(suite), "quick", str(out), render_only=True, **kw)
    assert {c["case"] for c in checks} == {"alpha", "beta"} and not any(c.get("provisional") for c in checks)
    assert (runs / "sweep.nc").exists() and "id='partial'" not in (out / "index.html").read_text()
    toml.write_text(toml.read_text().replace("[0.4, 0.6]", "[0.5, 0.7]"))
    checks = pysed.validation.run_suite(str(suite), "quick", str(out), render_only=True, **kw)
    assert {c["case"] for c in checks} == {"beta"}
    assert "its cached runs are for another specification" in (out / "index.html").read_text()


def test_the_cases_points_share_the_workers_in_case_order(tmp_path):
    """A suite sends every case's points to the cluster at once, each case after the one before: on
    one worker they run case by case; on two, the next case starts while a case's last point runs."""
    import h5py
    suite = tmp_path / "suite"
    (suite / "cases").mkdir(parents=True)
    (suite / "data").mkdir()
    names = ("alpha", "beta", "gamma")
    for seed, name in enumerate(names, 1):  # each its own bed: the same run in two cases would run once
        (suite / "cases" / f"{name}.toml").write_text(f"""
title = "case {name}"
analysis = "flux-curve"
[quick]
scene = {{ preset = "paper-water", size = "small", bed = {{ thickness = 3.0, seed = {seed} }}, domain = {{ length_x = 40.0 }} }}
grid = {{ shields = [0.5] }}
run = {{ until = 40.0 }}
""")

    def spans(out):
        """(start, end) of each case's point run [s]: its file's last write, less its wall time."""
        result = {}
        for name in names:
            path = out / "runs" / f"{name}-quick" / "points" / "shields-0.5.h5"
            if not path.exists():
                continue
            with h5py.File(path, "r") as h5:
                wall = float(h5.attrs["wall_seconds"])
            end = path.stat().st_mtime
            result[name] = (end - wall, end)
        return result

    pysed.validation.run_suite(str(suite), "quick", str(tmp_path / "one"), progress=False, workers=1)
    one = spans(tmp_path / "one")
    assert min(e - s for s, e in one.values()) > 0.5
    assert one["alpha"][1] <= one["beta"][0] + 0.2 and one["beta"][1] <= one["gamma"][0] + 0.2  # in case order
    pysed.validation.run_suite(str(suite), "quick", str(tmp_path / "two"), progress=False, workers=2)
    two = spans(tmp_path / "two")
    assert two["beta"][0] < two["alpha"][1] - 0.3  # beta began while alpha was still running
    assert two["gamma"][0] >= min(two["alpha"][1], two["beta"][1]) - 0.2  # gamma waited for a free worker
    # the cases asked for run in the order asked
    pysed.validation.run_suite(str(suite), "quick", str(tmp_path / "asked"), progress=False, workers=1,
                               cases=["gamma", "alpha"])
    asked = spans(tmp_path / "asked")
    assert set(asked) == {"gamma", "alpha"} and asked["gamma"][1] <= asked["alpha"][0] + 0.2
    # each case is gathered (and recorded) as soon as its points are done, not after the cases
    # before it in the suite; the report keeps the suite's order
    gathered = (tmp_path / "asked" / "runs" / "gamma-quick" / "sweep.nc").stat().st_mtime
    assert gathered < asked["alpha"][1] - 0.1
    page = (tmp_path / "asked" / "index.html").read_text()
    assert page.index("case alpha") < page.index("case gamma")


def test_a_point_two_cases_share_runs_once(tmp_path):
    """A point that is the same run in two cases (the same scene and run options) runs once: sent by
    both, the later case copies the earlier one's file when it has run; run later, or on another
    machine, a case copies it from the other case's runs or record. Its own points still run."""
    import h5py
    import numpy as np
    suite = _small_suite(tmp_path, ("alpha", "beta"), until=2.0)
    beta = suite / "cases" / "beta.toml"
    beta.write_text(beta.read_text().replace("[0.4, 0.6]", "[0.6, 0.8]"))
    out, records = tmp_path / "report", tmp_path / "records"
    kw = dict(progress=False, workers=2, records=str(records))
    checks = pysed.validation.run_suite(str(suite), "quick", str(out), **kw)
    assert {c["case"] for c in checks} == {"alpha", "beta"}
    ran, copy = (out / "runs" / f"{c}-quick" / "points" / "shields-0.6.h5" for c in ("alpha", "beta"))
    with h5py.File(ran, "r") as a, h5py.File(copy, "r") as b:
        assert "copied_from" not in a.attrs and b.attrs["copied_from"] == str(ran)
        assert np.array_equal(a["timeseries/q_sat"][()], b["timeseries/q_sat"][()])
    actions = {p["name"]: p["action"] for p in json.loads((out / "runs" / "beta-quick" / "sweep.json").read_text())["points"]}
    assert actions["shields-0.6"].startswith("copied from") and actions["shields-0.8"] == "run"
    assert (records / "quick" / "beta" / "points" / "shields-0.6.h5").exists()  # in beta's own record too
    page = (out / "index.html").read_text()
    assert page.count("1 of the points are the same runs as another case's") == 1  # beta's, not alpha's
    # elsewhere, with only alpha's record: beta copies the shared point from it, runs its own
    shutil.rmtree(records / "quick" / "beta")
    elsewhere = tmp_path / "elsewhere"
    from pysed.validation.status import format_status, suite_status
    before = {c["case"]: {p["name"]: p for p in c["points"]} for c in suite_status(str(suite), "quick", str(elsewhere), str(records))}
    assert before["alpha"]["shields-0.6"]["state"] == "finished" and before["alpha"]["shields-0.6"]["recorded"]
    assert before["beta"]["shields-0.6"]["state"] == "not started"
    assert before["beta"]["shields-0.6"]["detail"] == "the same run as alpha/shields-0.6: finished there; copied when this case runs"
    pysed.validation.run_suite(str(suite), "quick", str(elsewhere), cases=["beta"], **kw)
    actions = {p["name"]: p["action"] for p in json.loads((elsewhere / "runs" / "beta-quick" / "sweep.json").read_text())["points"]}
    assert actions["shields-0.6"] == f"copied from {records / 'quick' / 'alpha' / 'points' / 'shields-0.6.h5'} (the same run)"
    assert actions["shields-0.8"] == "run"
    assert {p.name for p in (records / "quick" / "beta" / "points").glob("*.h5")} == {"shields-0.6.h5", "shields-0.8.h5"}
    ds = pysed.open_sweep(elsewhere / "runs" / "beta-quick")
    assert ds["q_sat"].values[0] == pysed.open_sweep(out / "runs" / "alpha-quick")["q_sat"].values[1]


def test_the_status_of_a_suite_says_where_each_point_stands(tmp_path, capsys):
    """`pysed validate --status` runs nothing and says per point: finished (recorded, or a copy of
    another case's run), in progress (its last checkpoint against the time it may run to), failed
    (why), not started; and per case the counts and the time spent."""
    import h5py
    import numpy as np

    from pysed.cli import main
    from pysed.validation.status import suite_status
    suite = _small_suite(tmp_path, ("alpha", "beta"), until=1.0)
    beta = suite / "cases" / "beta.toml"
    beta.write_text(beta.read_text().replace("[0.4, 0.6]", "[0.6, 0.8, 1.0]"))
    out, records = tmp_path / "report", tmp_path / "records"
    pysed.validation.run_suite(str(suite), "quick", str(out), cases=["alpha"], progress=False, workers=1,
                               records=str(records))
    points = out / "runs" / "beta-quick" / "points"
    points.mkdir(parents=True)
    shutil.copy2(out / "runs" / "alpha-quick" / "points" / "shields-0.4.h5", points / "shields-0.8.h5")
    with h5py.File(points / "shields-0.8.h5", "r+") as h5:  # beta's 0.8 stopped mid-run: alpha's bed, its scene
        h5.attrs["status"] = "interrupted"
        h5.attrs["scene"] = h5.attrs["scene"].replace('"shields": 0.4', '"shields": 0.8')
        h5.attrs["soft_contact_warning"] = "contact.normal_stiffness = 5000 may be too soft for a long run"
        checkpoint = float(h5["checkpoint"].attrs["time"])
        peak = float(np.nanmax(h5["timeseries/peak_overlap"][()]))
    (points / "shields-1.0.error.json").write_text(json.dumps({"error": "UnstableError: grain 7 overlaps 0.3 d"}))
    table = {c["case"]: c for c in suite_status(str(suite), "quick", str(out), str(records))}
    alpha, beta = table["alpha"], {p["name"]: p for p in table["beta"]["points"]}
    assert alpha["counts"] == {"finished": 2, "in progress": 0, "failed": 0, "not started": 0} and alpha["recorded"] == 2
    assert alpha["wall_seconds"] > 0 and all(abs(p["time"] - 1.0) < 0.01 for p in alpha["points"])
    assert beta["shields-0.6"]["state"] == "not started" and "alpha/shields-0.6: finished there" in beta["shields-0.6"]["detail"]
    assert beta["shields-0.8"]["state"] == "in progress" and beta["shields-0.8"]["time"] == checkpoint
    pace = beta["shields-0.8"]["wall_seconds"] / checkpoint  # how fast it went: the wall time over t
    assert 0 < peak < 0.25
    assert beta["shields-0.8"]["detail"] == (f"t: its last checkpoint; runs to t = 1 at most; {pace:.3g} s wall per "
                                             f"sqrt(d/g) so far; largest overlap so far {peak:.3g} d; built with a "
                                             "SoftContactWarning (see pysed info)")
    assert beta["shields-1.0"]["state"] == "failed" and beta["shields-1.0"]["detail"] == "UnstableError: grain 7 overlaps 0.3 d"
    assert main(["validate", "--quick", "--status", "--suite", str(suite), "-o", str(out), "--records", str(records),
                 "--case", "beta"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("beta (quick): 0 of 3 points finished (0 recorded), 1 in progress, 1 failed, 1 not started")
    assert "alpha" not in text.splitlines()[0] and not (out / "runs" / "beta-quick" / "points" / "shields-0.6.h5").exists()


def test_the_report_lists_the_points_still_drifting():
    """A flux whose steady part's two halves differ by more than 2 standard errors was still changing
    when its run ended: the report says so (its error bar is too small)."""
    import numpy as np
    import xarray as xr

    from pysed.statistics import drift_score, mean_and_error
    from pysed.validation import _drifting
    rng = np.random.default_rng(1)
    steady = 1.0 + 0.05 * rng.standard_normal(400)
    decaying = np.exp(-np.arange(400) / 300.0) + 0.05 * rng.standard_normal(400)
    drifts = [mean_and_error(x).drift for x in (steady, decaying)]
    assert abs(drifts[0]) < 2 < abs(drifts[1])
    assert drifts[1] == drift_score(decaying[mean_and_error(decaying).start:], mean_and_error(decaying).tau_int)
    ds = xr.Dataset({"q_sat_drift": ("point", drifts), "time": ("point", [400.0, 400.0]),
                     "file": ("point", ["points/a.h5", "points/b.h5"])})
    assert _drifting(ds) == [("points/b.h5", drifts[1], 400.0)]


def test_a_case_s_record_keeps_its_points_for_another_machine(tmp_path):
    """A case run digests its finished points into its record (small: time series, steady-part mean
    profiles, attributes) with the case's measures and provenance; elsewhere, without the runs, the
    report re-analyses the case from the record to the same measures, and a run there skips the
    recorded points and runs only the new ones."""
    import h5py
    import numpy as np

    from pysed.runfile import Result
    from pysed.validation.analyses import steady_profiles
    suite = _small_suite(tmp_path, ("alpha", "beta"), until=4.0)
    records = tmp_path / "results"
    kw = dict(progress=False, workers=1, records=str(records))
    here = tmp_path / "here"
    first = pysed.validation.run_suite(str(suite), "quick", str(here), cases=["alpha"], **kw)
    rec_dir = records / "quick" / "alpha"
    rec = json.loads((rec_dir / "record.json").read_text())
    assert rec["case"] == "alpha" and rec["spec"]["grid"] == {"shields": [0.4, 0.6]}
    assert rec["provenance"]["pysed_version"] == pysed.__version__ and rec["provenance"]["point_git_commits"]
    assert rec["cost"]["points"] == 2 and rec["checks"][0]["measured"] == first[0]["measured"]
    rows = (rec_dir / "points.csv").read_text().splitlines()
    assert rows[0].startswith("shields,") and "q_sat" in rows[0] and len(rows) == 3
    assert not (records / "quick" / "beta").exists()
    # each digest: a fraction of its run file, the same summary and steady profiles
    for point in ("shields-0.4", "shields-0.6"):
        run, dig = here / "runs" / "alpha-quick" / "points" / f"{point}.h5", rec_dir / "points" / f"{point}.h5"
        assert dig.stat().st_size < run.stat().st_size / 3  # (both compressed; a run's profiles too)
        a, b = Result(run), Result(dig)
        with h5py.File(dig, "r") as h5:
            assert b.attrs["digest"] and "particles" not in h5 and "checkpoint" not in h5
        assert b.attrs["scene"] == a.attrs["scene"]
        sa, sb = a.summary(), b.summary()
        for key in ("q_sat", "q_sat_stderr", "n", "ubar", "time", "wall_seconds"):
            assert sb[key] == sa[key], key
        pa, pb = steady_profiles(a), steady_profiles(b)
        for key in pa:
            np.testing.assert_allclose(pb[key], pa[key], rtol=1e-12, atol=1e-15)

    # elsewhere, without the runs: render-only re-analyses alpha from its record, to the same measure
    there = tmp_path / "there"
    checks = pysed.validation.run_suite(str(suite), "quick", str(there), render_only=True, **kw)
    assert [(c["case"], c["measured"]) for c in checks] == [("alpha", first[0]["measured"])]
    html = (there / "index.html").read_text()
    assert "id='recorded'" in html and "2 of 2 point(s) from the case" in html and "not run yet" in html
    # a record holding every point but not gathered (its run stopped after the last point): rendered
    # elsewhere, it is complete, its checks count, and its record is written
    (rec_dir / "record.json").unlink()
    (rec_dir / "sweep.nc").unlink()
    checks = pysed.validation.run_suite(str(suite), "quick", str(tmp_path / "again"), render_only=True, **kw)
    assert [(c["case"], c["measured"], c.get("provisional")) for c in checks] == [("alpha", first[0]["measured"], None)]
    assert json.loads((rec_dir / "record.json").read_text())["cost"]["points"] == 2 and (rec_dir / "sweep.nc").exists()

    # a run there (a new grid point for alpha): the recorded point is skipped, the new one runs
    toml = suite / "cases" / "alpha.toml"
    toml.write_text(toml.read_text().replace("[0.4, 0.6]", "[0.4, 0.7]"))
    fresh = tmp_path / "fresh"
    pysed.validation.run_suite(str(suite), "quick", str(fresh), **kw)
    actions = {p["name"]: p["action"] for p in json.loads((fresh / "runs" / "alpha-quick" / "sweep.json")
                                                           .read_text())["points"]}
    assert actions == {"shields-0.4": "skipped", "shields-0.7": "run"}, actions
    assert sorted(os.listdir(rec_dir / "points")) == ["shields-0.4.h5", "shields-0.6.h5", "shields-0.7.h5"]
    assert json.loads((rec_dir / "record.json").read_text())["spec"]["grid"] == {"shields": [0.4, 0.7]}
    assert (records / "quick" / "beta" / "record.json").exists()


def test_the_viscous_asymptote_checks_hold_the_paper_s_model():
    """The viscous case's asymptotic checks: over Theta 0.7 to 1.4 the paper's model (Sec. 6:
    ubar = u_d (Theta/Theta_d - mu_d/mu_s), n ~ Theta - Theta_d) has log-slopes inside the checks'
    ranges for any Theta_d and mu_d/mu_s near the case's, and a steeper law (ubar ~ Theta^1.8) is
    outside them: the checks can fail."""
    import numpy as np

    from pysed.validation.analyses import log_slope
    checks = {c["quantity"]: c for c in load_cases(os.path.join(ROOT, "validation"), names=["viscous"])[0].checks}
    ubar_range = checks["ubar_log_slope_asymptote"]["range"]
    flux_range = checks["flux_log_slope_asymptote"]["range"]
    theta = np.array([0.36, 0.5, 0.7, 1.0, 1.4])
    for friction_ratio in (0.5, 0.8, 1.0):
        for theta_d in (0.1, 0.126, 0.15):
            ubar, n = theta / theta_d - friction_ratio, theta - theta_d
            assert ubar_range[0] < log_slope(theta, ubar, 0.7) < ubar_range[1]
            assert flux_range[0] < log_slope(theta, n * ubar, 0.7) < flux_range[1]
            assert log_slope(theta, n * ubar, 0.7) < log_slope(theta, n * ubar, 0.36)  # offsets bend it
    assert log_slope(theta, 3.0 * theta ** 1.8, 0.7) == pytest.approx(1.8, rel=1e-12)
    assert not ubar_range[0] < 1.8 < ubar_range[1]
    assert np.isnan(log_slope(theta, theta, 1.2))  # one point: no slope


def test_the_excess_slope_recovers_the_transport_law_s_power():
    """flux_excess_log_slope: the exponent p of Q = a (Theta - Theta_d)^p over the points above the
    threshold (and above slope_min_shields); a law that bends away from the power shows as another
    slope; no threshold, no slope. fit_exponent (n_exponent) finds p with the threshold left free."""
    import math

    import numpy as np

    from pysed.validation.analyses import excess_log_slope, fit_exponent, fit_threshold
    theta = np.array([0.1, 0.14, 0.18, 0.24, 0.3, 0.4, 0.5, 0.7, 1.0])
    for p in (1.0, 1.5, 2.0):
        q = np.where(theta > 0.12, 3.0 * np.clip(theta - 0.12, 0, None) ** p, 0.0)
        theta_d, _ = fit_threshold(theta, q, p)
        assert theta_d == pytest.approx(0.12, rel=1e-9)
        assert excess_log_slope(theta, q, theta_d) == pytest.approx(p, rel=1e-9)
        assert excess_log_slope(theta, q, theta_d, 0.3) == pytest.approx(p, rel=1e-9)
        assert fit_exponent(theta, q) == pytest.approx(p, rel=1e-6)  # the threshold left free
        assert fit_exponent(theta[theta >= 0.3], q[theta >= 0.3]) == pytest.approx(p, rel=1e-6)
    bent = 3.0 * np.clip(theta - 0.12, 0, None) ** 1.5 * theta
    assert excess_log_slope(theta, bent, 0.12, 0.3) > 1.5 + 0.25  # outside water-flux's check
    assert math.isnan(excess_log_slope(theta, bent, math.nan))
    assert math.isnan(excess_log_slope(theta, bent, 0.12, 0.9))  # one point left
    assert math.isnan(fit_exponent(theta[-2:], bent[-2:]))  # two points fix no power


def test_the_density_ratio_analysis_recovers_the_paper_s_scaling_models(tmp_path):
    """Fig. 4's measures on the paper's Sec. 5 models: at s = 2 bedload, ubar = u_d (sqrt(Theta/Theta_d)
    - sqrt(mu_d/mu_s)) = u* - u_d sqrt(mu_d/mu_s); at s = 2000 saltation, ubar = K u_d; n = c
    (Theta - Theta_d) at both. The threshold of n, n's power against Theta - Theta_0, ubar extrapolated to the
    threshold (sqrt(Theta_d) (1 - sqrt(mu_d/mu_s)) and K sqrt(Theta_d), in sqrt((s-1) g d)), the
    slopes and the crossover come out as the models say; n ~ (Theta - Theta_0)^2 at s = 10 gives
    back its power 2 and fails the check."""
    import math

    import numpy as np
    import xarray as xr

    from pysed.validation.analyses import density_ratio
    case = load_cases(os.path.join(ROOT, "validation"), names=["density-ratio"])[0]
    ranges = {c["quantity"]: c["range"] for c in case.checks}
    models = {2.0: (0.12, lambda ustar, u_d: ustar - 0.6 * u_d, math.sqrt(0.12) * 0.4),
              2000.0: (0.004, lambda ustar, u_d: 1.7 * u_d + 0 * ustar, 1.7 * math.sqrt(0.004))}

    def dataset(bent_at_10: bool):
        rows = []
        for s, (theta_d, ubar, _) in models.items():
            for f in (1.5, 2.5, 4.0):
                theta = f * theta_d
                rows.append((s, theta, 0.3 * (theta - theta_d), ubar(math.sqrt(theta * (s - 1)), math.sqrt(theta_d * (s - 1)))))
        if bent_at_10:
            for theta in (0.08, 0.12, 0.2, 0.35):
                rows.append((10.0, theta, 3.0 * (theta - 0.05) ** 2, 2.0))
            for theta, n in ((0.02, 0.03), (0.04, 0.05)):  # s = 100: n's line meets 0 below Theta = 0
                rows.append((100.0, theta, n, 10.0 + 20 * theta))
        s, theta, n, ubar = (np.array(c) for c in zip(*rows))
        return xr.Dataset({"n": ("point", n), "ubar": ("point", ubar)},
                          coords={"fluid.density_ratio": ("point", s), "shields": ("point", theta)})
    measured, figures = density_ratio(case, dataset(False), {}, [], str(tmp_path))
    assert os.path.exists(figures[0][0])
    for s, (theta_d, _, at_threshold) in models.items():
        assert measured[f"n_threshold_s{s:g}"] == pytest.approx(theta_d, rel=1e-9)
        assert measured[f"n_exponent_s{s:g}"] == pytest.approx(1.0, rel=1e-6)
        assert measured[f"ubar_threshold_s{s:g}"] == pytest.approx(at_threshold, rel=1e-9)
        assert measured[f"ubar_threshold_over_ud_s{s:g}"] == pytest.approx(at_threshold / math.sqrt(theta_d), rel=1e-9)
    assert measured["ubar_threshold_spread"] == pytest.approx(0.4 * math.sqrt(0.12) / (1.7 * math.sqrt(0.004)), rel=1e-9)
    assert ranges["ubar_threshold_spread"][0] <= measured["ubar_threshold_spread"] <= ranges["ubar_threshold_spread"][1]
    assert measured["ubar_slope_large_s"] == pytest.approx(0.0, abs=1e-9) and measured["ubar_slope_small_s"] > 1.0
    # the slope falls from 1.x at s = 2 to 0 at 2000: it crosses half of s = 2's halfway in log s
    assert measured["crossover_density_ratio"] == pytest.approx(math.sqrt(2.0 * 2000.0), rel=1e-9)
    lo, hi = ranges["n_exponent_extreme"]
    assert lo <= measured["n_exponent_extreme"] <= hi
    bent, _ = density_ratio(case, dataset(True), {}, [], str(tmp_path))
    assert bent["n_exponent_s10"] == pytest.approx(2.0, rel=1e-6)  # n ~ (Theta - 0.05)^2 at s = 10
    assert bent["n_threshold_s100"] < 0 and "ubar_threshold_s100" not in bent  # no threshold to extrapolate to
    assert bent["n_exponent_extreme"] == bent["n_exponent_s10"] and not lo <= bent["n_exponent_extreme"] <= hi


def test_a_case_s_options_and_checks_are_refused_with_what_is_allowed(tmp_path):
    """[analysis_options] and [[checks]] are checked when a case is loaded: an unknown option, a
    value of the wrong kind or out of range, a malformed check, each named with its value."""
    from pysed.validation import load_case
    base = ('title = "t"\nanalysis = "flux-curve"\n[quick]\nscene = { preset = "paper-water", size = "small" }\n'
            'grid = { shields = [0.3] }\n')
    check = '[[checks]]\nname = "c"\nquantity = "threshold"\nexpected = 0.12\ntolerance = 0.04\n'

    def load(options="", checks=check):
        path = tmp_path / "case.toml"
        path.write_text(base + "[analysis_options]\n" + options + checks)
        return load_case(str(path))
    assert load("exponent = 1\nlaws = [\"mpm\"]\n").analysis == {"exponent": 1.0, "laws": ["mpm"]}
    refusals = [
        ("exponnt = 1.5\n", "option 'exponnt' is unknown to the 'flux-curve' analysis; valid: asymptote_min_shields"),
        ("exponent = \"1.5\"\n", r"exponent = '1.5': expected a number in \[0.1, 5\]"),
        ("exponent = 0.0\n", r"exponent = 0.0: expected a number in \[0.1, 5\]"),
        ("mixing_length_fit = [40.0, 20.0]\n", r"mixing_length_fit = \[40.0, 20.0\]: expected \[low, high\]"),
        ("laws = [\"mpm\", \"einstein\"]\n", "expected a list of law names from charru-2004, mpm, wong-parker"),
        ("plot_power = 1\n", "plot_power = 1: expected true or false"),
        ("roughness_height = 2.0\n", "'roughness_height' is unknown to the 'flux-curve' analysis"),
    ]
    for options, message in refusals:
        with pytest.raises(pysed.ParameterError, match=message):
            load(options)
    bad_checks = [
        (check.replace("tolerance = 0.04", "tolerance = -0.04"), "tolerance = -0.04: expected a number >= 0"),
        (check + 'modes = ["fll"]\n', r"modes = \['fll'\]: expected a non-empty list of quick, full"),
        (check + 'tolerence = 0.1\n', "unknown key.s. tolerence"),
        (check.replace("expected = 0.12\ntolerance = 0.04", "range = [2.0, 1.0]"),
         r"range = \[2.0, 1.0\]: expected \[lo, hi\]"),
        (check.replace("quantity = \"threshold\"\n", ""), "needs name, quantity"),
    ]
    for checks, message in bad_checks:
        with pytest.raises(pysed.ParameterError, match=r"check 'c'.*" + message):
            load("", checks)


def test_a_finished_point_digested_before_loses_its_carried_run(tmp_path):
    """A point finished and digested (by an earlier run, or by older code) whose carried run is still in
    the record's in-progress/: keeping the finished points drops that carried run, so that a new machine
    does not seed it and run the point again; an unfinished point's carried run stays."""
    import h5py
    from pysed.validation import record
    runs, records = tmp_path / "runs", str(tmp_path / "records")
    case = record.folder(records, "full", "alpha")
    for sub in ("points", "in-progress"):
        os.makedirs(os.path.join(case, sub))
    os.makedirs(runs / "points")
    for name, status in (("shields-0.1", "finished"), ("shields-0.2", "running")):
        with h5py.File(runs / "points" / f"{name}.h5", "w") as h5:
            h5.attrs["status"] = status
        with h5py.File(os.path.join(case, "in-progress", f"{name}.h5"), "w") as h5:
            h5.attrs["status"] = "interrupted"
    with h5py.File(os.path.join(case, "points", "shields-0.1.h5"), "w") as h5:  # its digest, written after the run
        h5.attrs.update({"status": "finished", "digest": True})
    for aside in ("shields-0.1.stale.h5", "shields-0.1.unresumable-2.h5"):  # files a sweep set aside: no points
        with h5py.File(runs / "points" / aside, "w") as h5:
            h5.attrs.update({"status": "finished", "digest": True})
    assert record.keep_finished(records, "full", "alpha", str(runs)) == 0  # nothing to digest again
    assert sorted(os.listdir(os.path.join(case, "in-progress"))) == ["shields-0.2.h5"]
    assert os.path.exists(os.path.join(case, "points", "shields-0.1.h5"))
    assert sorted(os.listdir(os.path.join(case, "points"))) == ["shields-0.1.h5"]


def test_the_report_says_which_points_start_from_another_s_state(repo_root):
    from pysed.validation.report import _scene_rows
    case = {c.name: c for c in load_cases(os.path.join(repo_root, "validation"))}["aeolian-creyssels"]
    rows = dict(_scene_rows(case, "full"))
    assert rows["started from"].startswith("contact.normal_stiffness-200000.0__shields-0.05 from the final state "
                                           "of shields-0.035; contact.normal_stiffness-200000.0__shields-0.07 from")
    assert "started from" not in dict(_scene_rows(case, "quick"))  # the quick sweep starts every point from the bed


def test_a_flux_curve_takes_explicit_points_one_per_shields_number():
    # (points that set their own contact stiffness are a list, not a grid: a point dimension with a
    # shields coordinate; before, the curve averaged them all into one value)
    import numpy as np
    import xarray as xr
    from pysed.validation.analyses import per_shields
    ds = xr.Dataset({"q_sat": ("point", [0.3, 0.1, 0.2]), "q_sat_stderr": ("point", [0.01, 0.02, 0.03])},
                    coords={"shields": ("point", [0.3, 0.1, 0.2])})
    theta, q, err = per_shields(ds, "q_sat")
    assert list(theta) == [0.1, 0.2, 0.3] and list(q) == [0.1, 0.2, 0.3] and list(err) == [0.02, 0.03, 0.01]
    with pytest.raises(pysed.ParameterError, match="one point per Shields number"):
        per_shields(ds.assign_coords(shields=("point", [0.1, 0.1, 0.2])), "q_sat")
    assert np.array_equal(per_shields(ds.swap_dims({"point": "shields"}), "q_sat")[1], [0.3, 0.1, 0.2])  # a grid: as is


def test_the_report_lists_the_points_built_with_a_soft_contact_warning(tmp_path):
    """A point whose scene drew a SoftContactWarning keeps it in its run file and in its digest (the
    record another machine renders from), and the report lists it with the message."""
    import warnings

    from pysed.runfile import Result
    from pysed.validation import _soft_contact_points
    from pysed.validation.record import digest
    soft = pysed.scenes.paper_air(0.07, fluid={"density_ratio": 2041.0, "galileo_number": 35.5},
                                  domain={"length_x": 20.0}, bed={"thickness": 2.0})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pysed.SoftContactWarning)
        sim = pysed.Simulation(soft)
    sim.run(0.2, output=str(tmp_path / "soft.h5"), sample_interval=0.1)
    digest(str(tmp_path / "soft.h5"), str(tmp_path / "soft-digest.h5"))
    water = pysed.Simulation(pysed.scenes.paper_water(0.3, domain={"length_x": 10.0}, bed={"thickness": 2.0}))
    water.run(0.2, output=str(tmp_path / "water.h5"), sample_interval=0.1)
    results = {name: Result(str(tmp_path / name)) for name in ("soft.h5", "soft-digest.h5", "water.h5")}
    assert _soft_contact_points(results) == [("soft.h5", sim.soft_contact_warning),
                                             ("soft-digest.h5", sim.soft_contact_warning)]
    assert "contact.normal_stiffness = 60000 may be too soft for a long run" in sim.soft_contact_warning


def test_the_recorded_full_suite_renders_from_its_records_alone(tmp_path, repo_root):
    """The paper-size runs kept with the suite (validation/results/full/) give the whole report on a
    clean clone without running anything: every case complete, every check it declares evaluated,
    each passing or carrying its explained deviation, and the physics that must hold, by name."""
    suite = tmp_path / "suite"
    shutil.copytree(os.path.join(repo_root, "validation"), suite, ignore=shutil.ignore_patterns("__pycache__"))
    records = suite / "results"
    before = {p: p.stat().st_mtime_ns for p in records.rglob("*") if p.is_file()}
    out = tmp_path / "report"
    checks = pysed.validation.run_suite(str(suite), "full", str(out), render_only=True, progress=False,
                                        records=str(records))
    assert {p: p.stat().st_mtime_ns for p in records.rglob("*") if p.is_file()} == before  # records read, not rewritten
    cases = load_cases(str(suite))
    declared = sum(1 for case in cases for c in case.checks if "full" in c.get("modes", pysed.validation.MODES))
    assert len(checks) == declared >= 37
    for c in checks:
        assert not c.get("provisional"), c  # every case's points are all recorded
        assert c["passed"] or c.get("known_deviation"), c
    by = {(c["case"], c["quantity"]): c for c in checks}
    for key in [("water-flux", "threshold"), ("water-flux", "mixing_length_slope"),
                ("water-flux", "stress_partition_error"), ("water-flux", "flux_excess_log_slope"),
                ("air-flux", "threshold"), ("air-flux", "flux_decay_length"), ("air-flux", "mixing_length_slope"),
                ("density-ratio", "crossover_density_ratio"), ("viscous", "ratio_to_charru-2004"),
                ("mpm-flume-as-run", "surface_stress"), ("aeolian-creyssels", "ratio_to_data")]:
        assert by[key]["passed"], by[key]
    html = (out / "index.html").read_text()
    images = re.findall(r"<img [^>]*src=['\"]([^'\"]+)['\"]", html)
    assert len(images) >= 20 and all((out / src).is_file() for src in images), images
    assert "passes so far" not in html and "fails so far" not in html
