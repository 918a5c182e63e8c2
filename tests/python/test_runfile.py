"""Run files: layout and provenance, exact resume, kill safety, the command line."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import pysed
from pysed import measure, runfile, scenes
from conftest import interruptible, tear_after_checkpoint


def small_scene(**kw):
    return scenes.paper_water(0.5, bed={"thickness": 3.0}, domain={"length_x": 12.0}, **kw)


def test_layout_provenance_and_xarray(tmp_path):
    out = tmp_path / "run.h5"
    sim = pysed.Simulation(small_scene(), threads=2)
    summary = sim.run(3.0, output=str(out), sample_interval=0.5, checkpoint_interval=1.0, snapshot_interval=1.0)
    assert set(summary) >= {"q_sat", "q_sat_stderr", "n", "ubar", "time", "steps", "wall_seconds"}
    with h5py.File(out, "r") as h5:
        a = h5.attrs
        assert a["format"] == "pysed-run" and a["format_version"] == 1
        assert a["pysed_version"] == pysed.__version__ and len(a["git_commit"]) >= 7
        assert a["status"] == "finished"
        assert runfile.scene_to_json(runfile.scene_from_json(a["scene"])) == runfile.scene_to_json(sim.scene)
        assert h5["timeseries/time"].shape == (6,)
        # the largest overlap between samples: positive (a bed under its weight), below the stop,
        # and the summary's is the largest of them
        peak = h5["timeseries/peak_overlap"][()]
        assert peak.shape == (6,) and np.all((peak > 0) & (peak < 0.25 * 0.8))
        assert summary["peak_overlap"] == peak.max()
        # the overlaps seen at the samples are never larger than the peak between them
        assert sim.overlaps()["max_fraction"] * 0.8 <= peak[-1] * (1 + 1e-12)
        nz = h5["profiles/z"].shape[0]
        assert h5["profiles/tau_f"].shape == (6, nz)
        # the profiles are compressed losslessly, a chunk per sample: the last row is the state's own
        assert h5["profiles/u"].chunks == (1, nz) and h5["profiles/u"].compression == "gzip"
        last = measure.profiles(sim.fluid, sim.bed.volume_fraction)
        for name in measure.PROFILES:
            assert h5["profiles"][name][-1].tobytes() == np.asarray(last[name]).tobytes(), name
        n = len(sim.grains)
        assert h5["particles/all/position/value"].shape == (4, n, 3)  # t = 0, 1, 2, 3
        assert list(h5["h5md"].attrs["version"]) == [1, 1]
        assert h5["checkpoint"].attrs["steps"] == sim.steps
        # the measured momentum balance in the file: tau_f + tau_p = rho_f u*^2 at every height
        np.testing.assert_allclose(h5["profiles/tau_f"][()] + h5["profiles/tau_p"][()], 1.0, rtol=0, atol=1e-12)
    xdmf = ET.parse(str(out) + ".xdmf").getroot()
    assert len(xdmf.findall(".//Grid[@GridType='Uniform']")) == 4
    assert pysed.open(out).summary()["peak_overlap"] == summary["peak_overlap"]
    ds = pysed.open(out).to_xarray()
    assert ds["q_sat"].dims == ("time",) and ds["u"].dims == ("profile_time", "z")


def assert_same_run(whole, part):
    """Two run files went through the same states: their checkpoints (grains, fluid) and time series
    (wall time aside) are bit-identical."""
    with h5py.File(whole, "r") as a, h5py.File(part, "r") as b:
        for name in a["checkpoint/grains"]:
            assert a["checkpoint/grains"][name][()].tobytes() == b["checkpoint/grains"][name][()].tobytes(), name
        for name in a["checkpoint/fluid"]:
            assert np.array_equal(a["checkpoint/fluid"][name][()], b["checkpoint/fluid"][name][()]), name
        for name in a["timeseries"]:
            if name != "wall_seconds":
                assert a["timeseries"][name][()].tobytes() == b["timeseries"][name][()].tobytes(), name


def test_resume_is_bit_identical(tmp_path):
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=2).run(4.0, output=str(whole), checkpoint_interval=2.0)
    pysed.Simulation(small_scene(), threads=1).run(2.0, output=str(part), checkpoint_interval=2.0)
    resumed = pysed.resume(str(part), threads=2)
    assert resumed.time == pytest.approx(2.0, abs=2 * resumed.time_step)
    resumed.run(4.0, checkpoint_interval=2.0)
    assert_same_run(whole, part)
    with h5py.File(whole, "r") as a:
        assert "frozen" not in a["checkpoint/fluid"]  # sleeping's frozen sums only with sleeping on


def test_a_checkpoint_killed_between_its_delete_and_its_move_is_found_and_resumed(tmp_path):
    # RunFile.checkpoint writes /checkpoint-new, flushes, deletes /checkpoint, then moves the new one
    # over it: a kill between the delete and the move leaves only /checkpoint-new, complete. Every
    # reader finds it (Result, carry, the validation status), and a resume goes on bit-identically
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(4.0, output=str(whole), checkpoint_interval=2.0)
    pysed.Simulation(small_scene(), threads=1).run(2.0, output=str(part), checkpoint_interval=2.0)
    with h5py.File(part, "r+") as h5:
        h5.move("checkpoint", "checkpoint-new")
    from pysed.carry import _checkpoint_time
    from pysed.validation.status import _read
    assert pysed.open(part).checkpoint_time == pytest.approx(2.0, abs=0.01)
    assert _checkpoint_time(str(part), finished=True) == pysed.open(part).checkpoint_time
    assert _read(str(part))["checkpoint_time"] == pysed.open(part).checkpoint_time
    from pysed import carry  # a carried copy holds it as /checkpoint
    carried = tmp_path / "carried" / "part.h5"
    assert carry.carry(str(part), str(carried), finished=True) == pysed.open(part).checkpoint_time
    with h5py.File(carried, "r") as h5:
        assert "checkpoint" in h5 and "checkpoint-new" not in h5 and "grains" in h5["bed"]
    resumed = pysed.resume(str(part))
    h5 = resumed._resumed_file.h5  # (the writer's handle) the file is never without /checkpoint again
    assert "checkpoint" in h5 and "checkpoint-new" not in h5
    resumed.run(4.0, checkpoint_interval=2.0)
    assert_same_run(whole, part)


def test_a_kill_that_tore_the_samples_after_the_checkpoint_does_not_stop_a_resume(tmp_path):
    # a kill in the middle of a sample's flush may leave that sample's rows torn: ragged series, a
    # profile chunk indexed but never written. A resume (and a carry, and a sweep's check of the
    # file) reads only the attributes, the checkpoint and the rows up to it, drops the rest, and
    # goes on bit-identically
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(4.0, output=str(whole), checkpoint_interval=2.0)
    pysed.Simulation(small_scene(), threads=1).run(2.0, output=str(part), checkpoint_interval=2.0)
    t = tear_after_checkpoint(part)
    with pytest.raises(OSError):  # the tail is really torn: reading all of it fails
        pysed.open(part)
    attrs, checkpoint_time = runfile.resume_info(part)
    assert checkpoint_time == t and attrs["status"] == "finished"
    from pysed import carry  # a carried copy cuts every series at the checkpoint's row
    carried = tmp_path / "carried" / "part.h5"
    assert carry.carry(str(part), str(carried), finished=True) == t
    with h5py.File(carried, "r") as h5:
        rows = {name: ds.shape[0] for name, ds in h5["timeseries"].items()}
        assert len(set(rows.values())) == 1 and h5["timeseries/time"][-1] == t, rows
        assert h5["profiles/time"][-1] == t and h5["profiles/u"].shape[0] == h5["profiles/time"].shape[0]
    resumed = pysed.resume(str(part))
    resumed.run(4.0, checkpoint_interval=2.0)
    assert_same_run(whole, part)
    assert pysed.open(part).summary()["q_sat"] == pysed.open(whole).summary()["q_sat"]


def test_a_first_checkpoint_a_kill_left_half_written_is_not_resumed_from(tmp_path):
    # /checkpoint-new is marked complete only once flushed whole: a kill while the first one is
    # written (no /checkpoint yet) leaves a file without a checkpoint, not one with a broken one
    part = tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(1.0, output=str(part), checkpoint_interval=1.0)
    with h5py.File(part, "r+") as h5:
        assert h5["checkpoint"].attrs["complete"]
        h5.move("checkpoint", "checkpoint-new")
        h5["checkpoint-new"].attrs["complete"] = False
        del h5["checkpoint-new/fluid"]  # (half written)
    assert runfile.resume_info(part)[1] != runfile.resume_info(part)[1]  # NaN: no checkpoint
    with pytest.raises(pysed.IoError, match="no checkpoint"):
        pysed.resume(str(part))
    with h5py.File(part, "r+") as h5:  # a file from before the mark: trusted, as then
        del h5["checkpoint-new"].attrs["complete"]
        assert runfile.checkpoint_group(h5) == "checkpoint-new"


def runfile_status(path):
    with h5py.File(path, "r") as h5:
        return str(h5.attrs["status"])


def test_a_checkpoint_is_on_disk_before_it_is_marked_complete(tmp_path, monkeypatch):
    # fsync (not only a flush, which a killed process survives but a stopped machine may not)
    # after the checkpoint's data, after its mark, and after the move, and at the close; the mark
    # never reaches the disk before the data it vouches for
    path = tmp_path / "run.h5"
    synced, seen = [], []
    real_fsync, real_sync = os.fsync, runfile.RunFile._sync

    def fsync(fd):
        synced.append(fd)
        real_fsync(fd)

    def sync(self):
        real_sync(self)
        new = self.h5.get("checkpoint-new")
        seen.append((synced[-1] if synced else None, self.h5.id.get_vfd_handle(),
                     None if new is None else bool(new.attrs["complete"]),
                     new is not None and "fluid" in new, "checkpoint" in self.h5))

    monkeypatch.setattr(runfile.os, "fsync", fsync)
    monkeypatch.setattr(runfile.RunFile, "_sync", sync)
    pysed.Simulation(small_scene(), threads=1).run(2.0, output=str(path), checkpoint_interval=1.0)
    # each checkpoint's three, then the close's (the final status on disk too)
    assert len(seen) >= 7 and len(seen) % 3 == 1 and len(synced) == len(seen)
    assert seen[-1][0] == seen[-1][1] and runfile_status(path) == "finished"
    seen = seen[:-1]
    for k in range(0, len(seen), 3):
        fd = seen[k][1]
        assert seen[k] == (fd, fd, False, True, k > 0)  # its data whole and on disk, not yet marked
        assert seen[k + 1] == (fd, fd, True, True, k > 0)  # marked, the old one still there
        assert seen[k + 2] == (fd, fd, None, False, True)  # moved over the old one
    assert runfile.resume_info(path)[1] == pytest.approx(2.0, abs=0.01)


def test_resuming_a_file_written_before_peak_overlap_was_recorded(tmp_path):
    part = tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(1.0, output=str(part), checkpoint_interval=1.0)
    with h5py.File(part, "r+") as h5:
        del h5["timeseries/peak_overlap"]
    assert np.isnan(pysed.open(part).summary()["peak_overlap"])
    summary = pysed.resume(str(part)).run(2.0, checkpoint_interval=1.0)
    with h5py.File(part, "r") as h5:
        peak = h5["timeseries/peak_overlap"][()]
        assert h5["timeseries/time"].shape == peak.shape == (4,)
    assert np.all(np.isnan(peak[:2])) and np.all(peak[2:] > 0)
    assert summary["peak_overlap"] == peak[2:].max() == pysed.open(part).summary()["peak_overlap"]


def test_from_checkpoint_starts_a_new_run_from_the_state_and_leaves_the_file_alone(tmp_path):
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(3.0, output=str(whole), checkpoint_interval=3.0)
    pysed.Simulation(small_scene(), threads=1).run(2.0, output=str(part), checkpoint_interval=2.0)
    before = part.read_bytes()
    branch = pysed.from_checkpoint(str(part), threads=2)
    assert branch.time == pytest.approx(2.0, abs=2 * branch.time_step) and branch.options.threads == 2
    branch.run(3.0, output=str(tmp_path / "branch.h5"), checkpoint_interval=3.0)
    assert part.read_bytes() == before  # only read
    with h5py.File(whole, "r") as a, h5py.File(tmp_path / "branch.h5", "r") as b:
        for name in ("x", "vx", "wz"):  # the same state, continued: the same trajectory
            assert a["checkpoint/grains"][name][()].tobytes() == b["checkpoint/grains"][name][()].tobytes(), name
    other = pysed.from_checkpoint(str(part), simulation={"skin": 0.35})
    assert other.options.skin == 0.35 and other.time == pytest.approx(2.0, abs=2 * other.time_step)
    with pytest.raises(pysed.ParameterError, match="unknown option 'skinn'"):
        pysed.from_checkpoint(str(part), simulation={"skinn": 0.35})
    with pytest.raises(pysed.ParameterError, match="skin"):
        pysed.from_checkpoint(str(part), simulation={"skin": -1.0})
    # nested options as nested dicts; the contact law through contact= (the time step follows it)
    stiff = pysed.from_checkpoint(str(part), simulation={"sleep": {"enabled": True}},
                                  contact={"normal_stiffness": 4 * small_scene().bed.contact.normal_stiffness})
    assert stiff.options.sleep.enabled and stiff.options.contact.normal_stiffness == 4 * 5000.0
    assert stiff.time_step < 0.6 * branch.time_step and stiff.grains.x.tobytes() == other.grains.x.tobytes()
    # simulation.contact would be replaced by the scene's bed.contact: refused, not ignored
    with pytest.raises(pysed.ParameterError, match=r"simulation.contact is not used by a scene .*contact=\{"):
        pysed.from_checkpoint(str(part), simulation={"contact": {"normal_stiffness": 4e4}})
    with pytest.raises(pysed.ParameterError, match="contact: unknown option 'stiffness'"):
        pysed.from_checkpoint(str(part), contact={"stiffness": 4e4})


def test_from_checkpoint_starts_another_flow_from_a_developed_state(tmp_path):
    part = tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(2.0, output=str(part), checkpoint_interval=2.0)
    faster = pysed.from_checkpoint(str(part), fluid={"shields": 0.8})
    assert faster.scene.fluid.shields == 0.8 and faster.fluid.options.shields == 0.8
    assert faster.time == pytest.approx(2.0, abs=2 * faster.time_step)
    out = tmp_path / "faster.h5"
    faster.run(3.0, output=str(out), sample_interval=0.5, checkpoint_interval=1.0)
    with h5py.File(out, "r") as h5:
        # the fluid is driven by the new u*: far above the grains the stress its velocity profile
        # carries, nu du/dz + (l du/dz)^2, is rho_f u*^2 of Shields 0.8 (the old flow's u* would give
        # 0.5 / 0.8 of it)
        z = h5["profiles/z"][()]
        above = z > h5["timeseries/bed_surface"][-1] + 20.0
        carried = h5["profiles/tau_viscous"][-1] + h5["profiles/tau_turbulent"][-1]
        np.testing.assert_allclose(carried[above], 1.0, rtol=0.02)
        started = json.loads(h5.attrs["started_from"])
        assert started["file"] == str(part) and started["time"] == pytest.approx(2.0, abs=2 * faster.time_step)
        assert runfile.scene_from_json(started["scene"]).fluid.shields == 0.5
        assert runfile.scene_from_json(h5.attrs["scene"]).fluid.shields == 0.8
    # resuming it goes on with its own record; a run started from a bed has none
    pysed.resume(str(out)).run(3.5)
    with h5py.File(out, "r") as h5, h5py.File(part, "r") as plain:
        assert json.loads(h5.attrs["started_from"]) == started and "started_from" not in plain.attrs
    # the grid stays the checkpoint's; unknown fields, a scene without fluid and contacts too soft for
    # the new flow are refused before anything runs
    with pytest.raises(pysed.ParameterError, match=r"fluid.height: the fluid's grid cannot change from a checkpoint"):
        pysed.from_checkpoint(str(part), fluid={"height": 100.0})
    with pytest.raises(pysed.ParameterError, match="fluid: unknown option 'shield'"):
        pysed.from_checkpoint(str(part), fluid={"shield": 0.8})
    with pytest.raises(pysed.ParameterError, match=r"fluid.shields = -1 is invalid"):
        pysed.from_checkpoint(str(part), fluid={"shields": -1.0})
    with pytest.raises(pysed.ParameterError, match=r"normal_stiffness = 5000 is too soft for this scene"):
        pysed.from_checkpoint(str(part), fluid={"shields": 200.0})
    with pytest.raises(pysed.ParameterError, match=r"fluid = 0.8 is invalid: expected a dict of options, got float"):
        pysed.from_checkpoint(str(part), fluid=0.8)


def test_from_checkpoint_takes_a_whole_scene_on_the_same_bed_and_grid(tmp_path):
    part = tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(2.0, output=str(part), checkpoint_interval=2.0)
    target = scenes.paper_water(0.8, bed={"thickness": 3.0, "contact": {"normal_stiffness": 2e4}},
                                domain={"length_x": 12.0})
    sim = pysed.from_checkpoint(str(part), scene=target)
    assert sim.scene.fluid.shields == 0.8 and sim.options.contact.normal_stiffness == 2e4
    # the step follows the scene's contacts: dt ~ t_c ~ k_n^(-1/2) (the dashpot shifts it a little)
    assert sim.time_step == pytest.approx(pysed.from_checkpoint(str(part)).time_step / 2, rel=0.01)
    assert sim.grains.x.tobytes() == pysed.from_checkpoint(str(part)).grains.x.tobytes()  # the checkpoint's state
    out = tmp_path / "target.h5"
    sim.run(3.0, output=str(out), sample_interval=0.5, checkpoint_interval=1.0)
    with h5py.File(out, "r") as h5, h5py.File(part, "r") as source:
        assert runfile.scene_to_json(runfile.scene_from_json(h5.attrs["scene"])) == runfile.scene_to_json(target)
        assert json.loads(h5.attrs["started_from"])["time"] == pytest.approx(2.0, abs=1e-2)
        # its wall time is its own (half a unit at the first sample, against the source's two units)
        assert h5["timeseries/wall_seconds"][0] < source["checkpoint"].attrs["wall_seconds"]
    # another bed, another fluid grid, or both ways of changing the scene at once are refused by name
    thick = scenes.paper_water(0.8, bed={"thickness": 4.0}, domain={"length_x": 12.0})
    with pytest.raises(pysed.ParameterError, match=r"scene: bed.thickness = 4.0 differs from the checkpoint's 3.0"):
        pysed.from_checkpoint(str(part), scene=thick)
    fine = scenes.paper_water(0.8, bed={"thickness": 3.0}, domain={"length_x": 12.0}, fluid={"dz": 0.05})
    with pytest.raises(pysed.ParameterError, match=r"scene: fluid.dz = 0.05 differs from the checkpoint's"):
        pysed.from_checkpoint(str(part), scene=fine)
    with pytest.raises(pysed.ParameterError, match="give either scene or simulation/contact/fluid changes"):
        pysed.from_checkpoint(str(part), scene=target, fluid={"shields": 0.8})
    with pytest.raises(pysed.ParameterError, match=r"scene = \{'shields': 0.8\} is invalid: expected a pysed Scene, got dict"):
        pysed.from_checkpoint(str(part), scene={"shields": 0.8})


@pytest.mark.parametrize("fluid", [{}, {"column": "transient", "averaging_time": 0.5}])
def test_a_restarted_clock_changes_no_physics(tmp_path, fluid):
    # (with the transient column and an averaging window the fluid's own clocks are read: its
    # column's time and the window's start must move with the run's)
    part = tmp_path / "part.h5"
    pysed.Simulation(small_scene(fluid=fluid), threads=1).run(2.0, output=str(part), checkpoint_interval=2.0)
    on, restarted = pysed.from_checkpoint(str(part)), pysed.from_checkpoint(str(part), restart_clock=True)
    assert restarted.time == 0.0 and restarted.steps == 0 and on.time == pytest.approx(2.0, abs=0.01)
    on.step(400), restarted.step(400)  # the fluid's clocks shifted with the run's: the same motion
    assert on.time - restarted.time == pytest.approx(2.0, abs=0.01) and restarted.steps == 400
    for name in ("x", "z", "vx"):
        np.testing.assert_allclose(getattr(restarted.grains, name), getattr(on.grains, name), rtol=0, atol=1e-9)
    np.testing.assert_allclose(restarted.fluid.u, on.fluid.u, rtol=1e-9)
    with pytest.raises(pysed.ParameterError, match="restart_clock = 1 has the wrong type"):
        pysed.from_checkpoint(str(part), restart_clock=1)


def test_until_converged_stops_at_the_requested_error(tmp_path):
    sim = pysed.Simulation(small_scene(), threads=2)
    # (the transient of this small bed lasts 40 to 70 sqrt(d/g), depending on its realisation)
    s = sim.run("converged", rtol=0.3, min_time=3.0, max_time=150.0, sample_interval=0.25)
    assert s["converged"] and s["time"] < 150.0
    assert s["q_sat_stderr"] / s["q_sat"] < 0.3


def test_bad_run_arguments():
    sim = pysed.Simulation(small_scene())
    with pytest.raises(pysed.ParameterError, match="until = 'forever'"):
        sim.run("forever")
    with pytest.raises(pysed.ParameterError, match="sample_interval = 0"):
        sim.run(1.0, sample_interval=0)
    with pytest.raises(pysed.ParameterError, match="quantity = 'q'"):
        sim.run(1.0, quantity="q")


# The installed console script (``python -m pysed.cli`` from the repository root would import the
# source tree, which has no compiled _core).
PYSED = os.path.join(os.path.dirname(sys.executable), "pysed")


def _cli(*args, **kw):
    return subprocess.run([PYSED, *args], capture_output=True, text=True, **kw)


def test_cli_run_info_resume_and_scene_file(tmp_path):
    out = tmp_path / "cli.h5"
    r = _cli("run", "--preset", "paper-water", "--shields", "0.5", "--set", "bed.thickness=3",
             "--domain.length_x", "12", "--fluid.dz=0.2", "--until", "2", "--checkpoint-interval", "1", "-q",
             "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "Q =" in r.stdout
    info = json.loads(_cli("info", str(out), "--json").stdout)
    for key in ("q_sat", "q_sat_stderr", "n", "ubar", "shields", "density_ratio", "grain_reynolds", "time", "steps",
                "wall_seconds"):
        assert key in info
    assert info["shields"] == 0.5 and info["density_ratio"] == 2.0
    scene = pysed.open(out).scene
    assert scene.fluid.dz == 0.2 and scene.bed.domain.length_x == 12.0 and scene.bed.thickness == 3.0
    r = _cli("resume", str(out), "--until", "3", "-q")
    assert r.returncode == 0, r.stderr
    assert json.loads(_cli("info", str(out), "--json").stdout)["time"] == pytest.approx(3.0, abs=0.01)
    toml = tmp_path / "scene.toml"
    toml.write_text('preset = "paper-water"\nshields = 0.4\n[bed]\nthickness = 3.0\n[domain]\nlength_x = 12.0\n')
    r = _cli("run", str(toml), "--until", "1", "-q", "-o", str(tmp_path / "toml.h5"))
    assert r.returncode == 0, r.stderr
    assert pysed.open(tmp_path / "toml.h5").scene.fluid.shields == 0.4
    r = _cli("run", "--preset", "paper-mud", "--shields", "0.3", "-o", str(tmp_path / "x.h5"))
    assert r.returncode == 2 and "'paper-water'" in r.stderr
    r = _cli("plot", str(out), "-o", str(tmp_path))
    assert r.returncode == 0
    for kind in ("summary", "timeseries", "profiles"):
        assert os.path.getsize(tmp_path / f"cli-{kind}.png") > 10000
    assert "paper-air" in _cli("scenes").stdout


def _wait_for_checkpoint(path, proc, timeout=300):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if proc.poll() is not None:
            raise AssertionError(proc.stderr.read())
        try:
            with h5py.File(path, "r", locking=False) as h5:
                if "checkpoint" in h5 and h5["checkpoint"].attrs["time"] >= 1.0:
                    return
        except Exception:  # the writer may be mid-flush: try again
            pass
        time.sleep(0.5)
    raise AssertionError("no checkpoint appeared")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_interrupted_and_killed_runs_stay_readable_and_resume(tmp_path, sig):
    """Ctrl-C and SIGTERM (a batch scheduler's time limit) checkpoint at the end of the sample and
    stop (exit 130, 143); SIGKILL leaves the last regular checkpoint. Each resumes bit for bit."""
    out = tmp_path / "long.h5"
    proc = subprocess.Popen([PYSED, "run", "--preset", "paper-water", "--shields", "0.5",
                             "--set", "bed.thickness=3", "--set", "domain.length_x=12", "--until", "1000",
                             "--checkpoint-interval", "1", "-q", "-o", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **interruptible())
    try:
        _wait_for_checkpoint(out, proc)
        proc.send_signal(sig)
        stdout, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    if sig != signal.SIGKILL:
        assert proc.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[sig]
        assert "pysed resume" in stdout and ("(SIGTERM)" in stdout) == (sig == signal.SIGTERM)
        assert pysed.open(out).attrs["status"] == "interrupted"
    result = pysed.open(out)  # readable
    t = result.checkpoint_time
    assert t >= 1.0
    sim = pysed.resume(str(out))
    assert sim.time == t
    sim.run(t + 1.0)
    assert pysed.open(out).summary()["time"] == pytest.approx(t + 1.0, abs=2 * sim.time_step)
    # the interrupted-and-resumed run is the uninterrupted one, bit for bit
    reference = tmp_path / "reference.h5"
    pysed.Simulation(pysed.scenes.paper_water(0.5, bed={"thickness": 3.0}, domain={"length_x": 12.0}),
                     threads=2).run(t + 1.0, output=str(reference), checkpoint_interval=1.0)
    with h5py.File(out, "r") as a, h5py.File(reference, "r") as b:
        assert a["timeseries/q_sat"][()].tobytes() == b["timeseries/q_sat"][()].tobytes()
        for name in a["checkpoint/grains"]:
            assert a["checkpoint/grains"][name][()].tobytes() == b["checkpoint/grains"][name][()].tobytes(), name


def test_a_second_interrupt_in_the_middle_of_a_sample_leaves_the_last_checkpoint(tmp_path, monkeypatch):
    # a second Ctrl-C stops at once, wherever the run is: here in the middle of writing the sample
    # after a checkpoint (its time row written, the others not). No checkpoint is written at that
    # state (it is no sample's, and the series are ragged): the last one stays, and the resumed run
    # is the uninterrupted one, bit for bit
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(4.0, output=str(whole), checkpoint_interval=1.0)
    sample = runfile.RunFile.sample

    def interrupted_sample(self, values, profiles):
        if values["time"] > 2.2:
            self._append(self.h5["timeseries/time"], values["time"])
            raise KeyboardInterrupt
        sample(self, values, profiles)
    monkeypatch.setattr(runfile.RunFile, "sample", interrupted_sample)
    with pytest.raises(KeyboardInterrupt):
        pysed.Simulation(small_scene(), threads=1).run(4.0, output=str(part), checkpoint_interval=1.0)
    monkeypatch.undo()
    attrs, t = runfile.resume_info(part)
    assert attrs["status"] == "interrupted" and t == pytest.approx(2.0, abs=0.01)
    resumed = pysed.resume(str(part))
    resumed.run(4.0, checkpoint_interval=1.0)
    assert_same_run(whole, part)


def test_a_run_without_fluid_writes_no_nan(tmp_path):
    scene = pysed.Scene(preset="paper-water", shields=0.3, bed={"thickness": 3.0}, domain={"length_x": 12.0},
                        with_fluid=False)
    sim = pysed.Simulation(scene)
    assert sim.fluid is None
    sim.run(1.0, output=str(tmp_path / "dry.h5"))
    with h5py.File(tmp_path / "dry.h5", "r") as h5:
        for name, ds in h5["timeseries"].items():
            assert np.all(np.isfinite(ds[()])), name
        # the bed surface from the grains: near the top of the 3 d bed
        assert 1.0 < h5["timeseries/bed_surface"][-1] < 6.0


def test_a_run_carried_to_another_machine_resumes_bit_identically(tmp_path, monkeypatch):
    """A run not finished is carried (pysed.carry.carry; a sweep's in-progress/, a validation case's
    record): the run
    file up to its checkpoint, compressed, without snapshots, the initial bed or what was written
    after the checkpoint (a kill between a sample and the next checkpoint), with a few of its
    profiles. Resumed from the carried file, the run is bit-identical to one never stopped."""
    from pysed import carry
    from pysed.validation import record
    monkeypatch.setattr(carry, "CARRIED_PROFILES", 2)
    whole, part, carried = tmp_path / "whole.h5", tmp_path / "part.h5", tmp_path / "carried" / "part.h5"
    pysed.Simulation(small_scene(), threads=1).run(4.0, output=str(whole), checkpoint_interval=1.0)
    sim = pysed.Simulation(small_scene(), threads=1)
    summary = sim.run(4.0, output=str(part), checkpoint_interval=1.0, snapshot_interval=0.5,
                      stop=lambda: sim.time >= 2.0 - 1e-9)
    assert summary["status"] == "interrupted"
    with h5py.File(part, "r+") as h5:  # a sample written after the checkpoint, then a kill
        t_checkpoint = float(h5["checkpoint"].attrs["time"])
        for name, ds in h5["timeseries"].items():
            ds.resize(ds.shape[0] + 1, axis=0)
            ds[-1] = t_checkpoint + 0.5 if name == "time" else 7.0
        n_samples = h5["timeseries/time"].shape[0]
        assert h5["particles/all/position/value"].shape[0] >= 4
    assert carry.carry(str(part), str(carried)) == t_checkpoint
    with h5py.File(carried, "r") as h5:
        assert h5.attrs["status"] == "interrupted" and "on " in h5.attrs["carried_from"]
        assert h5["timeseries/time"].shape[0] == n_samples - 1 and h5["timeseries/time"][-1] == t_checkpoint
        assert h5["particles/all/position/value"].shape[0] == 0 and h5["timeseries/time"].maxshape == (None,)
        assert float(h5["checkpoint"].attrs["time"]) == t_checkpoint
        # two profiles kept: the first and the last up to the checkpoint, as written
        with h5py.File(part, "r") as src:
            n = int((src["profiles/time"][()] <= t_checkpoint + 1e-12).sum())
            assert n >= 4 and list(h5["profiles/time"][()]) == [src["profiles/time"][0], src["profiles/time"][n - 1]]
            assert np.array_equal(h5["profiles/u"][1], src["profiles/u"][n - 1])
        assert h5["profiles"].attrs["carried"].startswith(f"2 of the {n} profiles up to t = ")
        # the bed's grains are the checkpoint's (links, not a copy)
        assert h5["bed/grains/x"].id == h5["checkpoint/grains/x"].id and "not the initial bed" in h5["bed"].attrs["grains"]
    assert carried.stat().st_size < part.stat().st_size
    # a validation case whose record holds only this carried point seeds its runs folder with it
    kept = tmp_path / "results" / "full" / "case" / record.IN_PROGRESS
    kept.mkdir(parents=True)
    shutil.copy2(carried, kept / "part.h5")
    assert record.seed(str(tmp_path / "results"), "full", "case", str(tmp_path / "runs")) == 1
    assert (tmp_path / "runs" / "points" / "part.h5").exists()
    assert record.seed(str(tmp_path / "results"), "full", "case", str(tmp_path / "runs")) == 0  # there already
    resumed = pysed.resume(str(carried), threads=1)
    resumed.run(4.0, checkpoint_interval=1.0)
    assert_same_run(whole, carried)
    with h5py.File(carried, "r") as b:
        assert b.attrs["status"] == "finished"
    # its digest averages the profiles kept and those written since, and says so
    digested = record.digest(str(carried), str(tmp_path / "digest.h5"))
    with h5py.File(digested, "r") as h5:
        assert "2 of the" in h5["profiles"].attrs["averaged_over"]
    # nothing to carry: a finished run, a file without a checkpoint
    with pytest.raises(pysed.IoError, match="no checkpoint of an unfinished run"):
        carry.carry(str(whole), str(tmp_path / "x.h5"))
