"""Grain sleeping through a scene and a run file (exact resume), and an eroded bed detected."""
import math
import warnings

import h5py
import numpy as np
import pytest

import pysed
from pysed import scenes


def sleeping_scene(**kw):
    return scenes.paper_water(0.4, bed={"thickness": 4.0}, domain={"length_x": 12.0},
                              simulation={"sleep": {"enabled": True, "speed": 0.05, "duration": 0.5}}, **kw)


def test_a_scene_sleeps_its_bed_and_resumes_exactly(tmp_path):
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    sim = pysed.Simulation(sleeping_scene(), threads=2)
    assert sim.options.sleep.enabled and sim.options.sleep.speed == 0.05
    sim.run(6.0, output=str(whole), checkpoint_interval=3.0)
    state = np.asarray(sim.grains.sleep_state)
    fixed = np.asarray(sim.grains.fixed) > 0
    assert (state[fixed] == 1).all()
    asleep = (state[~fixed] > 0)
    z = np.asarray(sim.grains.z)[~fixed]
    assert sim.sleeping == asleep.sum() > 10  # the deep bed sleeps ...
    assert z[asleep].mean() < z[~asleep].mean()  # ... under the moving grains
    pysed.Simulation(sleeping_scene(), threads=1).run(3.0, output=str(part), checkpoint_interval=3.0)
    resumed = pysed.resume(str(part), threads=2)
    resumed.run(6.0, checkpoint_interval=3.0)
    with h5py.File(whole, "r") as a, h5py.File(part, "r") as b:
        assert "sleep_state" in a["checkpoint/grains"]
        # the sleeping grains' shares of the coupling window (the frozen sums) go with the fluid
        assert {"frozen", "frozen_volume", "frozen_conductance"} <= set(a["checkpoint/fluid"])
        assert a["checkpoint/fluid/frozen"][()].sum() >= sim.sleeping
        for group in ("checkpoint/grains", "checkpoint/fluid"):
            for name in a[group]:
                assert a[group][name][()].tobytes() == b[group][name][()].tobytes(), (group, name)
    with pytest.raises(pysed.ParameterError, match="sleep.speed"):
        pysed.Simulation(scenes.paper_water(0.3, domain={"length_x": 12.0}, simulation={"sleep": {"speed": 2.0}}))
    with pytest.raises(pysed.ParameterError, match="unknown option 'sped'"):
        scenes.paper_water(0.3, simulation={"sleep": {"sped": 0.1}})


def test_sleeping_direct_grains_from_python(small_bed):
    sim = pysed.Simulation(small_bed, sleep={"speed": 0.05, "duration": 0.2})
    assert sim.options.sleep.enabled
    sim.run_until(1.0)
    assert sim.sleeping > 0.9 * small_bed.grains.mobile_count()
    assert sim.kinetic_energy() < 1e-12 * len(sim.grains)  # a sleeping bed is exactly at rest


def test_a_bed_eroded_to_its_fixed_bottom_is_detected_and_reported(tmp_path):
    out = tmp_path / "eroded.h5"
    scene = scenes.paper_water(1.5, bed={"thickness": 2.0}, domain={"length_x": 10.0})
    sim = pysed.Simulation(scene, threads=2)
    with pytest.warns(pysed.BedErodedWarning, match=r"eroded down to its fixed bottom.*bed.thickness = 2"):
        summary = sim.run(20.0, output=str(out), sample_interval=0.5)
    assert 0.0 < summary["bed_eroded_at"] < 20.0
    with h5py.File(out, "r") as h5:
        assert h5.attrs["bed_eroded_at"] == summary["bed_eroded_at"]
    assert pysed.open(out).summary()["bed_eroded_at"] == summary["bed_eroded_at"]
    # a bed that holds is not flagged
    held = pysed.Simulation(scenes.paper_water(0.3, bed={"thickness": 4.0}, domain={"length_x": 10.0}), threads=2)
    with warnings.catch_warnings():
        warnings.simplefilter("error", pysed.BedErodedWarning)
        assert math.isnan(held.run(5.0)["bed_eroded_at"])


def test_a_sweep_flags_and_the_report_leaves_out_an_eroded_point(tmp_path):
    from pysed.validation import _leave_out_eroded
    spec = {"scene": {"preset": "paper-water", "size": "small", "bed": {"thickness": 2.0}, "domain": {"length_x": 10.0}},
            "grid": {"shields": [0.3, 1.5]}, "run": {"until": 20.0, "sample_interval": 0.5}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pysed.BedErodedWarning)
        ds = pysed.sweep(spec, output=str(tmp_path / "sw"), workers=2, progress=False)
    eroded = ds["bed_eroded_at"].values
    assert math.isnan(eroded[0]) and eroded[1] > 0
    masked, listed = _leave_out_eroded(ds)
    assert [f for f, _ in listed] == [str(ds["file"].values[1])]
    assert np.isfinite(masked["q_sat"].values[0]) and np.isnan(masked["q_sat"].values[1])
