"""The benchmark script's interface and the demo's measurements."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import pysed
from pysed import demo


def test_throughput_script_prints_the_documented_json(repo_root):
    out = subprocess.run(
        [sys.executable, os.path.join(repo_root, "bench", "throughput.py"), "--json", "--grains", "400",
         "--steps", "40", "--warmup", "10", "--threads", "1", "2"],
        check=True, capture_output=True, text=True, cwd="/").stdout
    rows = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    assert [r["threads"] for r in rows] == [1, 2]
    for r in rows:
        for key in ("grains", "threads", "steps", "particle_steps_per_second", "phases"):
            assert key in r
        assert r["steps"] == 40 and r["grains"] > 300
        assert set(r["phases"]) >= {"neighbours", "contacts", "integration"}
        assert r["particle_steps_per_second"] == r["grains"] * r["steps"] / r["wall_seconds"]


def test_demo_writes_the_run_file_and_the_summary(tmp_path):
    out = tmp_path / "demo" / "out.h5"
    r = demo.run(output=str(out), until=4.0, length_x=12.0, threads=2, quiet=True)
    assert out.exists() and os.path.exists(r["summary_png"])
    assert r["q_sat"] > 0 and r["q_sat_stderr"] > 0 and r["n"] > 0 and r["ubar"] > 0
    res = pysed.open(out)
    assert res.scene.preset == "paper-water" and res.scene.fluid.shields == 0.3


def _bench(repo_root, script, *args, timeout=600):
    out = subprocess.run([sys.executable, os.path.join(repo_root, "bench", script), *args], check=True,
                         capture_output=True, text=True, cwd="/", timeout=timeout).stdout
    return json.loads(out[out.index("{"):])


def test_time_to_solution_prints_the_documented_json(repo_root):
    r = _bench(repo_root, "time_to_solution.py", "--preset", "paper-water", "--shields", "0.4", "--size", "small",
               "--rtol", "0.5", "--min-time", "2", "--max-time", "300", "--threads", "2", "--settings", "paper",
               "--json")
    assert r["settings"] == "paper"
    for key in ("wall_seconds", "simulated_time", "q_sat", "q_sat_stderr", "particle_steps", "threads"):
        assert key in r
    assert r["converged"] and r["q_sat_stderr"] < 0.5 * r["q_sat"] and r["threads"] == 2
    assert r["particle_steps"] == r["steps"] * r["grains"] and 2.0 <= r["simulated_time"] < 300.0


def _bench_module(repo_root, name):
    """bench/<name>.py as a module."""
    import importlib
    sys.path.insert(0, os.path.join(repo_root, "bench"))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


def _sweep_results(accuracy, points, q_sat, q_sat_stderr, seeds=None, drift=None):
    """A dataset shaped like the sweep's results (pysed.sweeps.results) for these points: a bool
    axis held as the strings 'True' and 'False', and ``seeds`` (the bed seeds, 'None' for the
    preset's bed) as the sweep holds them; ``drift``: the points' q_sat drift scores."""
    import xarray as xr
    coords = {k: ("point", np.array([str(p[k]) if isinstance(p[k], bool) else p[k] for p in points]))
              for k in accuracy.KEYS}
    if seeds is not None:
        coords["seed"] = ("point", np.array(seeds))
    n = len(points)
    ds = xr.Dataset({"q_sat": ("point", q_sat), "q_sat_stderr": ("point", q_sat_stderr),
                     "wall_seconds": ("point", [1.0] * n), "time": ("point", [1500.0] * n),
                     "status": ("point", ["finished"] * n)}, coords=coords)
    if drift is not None:
        ds["q_sat_drift"] = ("point", drift)
    return ds


def test_the_reference_on_another_bed_is_a_row_of_its_own_and_not_the_reference(repo_root):
    # the reference again on bed 2 (REFERENCE_BEDS): a point after the fast beds and before the
    # resolution points, labelled by its bed, its error against the reference on bed 1, which stays
    # the one every other point is compared with
    accuracy = _bench_module(repo_root, "accuracy")
    accuracy.with_scene("paper-water", 0.3, "paper")
    pts = accuracy.points(list(accuracy.AXES))
    where = [k for k, p in enumerate(pts) if not accuracy._differs(p, accuracy.REFERENCE)]
    assert [pts[k].get("seed", 1) for k in where] == [1, *accuracy.REFERENCE_BEDS] and where[0] == 0
    fast = max(k for k, p in enumerate(pts) if not accuracy._differs(p, accuracy.FAST))
    assert all(fast < k for k in where[1:]) and all(len(accuracy._differs(p, accuracy.REFERENCE)) == 1
                                                    for p in pts[where[-1] + 1:])
    assert len(accuracy.points(["fluid.update_interval"])) == 2 + 3  # not when a few settings are swept
    ds = _sweep_results(accuracy, [accuracy.REFERENCE, accuracy.PRESET, accuracy.REFERENCE], [0.30, 0.301, 0.306],
                        [0.002, 0.002, 0.003], seeds=["None", "None", "2"])
    rows, _ = accuracy.analyse(ds, list(accuracy.AXES), 0.05)
    assert [(r["setting"], r["value"]) for r in rows] == [("reference", None), ("preset", None), ("reference", "bed 2")]
    assert rows[0]["error"] == 0.0 and rows[2]["error"] == pytest.approx(0.306 / 0.30 - 1.0)
    assert rows[2]["error_uncertainty"] == pytest.approx(math.hypot(0.003, 0.002) / 0.30)
    assert rows[1]["error"] == pytest.approx(0.301 / 0.30 - 1.0)


def test_the_accuracy_report_flags_points_whose_flux_still_relaxes(repo_root, tmp_path):
    # each point's drift score (its steady part's halves apart, in standard errors) is a column;
    # when they average further from 0 than 2 / sqrt(n) (each is 0 +- 1 when stationary), the report
    # says that q_sat was still relaxing: 11 d beds at paper size averaged -1.65 over 14 points
    import argparse
    accuracy = _bench_module(repo_root, "accuracy")
    accuracy.with_scene("paper-water", 0.3, "paper")
    pts = [accuracy.REFERENCE, accuracy.PRESET] + [dict(accuracy.PRESET, **{"fluid.update_interval": v})
                                                   for v in (10, 200, 1000)]
    args = argparse.Namespace(preset="paper-water", shields=0.3, size="paper", until=1500.0)
    # mean -1.62 over 5 (3.6 sigma), -0.12 (0.3), +1.04 (2.3)
    for drift, says in (([-1.6, -1.7, -2.0, -1.3, -1.5], "falling"), ([0.5, -1.0, 0.3, -0.4, 0.0], None),
                        ([1.0, 1.2, 0.9, 1.1, 1.0], "rising")):
        ds = _sweep_results(accuracy, pts, [0.30, 0.301, 0.299, 0.298, 0.302], [0.001] * 5, drift=drift)
        rows, cheapest = accuracy.analyse(ds, ["fluid.update_interval"], 0.05)
        assert [r["drift"] for r in rows] == drift
        folder = tmp_path / f"d{drift[0]}"
        folder.mkdir()
        accuracy.write_outputs(rows, cheapest, str(folder), 0.05, args)
        text = (folder / "accuracy.md").read_text()
        assert f"| {drift[2]:+.1f} |" in text
        assert ("q_sat was still" in text) == (says is not None) and (says is None or f"q_sat was still {says}" in text)


def test_the_accuracy_analysis_reads_the_sleeping_axis_as_a_bool(repo_root):
    # the sweep's results hold the sleeping axis as the strings 'True' and 'False': its row's value
    # and its cheapest value are bools (float('True') once stopped the report)
    accuracy = _bench_module(repo_root, "accuracy")
    accuracy.with_scene("paper-water", 0.3, "paper")
    pts = [accuracy.REFERENCE, accuracy.PRESET, dict(accuracy.PRESET, **{"simulation.sleep.enabled": True})]
    ds = _sweep_results(accuracy, pts, [0.30, 0.301, 0.2995], [0.001] * 3)
    rows, cheapest = accuracy.analyse(ds, ["simulation.sleep.enabled"], 0.05)
    assert [(r["group"], r["setting"], r["value"]) for r in rows] == [
        ("reference", "reference", None), ("preset", "preset", None), ("cost", "simulation.sleep.enabled", True)]
    assert rows[2]["change_from_preset"] == pytest.approx(0.2995 / 0.301 - 1.0)
    assert cheapest == {"simulation.sleep.enabled": True} and cheapest["simulation.sleep.enabled"] is True
    # a sleeping point beyond the target is not the cheapest: the preset's own value (off) is
    ds["q_sat"].values[2] = 0.27
    assert accuracy.analyse(ds, ["simulation.sleep.enabled"], 0.05)[1] == {"simulation.sleep.enabled": False}


def test_the_fast_settings_verdict_is_the_mean_over_their_beds(repo_root):
    # the fast point on several beds (bed seeds): one row per bed, then their mean, whose standard
    # error is sqrt(sum stderr^2) / n and whose error against the reference is the report's verdict
    accuracy = _bench_module(repo_root, "accuracy")
    accuracy.with_scene("paper-water", 0.3, "paper")
    pts = [accuracy.REFERENCE, accuracy.PRESET, accuracy.FAST, accuracy.FAST, accuracy.FAST]
    q, se = [0.30, 0.301, 0.31, 0.29, 0.303], [0.001, 0.002, 0.006, 0.005, 0.004]
    ds = _sweep_results(accuracy, pts, q, se, seeds=["None", "None", "None", "2", "3"])
    rows, _ = accuracy.analyse(ds, list(accuracy.AXES), 0.05)
    assert [(r["setting"], r["value"]) for r in rows[2:]] == [
        ("fast", "bed 1"), ("fast", "bed 2"), ("fast", "bed 3"), ("fast, mean over beds", "3 of 3 beds")]
    mean = rows[-1]
    assert mean["q_sat"] == pytest.approx(sum(q[2:]) / 3)
    # the larger of the runs' own error and the beds' scatter (here the scatter's)
    runs_own, scatter = math.sqrt(sum(x * x for x in se[2:])) / 3, float(np.std(q[2:], ddof=1)) / math.sqrt(3)
    assert scatter > runs_own and mean["q_sat_stderr"] == pytest.approx(scatter)
    assert mean["error"] == pytest.approx(mean["q_sat"] / 0.30 - 1.0)
    assert mean["error_uncertainty"] == pytest.approx(math.hypot(mean["q_sat_stderr"], 0.001) / 0.30)
    assert mean["scatter"] == pytest.approx(float(np.std(q[2:], ddof=1))) and mean["status"] == "finished"
    # a bed still running: the mean of those finished, marked partial
    ds["status"].values[4] = "unfinished"
    ds["q_sat"].values[4] = np.nan
    mean = accuracy.analyse(ds, list(accuracy.AXES), 0.05)[0][-1]
    assert mean["status"] == "partial" and mean["value"] == "2 of 3 beds"
    assert mean["q_sat"] == pytest.approx(0.3)
    # two beds: too few for a scatter, the runs' own error
    assert mean["q_sat_stderr"] == pytest.approx(math.sqrt(se[2] ** 2 + se[3] ** 2) / 2)


def test_the_accurate_and_fast_settings_are_what_the_committed_accuracy_sweep_measured(repo_root):
    # the accurate settings are the sweep's reference by construction; the fast ones must be the
    # cheapest values its committed report found under the target, or the preset has drifted from
    # its measurement (update FAST_* in libsed/include/libsed/scene.hpp with the report)
    accuracy = _bench_module(repo_root, "accuracy")
    with open(os.path.join(repo_root, "bench", "results", "accuracy", "accuracy.json")) as f:
        report = json.load(f)
    accuracy.with_scene(report["preset"], report["shields"], report["size"])
    assert report["reference"] == accuracy.REFERENCE
    reference = [p for p in report["points"] if p["setting"] == "reference"]
    assert reference and reference[0]["status"] == "finished"
    assert report["cheapest_under_target"], "the report names no setting"
    for key, value in report["cheapest_under_target"].items():
        assert accuracy._same(accuracy.FAST[key], value), (key, accuracy.FAST[key], value)
    # the named fast settings are a point of the sweep (where they combine several cost settings),
    # right after the cost points and before the resolution ones
    pts = accuracy.points(list(accuracy.AXES))
    changed = accuracy._differs(accuracy.FAST, accuracy.PRESET)
    if len(changed) > 1:
        where = [k for k, p in enumerate(pts) if not accuracy._differs(p, accuracy.FAST)]
        first_resolution = min(k for k, p in enumerate(pts) if accuracy._differs(p, accuracy.REFERENCE)
                               and len(accuracy._differs(p, accuracy.REFERENCE)) == 1
                               and accuracy.group_of(accuracy._differs(p, accuracy.REFERENCE)[0]) == "resolution")
        # on the preset's bed and on FAST_BEDS more, one after the other (the first keeps its name)
        assert [pts[k].get("seed", 1) for k in where] == [1, *accuracy.FAST_BEDS] and "seed" not in pts[where[0]]
        assert where == list(range(where[0], where[0] + len(where))) and where[-1] < first_resolution


def test_scaling_and_switches_scripts_report_cost_per_particle_step(repo_root):
    s = _bench(repo_root, "scaling.py", "--lengths", "20", "40", "--time", "0.5", "--warmup", "0.2", "--threads",
               "1", "--json")
    rows = s["results"]
    assert [r["length"] for r in rows] == [20.0, 40.0] and rows[1]["grains"] > 1.5 * rows[0]["grains"]
    assert rows[1]["cost_ratio_to_paper_size"] == 1.0  # the row nearest the paper's length is the unit
    w = _bench(repo_root, "switches.py", "--size", "small", "--only", "rotation off", "--time", "0.5", "--warmup",
               "0.2", "--threads", "1", "--repeat", "2", "--json")
    assert [r["variant"] for r in w["results"]] == ["preset", "rotation off"]
    for r in w["results"]:
        # two repeats of the same work: the same steps, and the record is one of them (the median's)
        rates = r["repeats_particle_steps_per_second"]
        assert len(rates) == 2 and r["particle_steps_per_second"] == min(rates) and r["steps"] > 0
        assert r["particle_steps_per_second"] == r["grains"] * r["steps"] / r["wall_seconds"]
        assert 0 < r["cpu_seconds"]


def test_a_tiled_bed_is_the_settled_bed_repeated(repo_root):
    """scaling.py --tile: copies of a settled bed side by side make a settled bed (the base was periodic
    in x): every copy's grains in the same place, and the same contacts, as the base's."""
    scaling = _bench_module(repo_root, "scaling")
    base_scene, base = scaling.scene_and_bed("paper-water", 0.3, 20.0, 1)
    scene, bed = scaling.tiled_scene_and_bed("paper-water", 0.3, 60.0, 1, base_length=20.0)
    assert scene.bed.domain.length_x == bed.domain.length_x == 60.0
    n = len(base.grains)
    x, bx = np.asarray(bed.grains.x), np.asarray(base.grains.x)
    assert len(bed.grains) == 3 * n and bed.surface_height == base.surface_height
    for c in range(3):
        assert np.array_equal(x[c * n:(c + 1) * n], bx + 20.0 * c)
        assert np.array_equal(np.asarray(bed.grains.z)[c * n:(c + 1) * n], np.asarray(base.grains.z))
    # as the base: the same largest overlap over 0.2 sqrt(d/g) of the scene (its flow on)
    peaks = []
    for sc, b in ((base_scene, base), (scene, bed)):
        sim = pysed.Simulation(sc, bed=b, threads=1)
        sim.run_until(0.2)
        peaks.append(sim.peak_overlap)
    assert peaks[1] == pytest.approx(peaks[0], rel=0.05) and peaks[1] < 0.02
    with pytest.raises(SystemExit, match="not a whole multiple"):
        scaling.tiled_scene_and_bed("paper-water", 0.3, 50.0, 1, base_length=20.0)


def test_accuracy_script_writes_its_table_and_pareto_plot(repo_root, tmp_path):
    out = tmp_path / "acc"
    r = _bench(repo_root, "accuracy.py", "--size", "small", "--until", "1.5", "--only", "fluid.update_interval",
               "--workers", "2", "-o", str(out), "--json")
    settings = [(p["setting"], p["value"]) for p in r["points"]]
    # the reference, the preset (updated every 50 steps) and 3 other intervals around the preset
    assert settings[:2] == [("reference", None), ("preset", None)] and len(settings) == 5
    assert {v for s, v in settings[2:]} == {10.0, 200.0, 1000.0}
    assert all(p["group"] == "cost" for p in r["points"][2:])
    # a cost setting's own effect is its change from the preset; its error is against the reference
    pre = r["points"][1]
    for p in r["points"][2:]:
        assert p["change_from_preset"] == pytest.approx(p["q_sat"] / pre["q_sat"] - 1.0)
        assert p["error"] == pytest.approx(p["q_sat"] / r["points"][0]["q_sat"] - 1.0)
    assert all(p["status"] == "finished" and p["q_sat"] == p["q_sat"] for p in r["points"])
    # each point's CPU seconds, from its run file: the Pareto plot's cost, not the wall time that
    # grows when other work shares the machine
    assert all(0 < p["cpu_seconds"] for p in r["points"])
    assert "| CPU [s] |" in (out / "accuracy.md").read_text()
    assert (out / "pareto.png").exists() and "| setting |" in (out / "accuracy.md").read_text()
    assert "Interim" not in (out / "accuracy.md").read_text()
    # read back without running anything (--report, pysed.sweeps.results): the same records; asked
    # for longer runs, every point is unfinished at the time its run reached, and the table says so
    again = _bench(repo_root, "accuracy.py", "--size", "small", "--until", "1.5", "--only", "fluid.update_interval",
                   "-o", str(out), "--report", "--json")
    assert [(p["setting"], p["value"], p["q_sat"], p["error"]) for p in again["points"]] == [
        (p["setting"], p["value"], p["q_sat"], p["error"]) for p in r["points"]]
    longer = _bench(repo_root, "accuracy.py", "--size", "small", "--until", "3", "--only", "fluid.update_interval",
                    "-o", str(out), "--report", "--json")
    assert all(p["status"] == "unfinished" and p["time"] == pytest.approx(1.5, abs=0.01) for p in longer["points"])
    table = (out / "accuracy.md").read_text()
    assert "**Interim** (`--report`): 0 of 5 points finished" in table and "So far, of the finished points" in table
    assert (out / "pareto.png").exists()
    # the dashpot follows the stiffness so that every pair keeps the preset's restitution (a fixed
    # dashpot would make stiffer contacts more elastic): the collisions the C++ contact loop gives
    accuracy = _bench_module(repo_root, "accuracy")
    accuracy.with_scene("paper-water", 0.3, "small")
    assert 5000.0 in accuracy.AXES["contact.normal_stiffness"]  # the preset's own stiffness is a point
    assert accuracy.REFERENCE["contact.normal_stiffness"] == 2e4 and accuracy.PRESET["fluid.update_interval"] == 50
    pts = accuracy.points(["contact.normal_stiffness"])
    assert len(pts) == 2 + 4  # the reference, the preset, 0.2, 0.5, 1 and 20 k_0 at the reference's step
    assert all(p["simulation.time_step_fraction"] == 0.025 for p in pts[2:])
    for d2 in (0.8, 1.0):  # a small and a mean partner: each keeps its own restitution at every stiffness
        preset = pysed.contact.simulated_collision(1.0, d_j=d2, normal_stiffness=5000.0, normal_damping=4.7).restitution
        for p in pts:
            e = pysed.contact.simulated_collision(1.0, d_j=d2, normal_stiffness=p["contact.normal_stiffness"],
                                                  normal_damping=p["contact.normal_damping"]).restitution
            assert e == pytest.approx(preset, rel=3e-3), p
    assert pysed.contact.simulated_collision(1.0, normal_stiffness=5000.0, normal_damping=4.7).restitution == \
        pytest.approx(0.8626, rel=1e-3)
    assert pysed.contact.simulated_collision(1.0, normal_stiffness=1e5, normal_damping=4.7).restitution > 0.96  # what a fixed dashpot would have done
    assert json.loads((out / "accuracy.json").read_text())["damping"] == {"gamma": 4.7, "k": 5000.0}
    # runs too short for the target say so, and how much longer they must be: 2 sigma = 6 % against
    # a 5 % target, errors up to 2.5 % need (6 / 2.5)^2 = 5.76 times the run
    import argparse
    rows = [{"group": g, "setting": s, "value": v, "q_sat": 0.3, "q_sat_stderr": 0.006, "wall_seconds": 10.0,
             "status": "finished", "error": e, "error_uncertainty": 0.03, "change_from_preset": math.nan,
             "change_uncertainty": math.nan} for g, s, v, e in
            (("reference", "reference", None, 0.0), ("cost", "fluid.update_interval", 50, 0.01),
             ("cost", "fluid.update_interval", 200, -0.02))]
    folder = tmp_path / "short"
    folder.mkdir()
    accuracy.write_outputs(rows, {}, str(folder), 0.05, argparse.Namespace(preset="paper-water", shields=0.3,
                                                                          size="paper", until=300.0))
    text = (folder / "accuracy.md").read_text()
    assert "none resolved" in text and "too short to resolve" in text and "--until 1728" in text
    # the reference's convergence, judged at its refined points (20 k_0, t_c/80) against half the target
    def row(setting, value, error, sigma):
        return {"group": "resolution", "setting": setting, "value": value, "error": error, "error_uncertainty": sigma}
    k0 = accuracy.PRESET["contact.normal_stiffness"]
    conv = accuracy.convergence([row("contact.normal_stiffness", 20 * k0, 0.004, 0.008),
                                 row("contact.normal_stiffness", 0.2 * k0, -0.2, 0.01),
                                 row("simulation.time_step_fraction", 0.0125, 0.04, 0.01)], 0.05)
    assert conv["contact.normal_stiffness"][3] == "converged"        # 0.4 % + 1.6 % < 2.5 %
    assert conv["simulation.time_step_fraction"][3] == "not converged"  # 4 % > 2 x 1 %
    assert accuracy.convergence([row("contact.normal_stiffness", 20 * k0, 0.01, 0.01)], 0.05)[
        "contact.normal_stiffness"][3] == "unresolved"


def test_sleeping_script_pairs_the_runs_and_judges_the_change(repo_root, tmp_path):
    sleeping = _bench_module(repo_root, "sleeping")
    # the change of q_sat and its error: on / off - 1, errors added in quadrature (relative)
    c, s = sleeping.change(1.01, 0.01, 1.0, 0.01)
    assert c == pytest.approx(0.01) and s == pytest.approx(1.01 * np.hypot(0.01 / 1.01, 0.01))
    assert sleeping.verdict(0.005, 0.004, 0.02) == "resolved"      # 0.5 % + 2 x 0.4 % < 2 %
    assert sleeping.verdict(0.035, 0.005, 0.02) == "exceeded"      # 3.5 % - 2 x 0.5 % > 2 %
    assert sleeping.verdict(0.01, 0.01, 0.02) == "unresolved"
    # pairs that agree within their errors keep the weighted mean's error; pairs that scatter more
    # (chi^2/dof = 4 here) have it doubled; two pairs are too few to judge the scatter
    agree = sleeping.combine([0.01, 0.01, 0.01], [0.01, 0.01, 0.01])
    assert agree["change"] == pytest.approx(0.01) and agree["change_stderr"] == pytest.approx(0.01 / np.sqrt(3))
    spread = sleeping.combine([-0.02, 0.0, 0.02], [0.01, 0.01, 0.01])
    assert spread["chi2_per_dof"] == pytest.approx(4.0) and spread["change_stderr"] == pytest.approx(2 * 0.01 / np.sqrt(3))
    assert sleeping.combine([-0.02, 0.02], [0.01, 0.01])["change_stderr"] == pytest.approx(0.01 / np.sqrt(2))
    out = tmp_path / "sleep"
    r = _bench(repo_root, "sleeping.py", "--size", "small", "--shields", "0.4", "--until", "2", "--workers", "2",
               "-o", str(out), "--json")
    (pair,) = r["pairs"]
    assert pair["seed"] == 1 and pair["off"]["status"] == pair["on"]["status"] == "finished"
    assert pair["change"] == pytest.approx(pair["on"]["q_sat"] / pair["off"]["q_sat"] - 1.0)
    assert r["verdict"] in ("resolved", "exceeded", "unresolved")
    assert "Over all pairs" in (out / "sleeping.md").read_text()
    # from a developed state: one pair from a run file's checkpoint, its summaries kept (a rerun
    # takes them and runs nothing)
    state = tmp_path / "state.h5"
    pysed.Simulation(pysed.scenes.preset("paper-water", shields=0.4, size="small"), threads=2).run(
        2.0, output=str(state), sample_interval=0.5, checkpoint_interval=2.0)
    r = _bench(repo_root, "sleeping.py", "--from", str(state), "--until", "1.5", "--workers", "2", "-o", str(out),
               "--json")
    (pair,) = r["pairs"]
    assert pair["seed"] == "state" and pair["off"]["status"] == pair["on"]["status"] == "finished"
    kept = json.loads((out / "from" / "state__sleep-on.summary.json").read_text())
    assert kept["sleep"] is True and kept["start_time"] == pytest.approx(2.0, abs=0.01)
    assert kept["summary"]["time"] == pytest.approx(3.5, abs=0.01)
    assert "developed states" in (out / "sleeping-from.md").read_text()
    states = json.loads((out / "sleeping-from.json").read_text())["states"]
    assert states["state"]["preset"] == "paper-water" and states["state"]["shields"] == 0.4 and "size" not in \
        json.loads((out / "sleeping-from.json").read_text())
    for f in (out / "from").glob("*.h5"):
        f.unlink()
    again = _bench(repo_root, "sleeping.py", "--from", str(state), "--until", "1.5", "-o", str(out), "--json")
    assert again["pairs"][0]["change"] == pair["change"]
    assert "failed" not in (out / "sleeping-from.md").read_text()  # a kept summary's null error is no failure


def test_the_paired_change_of_two_runs_from_one_state_uses_their_difference_series(repo_root):
    sleeping = _bench_module(repo_root, "sleeping")
    rng = np.random.default_rng(3)
    t = 100.0 + 0.5 * np.arange(1, 401)
    shared = np.convolve(rng.normal(0.0, 0.05, t.size + 20), np.ones(20) / 20, "valid")[: t.size]  # slow, common
    off_q = 1.0 + shared + rng.normal(0.0, 0.01, t.size)
    on_q = 1.02 + shared + rng.normal(0.0, 0.01, t.size)

    def run(q, steady_from):
        return {"q_sat": float(q.mean()), "q_sat_stderr": 0.01, "bed_eroded_at": math.nan, "wall_seconds": 1.0,
                "steady_from_time": steady_from, "series": {"time": (t + 1e-4).tolist(), "q_sat": q.tolist()}}

    # over the samples both have from the later steady start (105), the difference's mean
    c, err, drift = sleeping.paired_change(run(off_q, 105.0), run(on_q, None), 0.5)
    assert abs(drift) < 4  # (a stationary difference: 0 +- 1)
    # runs identical at first and drifting apart: the difference series says so
    apart = on_q + np.where(t < 200.0, -0.1, 0.0)
    assert sleeping.paired_change(run(off_q, None), run(apart, None), 0.5)[2] > 4
    keep = t + 1e-4 >= 105.0
    expected = (on_q[keep] - off_q[keep]).mean() / off_q[keep].mean()
    assert c == pytest.approx(expected, rel=1e-12)
    assert abs(c - 0.02) < 3 * err and err < 0.2 * 0.0141  # the shared fluctuation cancels
    # without series (runs from other states, or older summaries): none
    bare = {k: v for k, v in run(off_q, 105.0).items() if k != "series"}
    assert all(math.isnan(v) for v in sleeping.paired_change(bare, run(on_q, None), 0.5))
    # too few paired pairs: the verdict stays the runs'; from six on, the paired one decides
    rows = {f"pair-{k}": {"off": run(off_q, None), "on": run(on_q, None)} for k in (1, 2)}
    two = sleeping.pair_up(rows, 0.03)
    assert two["verdict_from"] == "runs" and two["paired"]["pairs"] == 2
    for k in (3, 4, 5, 10):
        rows[f"pair-{k}"] = {"off": run(off_q, None), "on": run(on_q, None)}
    six = sleeping.pair_up(rows, 0.03)
    assert [p["seed"] for p in six["pairs"]] == ["pair-1", "pair-2", "pair-3", "pair-4", "pair-5", "pair-10"]
    assert six["paired"]["pairs"] == 6 == sleeping.PAIRED_VERDICT_PAIRS
    assert six["verdict_from"] == "paired" and six["verdict"] == six["paired"]["verdict"] == "resolved"
    assert six["verdict_runs"] == "unresolved"  # (2 % +- 0.6 against 3 %: independent errors cannot tell)
    del rows["pair-10"]
    assert sleeping.pair_up(rows, 0.03)["verdict_from"] == "runs"  # 5 pairs: too few to trust the paired errors


def test_sleeping_chain_pairs_along_one_run_and_goes_on_after_a_stop(repo_root, tmp_path):
    """--chain: a development from the bed, then pairs each from the end of the last pair's off run.
    The off runs are one trajectory (the same bits as one run from the bed); stopped (SIGINT), the
    runs in flight are checkpointed and carried into chain/in-progress/, and a rerun with only the
    kept files (another machine) goes on to the same numbers."""
    import signal
    import time
    import h5py
    args = ["--preset", "paper-water", "--size", "small", "--shields", "0.4", "--chain", "2", "--develop", "1",
            "--until", "3", "--workers", "2"]
    whole = tmp_path / "whole"
    r = _bench(repo_root, "sleeping.py", *args, "-o", str(whole), "--json")
    assert [p["seed"] for p in r["pairs"]] == ["pair-1", "pair-2"] and r["chain"] == 2 and r["develop"] == 1.0
    chain = whole / "chain"
    for k in (1, 2):
        kept = {side: json.loads((chain / f"pair-{k}__sleep-{side}.summary.json").read_text()) for side in ("off", "on")}
        assert kept["on"]["start"] == kept["off"]["start"] == ("develop" if k == 1 else f"pair-{k - 1}__sleep-off")
        assert kept["on"]["sleep"] and not kept["off"]["sleep"]
        assert kept["off"]["summary"]["time"] == kept["on"]["summary"]["time"] == pytest.approx(1 + 3 * k, abs=0.01)
        assert r["pairs"][k - 1]["off"]["q_sat"] == kept["off"]["run"]["q_sat"]
    assert "one developed run" in (whole / "sleeping-chain.md").read_text()
    assert not (chain / "in-progress").exists()
    # the off runs are one trajectory: the state of one run from the bed to t = 7
    scene = pysed.scenes.preset("paper-water", shields=0.4, size="small", bed={"seed": 1},
                                simulation={"sleep": {"enabled": False}})
    pysed.Simulation(scene, threads=1).run(7.0, output=str(tmp_path / "one.h5"), sample_interval=0.5)
    with h5py.File(tmp_path / "one.h5", "r") as a, h5py.File(chain / "states" / "pair-2__sleep-off.h5", "r") as b:
        assert a["checkpoint"].attrs["steps"] == b["checkpoint"].attrs["steps"]
        for key in ("x", "z", "vx", "vz"):
            assert np.array_equal(a["checkpoint/grains"][key][()], b["checkpoint/grains"][key][()]), key
    # a finished run file without its summary is closed, not run again; a torn one is set aside and
    # its run made again from its start state: the same bits either way
    (chain / "pair-2__sleep-on.summary.json").unlink()
    (chain / "pair-2__sleep-off.summary.json").unlink()
    (chain / "pair-2__sleep-off.h5").write_bytes(b"torn")
    numbers = ("q_sat", "q_sat_stderr", "steady_from_time", "series")

    def same_pairs(a, b):
        for p, q in zip(a, b, strict=True):
            assert p["seed"] == q["seed"] and p["change"] == q["change"]
            assert all(p[side][k] == q[side][k] for side in ("off", "on") for k in numbers)

    again = _bench(repo_root, "sleeping.py", *args, "-o", str(whole), "--json")
    same_pairs(again["pairs"], r["pairs"])
    assert (chain / "pair-2__sleep-off.unresumable.h5").read_bytes() == b"torn"
    # a state lost with its run file: the runs after it fail with what to do, the others stand
    (chain / "states" / "pair-1__sleep-off.h5").unlink()
    (chain / "pair-1__sleep-off.h5").unlink()
    for side in ("off", "on"):
        (chain / f"pair-2__sleep-{side}.summary.json").unlink()
        (chain / f"pair-2__sleep-{side}.h5").unlink()
    lost = subprocess.run([sys.executable, os.path.join(repo_root, "bench", "sleeping.py"), *args, "-o", str(whole),
                           "--json"], cwd="/", capture_output=True, text=True, timeout=300)
    assert lost.returncode == 0 and "pair-1__sleep-off.h5: the final state of pair-1__sleep-off" in lost.stderr
    assert "delete pair-1__sleep-off.summary.json" in lost.stderr
    part = json.loads(lost.stdout[lost.stdout.index("{"):])
    assert [p["seed"] for p in part["pairs"]] == ["pair-1"]
    same_pairs(part["pairs"], r["pairs"][:1])
    # stopped once pair 1 runs: its runs checkpoint and are carried; the run files lost, a rerun
    # from the kept files alone gives the same pairs
    stopped = tmp_path / "stopped"
    proc = subprocess.Popen([sys.executable, os.path.join(repo_root, "bench", "sleeping.py"), *args, "-o", str(stopped)],
                            cwd="/", stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not (stopped / "chain" / "pair-1__sleep-off.h5").exists():  # (3 sqrt(d/g) to go: seconds)
        assert proc.poll() is None and time.time() - t0 < 300, proc.stderr.read() if proc.poll() is not None else "slow"
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert "rerun the same command" in err
    carried = sorted(f.name for f in (stopped / "chain" / "in-progress").glob("*.h5"))
    # the off run carried; the on run (faster) carried too, unless it finished first
    finished = sorted(f.name for f in (stopped / "chain").glob("pair-*.summary.json"))
    assert "pair-1__sleep-off.h5" in carried and finished in ([], ["pair-1__sleep-on.summary.json"]), (carried, finished)
    assert len(carried) + len(finished) == 2
    for f in (stopped / "chain").glob("*.h5"):
        f.unlink()
    status = subprocess.run([sys.executable, os.path.join(repo_root, "bench", "sleeping.py"), *args, "-o", str(stopped),
                             "--status"], cwd="/", capture_output=True, text=True, timeout=60, check=True).stdout
    rows = {line.split()[0]: line for line in status.splitlines()[1:]}
    assert list(rows) == ["develop", "pair-1__sleep-off", "pair-1__sleep-on", "pair-2__sleep-off", "pair-2__sleep-on"]
    assert "finished, q_sat" in rows["develop"] and "(carried)" in rows["pair-1__sleep-off"]
    assert rows["pair-2__sleep-on"].split()[1:] == ["pair-1__sleep-off", "7", "waiting"]
    again = _bench(repo_root, "sleeping.py", *args, "-o", str(stopped), "--json")
    same_pairs(again["pairs"], r["pairs"])
    assert not (stopped / "chain" / "in-progress").exists()
    # and a third run reads the summaries: nothing run again
    for f in (stopped / "chain").glob("*.h5"):
        f.unlink()
    assert _bench(repo_root, "sleeping.py", *args, "-o", str(stopped), "--json")["pairs"] == again["pairs"]
    assert not list((stopped / "chain").glob("*.h5"))
    # a machine taken away (every process killed at once): the runs carried while they ran are
    # where the next machine goes on, to the same numbers
    # (longer runs sampled less often than above: a copy made while its run writes is made again,
    # and a run that writes every few tenths of a second would keep it from ever succeeding)
    longer = ["--preset", "paper-water", "--size", "small", "--shields", "0.4", "--chain", "1", "--develop", "1",
              "--until", "16", "--sample-interval", "2", "--workers", "2"]
    uninterrupted = _bench(repo_root, "sleeping.py", *longer, "-o", str(tmp_path / "uninterrupted"), "--json")
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, os.path.join(repo_root, "bench", "sleeping.py"), *longer, "-o", str(killed),
                             "--carry-every", "0.2"], cwd="/", stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    t0 = time.time()
    while not (killed / "chain" / "in-progress" / "pair-1__sleep-off.h5").exists():
        assert proc.poll() is None and time.time() - t0 < 300, proc.stderr.read() if proc.poll() is not None else "slow"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL  # (a copy it was making may be left as .tmp: the next one replaces it)
    for f in (killed / "chain").glob("*.h5"):
        f.unlink()
    same_pairs(_bench(repo_root, "sleeping.py", *longer, "-o", str(killed), "--json")["pairs"], uninterrupted["pairs"])
    # other times would break the chain (pair k starts at develop + (k - 1) until): refused
    other = subprocess.run([sys.executable, os.path.join(repo_root, "bench", "sleeping.py"),
                            *[a if a != "3" else "2" for a in args], "-o", str(stopped)],
                           cwd="/", capture_output=True, text=True, timeout=300)
    assert other.returncode != 0 and "until 3.0 there, 2.0 asked" in other.stderr, other.stderr


def test_an_accuracy_point_s_cpu_seconds_come_from_its_summary_where_its_run_file_stayed_behind(repo_root, tmp_path):
    """The sweep's run files stay out of git, its summaries are committed: on the next machine a
    finished point's CPU seconds (the Pareto plot's cost) come from ``<name>.summary.json``."""
    accuracy = _bench_module(repo_root, "accuracy")
    (tmp_path / "points").mkdir()
    (tmp_path / "points" / "p.summary.json").write_text(json.dumps({"name": "p", "cpu_seconds": 5113.2}))
    assert accuracy.cpu_seconds(str(tmp_path), "points/p.h5") == 5113.2
    assert math.isnan(accuracy.cpu_seconds(str(tmp_path), "points/missing.h5"))


def test_an_accuracy_point_s_late_half_comes_from_its_summary_s_block_means(repo_root, tmp_path):
    """The late half of a point (a slow relaxation of the bed): q_sat over the blocks from half the
    run on, weighted by their samples, its error from groups of 5 blocks; none without the series."""
    accuracy = _bench_module(repo_root, "accuracy")
    from pysed.sweeps import block_series
    rng = np.random.default_rng(5)
    t = 0.5 * np.arange(1, 3001)  # to 1500
    q = np.where(t < 750, 0.29, 0.27) + rng.normal(0, 0.01, t.size)
    (tmp_path / "points").mkdir()
    (tmp_path / "points" / "p.summary.json").write_text(json.dumps({"series": block_series({"time": t, "q_sat": q})}))
    (tmp_path / "points" / "bare.summary.json").write_text(json.dumps({"name": "bare"}))
    late = accuracy.late_window(str(tmp_path), "points/p.h5", 750.0)
    keep = t >= 750
    assert late["q_sat"] == pytest.approx(q[keep].mean(), rel=1e-12) and late["groups"] == 15
    assert late["group_width"] == 50.0 and 0.2 * 0.01 / np.sqrt(keep.sum()) < late["q_sat_stderr"] < 5 * 0.01 / np.sqrt(keep.sum())
    assert accuracy.late_window(str(tmp_path), "points/bare.h5", 750.0) is None
    assert accuracy.late_window(str(tmp_path), "points/missing.h5", 750.0) is None
    assert accuracy.late_window(str(tmp_path), "points/p.h5", 1400.0) is None  # 2 groups: too few
    # the report's table: the shift from the whole steady part, the error once a reference has a late half
    row = {"setting": "contact.normal_stiffness", "value": 2500.0, "status": "finished", "q_sat": q.mean(), "late": late}
    text = "\n".join(accuracy.late_lines([row]))
    assert f"{100 * (late['q_sat'] / q.mean() - 1):+.1f} %" in text and "none kept yet" in text
    ref = {**row, "setting": "reference", "value": None, "late": {**late, "q_sat": 0.28}}
    text = "\n".join(accuracy.late_lines([ref, row]))
    assert f"{100 * (late['q_sat'] / 0.28 - 1):+.1f} % +- " in text and "1 of them" in text
