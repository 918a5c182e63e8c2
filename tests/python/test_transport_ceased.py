"""Ceased transport: a bed that comes to rest is detected, reported with Q = 0, and a converged run
stops there (below threshold nothing restarts a resting bed under the paper's steady fluid)."""
import math
import warnings

import h5py
import numpy as np
import pytest

import pysed
from pysed import measure, scenes


def small(shields, **kw):
    return scenes.paper_water(shields, bed={"thickness": 4.0}, domain={"length_x": 10.0}, **kw)


def test_ceased_since_needs_a_whole_quiet_stretch_at_the_end():
    t = np.arange(0.0, 100.0, 1.0)
    moving = np.where(t < 30.0, 5.0, 0.0)
    assert measure.ceased_since(t, moving, 50.0) == 30.0
    assert math.isnan(measure.ceased_since(t, moving, 80.0))   # at rest for 69 only
    moving[90] = 1.0                                           # a grain moved again: not ceased
    assert measure.ceased_since(t, moving, 5.0, min_samples=9) == 91.0
    assert math.isnan(measure.ceased_since(t, moving, 5.0))  # 9 samples: too few to be sure
    assert math.isnan(measure.ceased_since(t[::10], np.zeros(10), 50.0))  # 90 sqrt(d/g) in 10 samples
    assert math.isnan(measure.ceased_since(t, moving, 50.0))
    assert math.isnan(measure.ceased_since(t, np.full(len(t), np.nan), 1.0))  # not recorded: counts as moving
    assert math.isnan(measure.ceased_since([], [], 1.0))
    assert measure.ceased_since(t, np.zeros(len(t)), 50.0) == 0.0


def test_the_moving_speed_is_a_tenth_of_the_settling_velocity():
    for s, r in ((2.0, 10.0), (2000.0, 10.0), (2.0, 0.1)):
        scene = small(0.3, fluid={"density_ratio": s, "galileo_number": r})
        u_t = pysed.drag.terminal_velocity(density_ratio=s, galileo_number=r)
        assert measure.moving_speed(scene) == pytest.approx(0.1 * u_t, rel=1e-12)
    # the scene's drag constants count, not the law's defaults
    scene = small(0.3, fluid={"drag": {"c_inf": 1.0, "r_c": 10.0}})
    u_t = pysed.drag.terminal_velocity({"c_inf": 1.0, "r_c": 10.0}, density_ratio=2.0, galileo_number=10.0)
    assert measure.moving_speed(scene) == pytest.approx(0.1 * u_t, rel=1e-12)
    assert abs(u_t / pysed.drag.terminal_velocity(density_ratio=2.0, galileo_number=10.0) - 1) > 0.2
    # without a fluid: a tenth of sqrt(g d), and no rest detection (nothing drives the grains)
    dry = pysed.Simulation(pysed.Scene(preset="paper-water", shields=0.3, bed={"thickness": 3.0},
                                       domain={"length_x": 10.0}, with_fluid=False))
    assert measure.moving_speed(dry.scene) == 0.1
    summary = dry.run(60.0, sample_interval=1.0)
    assert math.isnan(summary["transport_ceased_at"])


def test_a_bed_below_threshold_comes_to_rest_and_a_converged_run_stops(tmp_path):
    out = tmp_path / "rest.h5"
    sim = pysed.Simulation(small(0.05), threads=1)  # Shields 0.05: far below s = 2's threshold (~0.12)
    with pytest.warns(pysed.TransportCeasedWarning, match=r"transport has ceased at Shields 0.05.*the run stops"):
        summary = sim.run("converged", output=str(out), min_time=20.0, max_time=200.0, sample_interval=0.5)
    at = summary["transport_ceased_at"]
    assert 0.0 <= at < 60.0 and summary["converged"]
    # it stopped as soon as nothing had moved for CESSATION_TIME, long before max_time
    assert summary["time"] == pytest.approx(at + measure.CESSATION_TIME, abs=0.51)
    assert summary["q_sat"] == 0.0 and summary["n"] == 0.0 and math.isnan(summary["ubar"])
    with h5py.File(out, "r") as h5:
        assert h5.attrs["transport_ceased_at"] == at
        moving = h5["timeseries/moving_grains"][()]
        t = h5["timeseries/time"][()]
        assert (moving[t >= at] == 0).all() and moving[t < at][-1] > 0
    # and nothing moves at rest: every grain is slower than the moving speed
    v = np.sqrt(np.asarray(sim.grains.vx) ** 2 + np.asarray(sim.grains.vy) ** 2 + np.asarray(sim.grains.vz) ** 2)
    assert v.max() < measure.moving_speed(sim.scene)
    r = pysed.open(out).summary()
    assert r["transport_ceased_at"] == at and r["q_sat"] == 0.0


def test_transport_above_threshold_is_not_taken_for_rest():
    sim = pysed.Simulation(small(0.4), threads=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", pysed.TransportCeasedWarning)
        summary = sim.run(60.0, sample_interval=0.5)
    assert math.isnan(summary["transport_ceased_at"]) and summary["q_sat"] > 0.1


def test_a_resumed_run_continues_the_quiet_stretch(tmp_path):
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    kw = dict(min_time=20.0, max_time=200.0, sample_interval=0.5, checkpoint_interval=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pysed.TransportCeasedWarning)
        a = pysed.Simulation(small(0.05), threads=1).run("converged", output=str(whole), **kw)
        pysed.Simulation(small(0.05), threads=1).run(40.0, output=str(part), **kw)  # inside the quiet stretch
        b = pysed.resume(str(part)).run("converged", **kw)
    assert b["transport_ceased_at"] == a["transport_ceased_at"] and b["time"] == a["time"]


def test_a_transient_column_records_rest_but_runs_on():
    # the transient column's wind keeps accelerating once the grains stop: a converged run goes on
    sim = pysed.Simulation(small(0.05, fluid={"column": "transient"}), threads=1)
    with pytest.warns(pysed.TransportCeasedWarning) as record:
        summary = sim.run("converged", min_time=20.0, max_time=90.0, sample_interval=0.5)
    assert not any("the run stops" in str(w.message) for w in record)
    assert summary["time"] == pytest.approx(90.0, abs=0.01) and not summary["converged"]
    assert math.isfinite(summary["transport_ceased_at"]) and summary["q_sat"] == 0.0


def test_a_sweep_and_the_report_list_the_points_at_rest(tmp_path):
    from pysed.validation import _at_rest
    spec = {"scene": {"preset": "paper-water", "size": "small", "bed": {"thickness": 4.0}, "domain": {"length_x": 10.0}},
            "grid": {"shields": [0.05, 0.4]},
            "run": {"until": "converged", "rtol": 0.05, "min_time": 20.0, "max_time": 80.0, "sample_interval": 0.5}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pysed.TransportCeasedWarning)
        ds = pysed.sweep(spec, output=str(tmp_path / "sw"), workers=1, progress=False)
    at = ds["transport_ceased_at"].values
    assert np.isfinite(at[0]) and math.isnan(at[1])
    assert ds["q_sat"].values[0] == 0.0 and ds["q_sat"].values[1] > 0.1
    assert _at_rest(ds) == [(str(ds["file"].values[0]), float(at[0]))]
