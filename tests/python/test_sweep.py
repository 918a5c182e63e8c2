"""Parameter sweeps on Dask distributed: a 2-worker LocalCluster, failures recorded, a killed worker,
an interrupted and resumed sweep, the gathered xarray Dataset and the flux-curve plot."""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import h5py
import numpy as np
import pytest
from conftest import interruptible, one_finished_one_in_flight, tear_after_checkpoint

import pysed
from pysed import scenes, sweeps

distributed = pytest.importorskip("distributed")

BASE = {"preset": "paper-water", "size": "small", "domain": {"length_x": 10.0}, "bed": {"thickness": 3.0}}


def direct_summary(params, until, tmp_path, **run):
    """The same point run directly, without the sweep machinery (one thread, as in a sweep)."""
    spec = sweeps.point_spec(BASE, params)
    spec.setdefault("simulation", {})["threads"] = 1
    spec.setdefault("bed", {})["threads"] = 1
    out = tmp_path / f"direct-{sweeps.point_name(params)}.h5"
    pysed.Simulation(scenes.from_spec(spec)).run(until, output=str(out), **run)
    return pysed.open(out).summary()


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_expand_points_and_names():
    spec = {"scene": BASE, "grid": {"shields": [0.2, 0.3], "seed": [1, 2, 3]}}
    points = sweeps.expand(spec)
    assert len(points) == 6 and points[0] == {"shields": 0.2, "seed": 1} and points[-1] == {"shields": 0.3, "seed": 3}
    both = sweeps.expand({"scene": BASE, "points": [{"fluid.density_ratio": 2.0}, {"fluid.density_ratio": 10.0}],
                          "grid": {"shields": [0.2, 0.3]}})
    assert both[1] == {"fluid.density_ratio": 2.0, "shields": 0.3} and len(both) == 4
    spec = sweeps.point_spec(BASE, {"seed": 7, "fluid.closure.gamma": 0.25, "contact.friction": 0.3, "shields": 0.5})
    assert spec["bed"] == {"thickness": 3.0, "seed": 7} and spec["fluid"] == {"closure": {"gamma": 0.25}}
    assert spec["contact"] == {"friction": 0.3} and spec["shields"] == 0.5
    scene = scenes.from_spec(spec)
    assert scene.bed.seed == 7 and scene.bed.contact.friction == 0.3 and scene.fluid.closure.gamma == 0.25
    assert BASE["bed"] == {"thickness": 3.0}  # the base is not changed
    assert sweeps.point_name({"shields": 0.3, "seed": 2}) == "seed-2__shields-0.3"
    assert len(sweeps.point_name({f"fluid.p{k}": 0.123456789 for k in range(20)})) <= 120


def test_a_stored_scene_without_a_newer_option_is_the_same_scene():
    """Results written before an option existed stay valid (the option takes its default); a stored
    value that differs, or a scene this version cannot read, is another scene."""
    from pysed.runfile import scene_to_json
    from pysed.sweeps import same_scene
    current = scene_to_json(pysed.scenes.preset("paper-water", shields=0.3, size="small"))
    older = json.loads(current)
    assert older["simulation"].pop("neighbour_rebuild") == "moved"
    assert same_scene(json.dumps(older, sort_keys=True), current)
    assert same_scene(current, current) and not same_scene(None, current)
    assert not same_scene(json.dumps({**older, "simulation": {**older["simulation"], "skin": 0.7}}), current)
    assert not same_scene(json.dumps({**older, "simulation": {**older["simulation"], "skinn": 0.2}}), current)
    assert not same_scene("not json", current)
    # the thread counts do not change results (bit for bit): a point run on 2 threads is kept for 1
    two = json.loads(current)
    two["simulation"]["threads"] = two["bed"]["threads"] = 2
    assert same_scene(json.dumps(two, sort_keys=True), current)
    del older["simulation"]["threads"]
    assert same_scene(json.dumps(older, sort_keys=True), current)


@pytest.mark.parametrize("spec, message", [
    ({"scene": BASE}, "no points"),
    ({"scene": BASE, "grid": {"shields": []}}, "grid.shields"),
    ({"scene": BASE, "grid": {"shields": 0.3}}, "grid.shields = 0.3"),
    ({"scene": BASE, "grid": {"shields": [0.3]}, "run": {"untill": 3}}, "untill"),
    ({"scene": BASE, "grids": {"shields": [0.3]}}, "grids"),
])
def test_bad_sweep_specifications(spec, message, tmp_path):
    with pytest.raises(pysed.ParameterError, match=message):
        pysed.sweep(spec, output=str(tmp_path / "s"), progress=False)


def test_two_workers_results_failures_and_skip(client, tmp_path):
    out = tmp_path / "sweep"
    # Shields 90: a valid scene whose run is refused when it is built (its contacts too soft for
    # impacts at 3 u*), on the worker: a failed point, data, while the others run (an invalid scene,
    # Shields -1, is refused before any point runs: test_bad_input)
    spec = {"scene": BASE, "grid": {"shields": [0.2, 0.4, 90.0], "seed": [1, 2]},
            "run": {"until": 3.0, "sample_interval": 0.5}}
    ds = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert ds["q_sat"].dims == ("shields", "seed") and ds["q_sat"].shape == (3, 2)
    status = ds["status"].values
    assert (status[:2] == "finished").all() and (status[2] == "failed").all()
    assert "contact.normal_stiffness = 5000 is too soft" in str(ds["error"].sel(shields=90.0, seed=1).values)
    assert np.isnan(ds["q_sat"].sel(shields=90.0).values).all()
    assert (out / "points" / "seed-1__shields-90.0.error.json").exists()
    # a point of a sweep is the same run as the point run directly: bit-identical measurements
    ref = direct_summary({"shields": 0.4, "seed": 2}, 3.0, tmp_path, sample_interval=0.5)
    assert ds["q_sat"].sel(shields=0.4, seed=2).item() == ref["q_sat"]
    assert ds["n"].sel(shields=0.4, seed=2).item() == ref["n"]
    # the seeds are an ensemble: different beds, different fluxes
    assert ds["q_sat"].sel(shields=0.4, seed=1).item() != ds["q_sat"].sel(shields=0.4, seed=2).item()
    saved = pysed.open_sweep(out)
    assert saved["q_sat"].equals(ds["q_sat"]) and list(saved["status"].values.ravel()) == list(status.ravel())
    manifest = json.loads((out / "sweep.json").read_text())
    assert {p["status"] for p in manifest["points"]} == {"finished", "failed"}
    # running it again skips every finished point (files untouched) and retries only the failed ones
    mtimes = {p: os.stat(p).st_mtime_ns for p in (out / "points").glob("*.h5")}
    again = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert {p: os.stat(p).st_mtime_ns for p in (out / "points").glob("*.h5")} == mtimes
    manifest = json.loads((out / "sweep.json").read_text())
    assert sorted(p["action"] for p in manifest["points"] if p["status"] == "finished") == ["skipped"] * 4
    assert again["q_sat"].equals(ds["q_sat"])
    # a changed scene is rerun, its old file kept aside
    spec["scene"] = {**BASE, "bed": {"thickness": 2.5}}
    spec["grid"] = {"shields": [0.4], "seed": [2]}
    changed = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert (out / "points" / "seed-2__shields-0.4.stale.h5").exists()
    assert changed["q_sat"].item() != ds["q_sat"].sel(shields=0.4, seed=2).item()
    from pysed.plot import plot_sweep
    png = plot_sweep(str(out))
    assert os.path.getsize(png) > 10000


def test_a_point_that_is_the_same_run_as_another_runs_once(client, tmp_path):
    """Two points that are the same run (the same resolved scene and run options: here the second
    sets paper-water's own density ratio) run once: the second waits for the first and copies its
    file, bit for bit, or takes over its failure; a point that differs runs."""
    spec = {"scene": BASE, "points": [{"shields": 0.4}, {"shields": 0.4, "fluid.density_ratio": 2.0},
                                      {"shields": 0.4, "fluid.density_ratio": 2.5},
                                      {"shields": 90.0}, {"shields": 90.0, "fluid.density_ratio": 2.0}],
            "run": {"until": 2.0, "sample_interval": 0.5}}
    same = [sweeps.point_identity(sweeps.point_spec(BASE, p), spec["run"]) for p in spec["points"]]
    assert same[0] == same[1] != same[2] and same[3] == same[4] != same[0]
    assert sweeps.point_identity(sweeps.point_spec(BASE, {"shields": 0.4}), {"until": 3.0}) != same[0]
    assert sweeps.point_identity(sweeps.point_spec(BASE, {"shields": 0.4}), {**spec["run"], "threads": 2,
                                                                               "checkpoint_interval": 1.0}) == same[0]
    out = tmp_path / "sweep"
    ds = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    actions = {p["name"]: p["action"] for p in json.loads((out / "sweep.json").read_text())["points"]}
    first, twin, other = (out / "points" / f"{sweeps.point_name(p)}.h5" for p in spec["points"][:3])
    assert actions[twin.stem].startswith(f"copied from {first}") and actions[other.stem] == "run"
    with h5py.File(first, "r") as a, h5py.File(twin, "r") as b, h5py.File(other, "r") as c:
        assert "copied_from" not in a.attrs and b.attrs["copied_from"] == str(first)
        assert np.array_equal(a["timeseries/q_sat"][()], b["timeseries/q_sat"][()])
        assert not np.array_equal(a["timeseries/q_sat"][()], c["timeseries/q_sat"][()])
    q = ds["q_sat"].values
    assert q[0] == q[1] != q[2]
    status, error = list(ds["status"].values), list(ds["error"].values)
    assert status[3:] == ["failed", "failed"] and error[3] == error[4] and "too soft" in error[4]
    # the copy is a finished point of its own: the next run skips it
    mtimes = {p: os.stat(p).st_mtime_ns for p in (out / "points").glob("*.h5")}
    pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert {p: os.stat(p).st_mtime_ns for p in (out / "points").glob("*.h5")} == mtimes


def stand_in_cluster(monkeypatch, submit):
    """The sweep's cluster replaced by a client whose submit is ``submit`` (nothing runs)."""
    class Client:
        pass
    client = Client()
    client.submit = submit

    class Connection:
        def __init__(self, scheduler, workers):
            self.client = client

        def close(self):
            pass
    monkeypatch.setattr(sweeps, "_Connection", Connection)


def test_points_go_to_dask_resumable_ones_first_then_in_the_sweep_s_order(tmp_path, monkeypatch):
    """Each point gets its own Dask priority (Dask does not keep the order of equal ones): a point
    with a run to resume first, then the sweep's order; all below the sweep's own priority and above
    the next sweep's."""
    spec = {"scene": BASE, "grid": {"shields": [0.3, 0.4, 0.5]}, "run": {"until": 2.0, "sample_interval": 0.5}}
    out = tmp_path / "sweep"
    (out / "points").mkdir(parents=True)
    scene = sweeps.point_spec(BASE, {"shields": 0.5})
    scene.setdefault("simulation", {})["threads"] = 1
    scene.setdefault("bed", {})["threads"] = 1
    pysed.Simulation(scenes.from_spec(scene)).run(0.5, output=str(out / "points" / "shields-0.5.h5"),
                                                  sample_interval=0.25, checkpoint_interval=0.25)
    sent = []

    def submit(fn, name, *args, key, pure, priority):
        sent.append((fn.__name__, name, priority))
        return object()
    stand_in_cluster(monkeypatch, submit)
    job = sweeps._SweepJob(spec, output=str(out), progress=False)
    job.submit(None, priority=-1)
    top = -sweeps.POINT_PRIORITIES
    assert sent == [("run_point", "shields-0.5", top), ("run_point", "shields-0.3", top - 1),
                    ("run_point", "shields-0.4", top - 2)]
    assert min(p for *_, p in sent) > -2 * sweeps.POINT_PRIORITIES  # above the next sweep's (priority -2)


def test_summaries_stand_for_deleted_run_files_and_a_longer_run_extends_a_point(client, tmp_path):
    out = tmp_path / "sweep"
    spec = {"scene": BASE, "grid": {"shields": [0.4], "seed": [1, 2]}, "run": {"until": 2.0, "sample_interval": 0.5}}
    ds = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    points = out / "points"
    kept = json.loads((points / "seed-1__shields-0.4.summary.json").read_text())
    assert kept["summary"]["status"] == "finished" and kept["run"]["until"] == 2.0 and kept["cpu_seconds"] > 0
    assert kept["summary"]["q_sat"] == ds["q_sat"].sel(shields=0.4, seed=1).item()
    # the time series kept as block means: they give back the mean of the run file's samples over
    # any window of whole blocks (here all of them; and, in blocks of 1, those from t = 1 on)
    series, ts = kept["series"], pysed.open(points / "seed-1__shields-0.4.h5").timeseries
    assert series["block"] == sweeps.SERIES_BLOCK and sum(series["samples"]) == len(ts["time"])
    for blocks, start in ((series, 0.0), (sweeps.block_series(ts, 1.0), 1.0)):
        sel = [k for k, b in enumerate(blocks["start"]) if b >= start]
        mean = sum(blocks["q_sat"][k] * blocks["samples"][k] for k in sel) / sum(blocks["samples"][k] for k in sel)
        assert mean == pytest.approx(float(np.mean(ts["q_sat"][ts["time"] >= start - 1e-9])), rel=1e-12)
    fine = sweeps.block_series(ts, 0.5)  # blocks of one sample: the samples themselves
    assert fine["q_sat"] == pytest.approx(list(ts["q_sat"]), rel=1e-15) and set(fine["samples"]) == {1}
    for bad in (0.0, -1.0, float("nan"), "10"):
        with pytest.raises(pysed.ParameterError, match="block = .* must be a finite number > 0"):
            sweeps.block_series(ts, bad)
    # the run files deleted (a sweep kept in version control without them): nothing is rerun
    for f in points.glob("*.h5"):
        f.unlink()
    again = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert not list(points.glob("*.h5"))
    assert again["q_sat"].equals(ds["q_sat"]) and again["n_stderr"].equals(ds["n_stderr"])
    manifest = json.loads((out / "sweep.json").read_text())
    assert [p["action"] for p in manifest["points"]] == ["skipped", "skipped"]
    # a summary of another scene does not stand for this one
    spec_b = {**spec, "scene": {**BASE, "bed": {"thickness": 2.5}}, "grid": {"shields": [0.4], "seed": [1]}}
    other = pysed.sweep(spec_b, output=str(out), scheduler=client, progress=False)
    assert (points / "seed-1__shields-0.4.h5").exists() and other["q_sat"].item() != ds["q_sat"].sel(seed=1).item()
    # asking for a longer run extends a finished point from its checkpoint: the same as running
    # that long at once (bit-identical measurements)
    longer = {**spec_b, "run": {"until": 3.0, "sample_interval": 0.5}}
    ext = pysed.sweep(longer, output=str(out), scheduler=client, progress=False)
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["points"][0]["action"].startswith("resumed at t = 2")
    whole = pysed.sweep(longer, output=str(tmp_path / "whole"), scheduler=client, progress=False)
    assert ext["q_sat"].item() == whole["q_sat"].item() and ext["time"].item() == pytest.approx(3.0, abs=0.01)


def test_a_point_lost_with_its_workers_says_so_and_so_does_a_point_that_waited_on_it(tmp_path, monkeypatch):
    """Dask's KilledWorker (every worker that ran a task died) reaches the point whose run it was and
    each point that waited on it (a start point's dependants, a same-run twin's copies), which Dask
    fails without running: the first is recorded as lost with its checkpoint kept, the others as not
    started because of it, and the next run of the sweep runs all of them again."""
    from distributed.scheduler import KilledWorker
    spec = {"scene": BASE, "grid": {"shields": [0.3, 0.4]}, "run": {"until": 2.0, "sample_interval": 0.5}}
    out = tmp_path / "sweep"
    futures = []

    class Worker:
        address = "tcp://127.0.0.1:40000"

    class Future:
        def __init__(self, key):
            self.key = key

        def result(self):  # the first point's workers died: Dask fails both with its KilledWorker
            raise KilledWorker(futures[0].key, Worker(), 3)

    def submit(fn, name, *args, key, pure, priority):
        futures.append(Future(key))
        return futures[-1]
    stand_in_cluster(monkeypatch, submit)
    job = sweeps._SweepJob(spec, output=str(out), progress=False)
    job.submit(None)
    assert [job.futures[f] for f in futures] == ["shields-0.3", "shields-0.4"]
    assert [job.task_names[f.key] for f in futures] == ["shields-0.3", "shields-0.4"]
    for fut in futures:
        job._collect(fut)
    manifest = {p["name"]: p for p in json.loads((out / "sweep.json").read_text())["points"]}
    lost, waited = manifest["shields-0.3"], manifest["shields-0.4"]
    assert lost["status"] == waited["status"] == "failed"
    assert lost["error"].startswith("KilledWorker: ") and "4 different workers" in lost["error"]
    assert lost["action"].startswith("lost: 4 workers died running it") and "resumes it" in lost["action"]
    assert waited["action"].startswith("not started: it waited on point shields-0.3, which was lost")
    # any other failure of the future itself stays a plain "lost"
    assert sweeps.lost_action(OSError("connection reset"), "shields-0.3", job.task_names) == "lost"
    # neither counts as done: the next run sends both again
    assert [name for name, _ in sweeps._SweepJob(spec, output=str(out), progress=False).todo] == [
        "shields-0.3", "shields-0.4"]


def test_a_sweep_s_results_so_far_are_read_without_running_or_writing_anything(client, tmp_path):
    """pysed.sweeps.results, for an interim look at a long sweep: each finished point with the
    results the sweep itself gave, a point with a checkpoint to go on from as unfinished at its
    checkpoint's time, the others missing; nothing in the folder written (safe beside the sweep)."""
    spec = {"scene": BASE, "grid": {"shields": [0.3, 0.4, 0.5]}, "run": {"until": 2.0, "sample_interval": 0.5}}
    out = tmp_path / "sweep"
    done = pysed.sweep(dict(spec, grid={"shields": [0.3]}), output=str(out), scheduler=client, progress=False)
    scene = sweeps.point_spec(BASE, {"shields": 0.5})
    scene.setdefault("simulation", {})["threads"] = 1
    scene.setdefault("bed", {})["threads"] = 1
    pysed.Simulation(scenes.from_spec(scene)).run(0.5, output=str(out / "points" / "shields-0.5.h5"),
                                                  sample_interval=0.25, checkpoint_interval=0.25)
    before = {p: os.stat(p).st_mtime_ns for p in out.rglob("*")}
    ds = sweeps.results(spec, output=str(out))
    assert {p: os.stat(p).st_mtime_ns for p in out.rglob("*")} == before
    assert list(ds["status"].values) == ["finished", "missing", "unfinished"]
    first = ds.sel(shields=0.3)
    assert first["q_sat"].item() == done.sel(shields=0.3)["q_sat"].item()
    assert first["time"].item() >= 2.0
    assert abs(ds.sel(shields=0.5)["time"].item() - 0.5) < 0.01
    assert np.isnan(ds.sel(shields=0.5)["q_sat"].item()) and np.isnan(ds.sel(shields=0.4)["q_sat"].item())


def test_a_killed_worker_does_not_lose_its_point(client, tmp_path):
    out = tmp_path / "sweep"
    # two long points (checkpointed every 2 sqrt(d/g)) and two short ones
    spec = {"scene": BASE, "grid": {"domain.length_x": [10.0, 30.0], "shields": [0.3, 0.5]},
            "run": {"until": 16.0, "sample_interval": 0.5, "checkpoint_interval": 2.0}}
    killed = []

    def kill_one():
        deadline = time.time() + 120
        while time.time() < deadline and not killed:
            for path in (out / "points").glob("domain.length_x-30.0*.h5"):
                try:
                    with h5py.File(path, "r", locking=False) as h5:
                        ready = "checkpoint" in h5 and h5["checkpoint"].attrs["time"] >= 4.0
                except (OSError, KeyError, RuntimeError):  # read mid-write (no lock): may look torn
                    ready = False
                if ready:
                    # the worker running this point: SIGKILL, no chance to clean up
                    for worker, keys in client.processing().items():
                        if any(path.stem in str(k) for k in keys):
                            pid = client.run(os.getpid, workers=[worker])[worker]
                            os.kill(pid, signal.SIGKILL)
                            killed.append(path.stem)
                            return
            time.sleep(0.05)

    killer = threading.Thread(target=kill_one)
    killer.start()
    ds = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    killer.join()
    assert killed, "no worker was killed: the test did not test anything"
    assert (ds["status"].values == "finished").all(), ds["error"].values
    manifest = {p["name"]: p for p in json.loads((out / "sweep.json").read_text())["points"]}
    assert manifest[killed[0]]["action"].startswith("resumed at t = "), manifest[killed[0]]  # (why, if not)
    params = {"domain.length_x": 30.0, "shields": float(killed[0].rsplit("shields-", 1)[1])}
    ref = direct_summary(params, 16.0, tmp_path, sample_interval=0.5, checkpoint_interval=2.0)
    sel = ds.sel({"domain.length_x": 30.0, "shields": params["shields"]})
    assert sel["q_sat"].item() == ref["q_sat"] and sel["ubar"].item() == ref["ubar"]


def test_a_point_whose_run_file_cannot_be_resumed_is_run_again_and_the_file_kept(client, tmp_path):
    # a run file torn by a hard kill (here: not HDF5 at all) is not deleted: it is kept beside the
    # point as .unresumable.h5, the manifest says why, and the point runs again from the bed
    out = tmp_path / "sweep"
    spec = {"scene": BASE, "points": [{"shields": 0.3}], "run": {"until": 1.0, "sample_interval": 0.5}}
    name = sweeps.point_name({"shields": 0.3})
    (out / "points").mkdir(parents=True)
    (out / "points" / f"{name}.h5").write_bytes(b"torn: not an HDF5 file")
    ds = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert (ds["status"].values == "finished").all(), ds["error"].values
    action = {p["name"]: p for p in json.loads((out / "sweep.json").read_text())["points"]}[name]["action"]
    assert action.startswith("run: its run file could not be resumed (") and f"kept as {name}.unresumable.h5" in action
    assert (out / "points" / f"{name}.unresumable.h5").read_bytes() == b"torn: not an HDF5 file"
    ref = direct_summary({"shields": 0.3}, 1.0, tmp_path, sample_interval=0.5)
    assert ds["q_sat"].values[0] == ref["q_sat"]
    # torn again (and no summary to fall back on): kept beside the first, which stays as it was
    (out / "points" / f"{name}.summary.json").unlink()
    (out / "points" / f"{name}.h5").write_bytes(b"torn again")
    again = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert again["q_sat"].values[0] == ref["q_sat"]
    assert (out / "points" / f"{name}.unresumable.h5").read_bytes() == b"torn: not an HDF5 file"
    assert (out / "points" / f"{name}.unresumable-2.h5").read_bytes() == b"torn again"
    # nothing to carry: the point finished, and the kept file is not a point in progress
    assert pysed.sweeps.keep(str(out)) == 0


def test_a_point_whose_samples_after_its_checkpoint_are_torn_goes_on_from_the_checkpoint(client, tmp_path):
    # a kill in the middle of a sample's flush (the likely cause of the killed-worker test's one
    # failure, when such a file was run again from the bed): the sweep decides from the file's
    # attributes and checkpoint alone and resumes, and the point is the same as one run at once
    out = tmp_path / "sweep"
    spec = {"scene": BASE, "points": [{"shields": 0.3}], "run": {"until": 1.0, "sample_interval": 0.5}}
    pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    name = sweeps.point_name({"shields": 0.3})
    t = tear_after_checkpoint(out / "points" / f"{name}.h5")
    longer = {**spec, "run": {"until": 2.0, "sample_interval": 0.5}}
    ds = pysed.sweep(longer, output=str(out), scheduler=client, progress=False)
    record = {p["name"]: p for p in json.loads((out / "sweep.json").read_text())["points"]}[name]
    assert record["action"] == f"resumed at t = {t:g}", record
    ref = direct_summary({"shields": 0.3}, 2.0, tmp_path, sample_interval=0.5)
    assert ds["q_sat"].values[0] == ref["q_sat"] and ds["ubar"].values[0] == ref["ubar"]


def test_a_point_whose_run_file_another_process_writes_fails_and_leaves_the_file_alone(client, tmp_path):
    # a scheduler that takes a slow worker for a dead one may run its task again while the first
    # still writes the file: the second neither renames the file nor runs the point from the bed
    out = tmp_path / "sweep"
    spec = {"scene": BASE, "points": [{"shields": 0.3}], "run": {"until": 1.0, "sample_interval": 0.5}}
    pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    path = out / "points" / f"{sweeps.point_name({'shields': 0.3})}.h5"
    before = path.read_bytes()
    longer = {**spec, "run": {"until": 2.0, "sample_interval": 0.5}}
    with h5py.File(path, "r+"):  # (the other writer: it holds the file's lock)
        ds = pysed.sweep(longer, output=str(out), scheduler=client, progress=False)
    assert ds["status"].values[0] == "failed"
    assert "open for writing in another process" in str(ds["error"].values[0]), ds["error"].values[0]
    assert path.read_bytes() == before and not list((out / "points").glob("*.unresumable.h5"))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_sweep_resumes_without_losing_finished_points(tmp_path, repo_root, sig):
    """Ctrl-C, or SIGTERM to every process of the sweep, its workers too (as a batch scheduler's time
    limit sends it): the points in flight checkpoint and stop, the finished ones are kept; the same
    command goes on."""
    out = tmp_path / "sweep"
    toml = tmp_path / "sweep.toml"
    toml.write_text("""
[scene]
preset = "paper-water"
size = "small"
[scene.bed]
thickness = 3.0
[grid]
"domain.length_x" = [8.0, 120.0]
shields = [0.4]
[run]
until = 20.0
sample_interval = 0.5
checkpoint_interval = 2.0
""")
    exe = os.path.join(os.path.dirname(sys.executable), "pysed")
    cmd = [exe, "sweep", str(toml), "-o", str(out), "--workers", "2", "-q"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
                            **interruptible())
    short, long_ = out / "points" / "domain.length_x-8.0__shields-0.4.h5", out / "points" / "domain.length_x-120.0__shields-0.4.h5"
    one_finished_one_in_flight(short, long_, proc, timeout=120)
    if sig == signal.SIGTERM:
        os.killpg(proc.pid, sig)  # the sweep's process group: the client and its workers
    else:
        proc.send_signal(sig)
    t0 = time.time()
    said, _ = proc.communicate(timeout=60)
    print(f"the sweep stopped {time.time() - t0:.1f} s after {signal.Signals(sig).name}")
    assert proc.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[sig]
    assert "interrupted: the points in flight are writing their checkpoints" in said  # even with -q
    with h5py.File(long_, "r", locking=False) as b:
        assert b.attrs["status"] == "interrupted"  # stopped cleanly, with a checkpoint
    finished_mtime = os.stat(short).st_mtime_ns
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "2 of 2 points finished" in done.stdout
    assert os.stat(short).st_mtime_ns == finished_mtime
    manifest = {p["name"]: p for p in json.loads((out / "sweep.json").read_text())["points"]}
    assert manifest[short.stem]["action"] == "skipped"
    assert manifest[long_.stem]["action"].startswith("resumed at t = ")
    ds = pysed.open_sweep(out)
    ref = direct_summary({"domain.length_x": 120.0, "shields": 0.4}, 20.0, tmp_path, sample_interval=0.5,
                         checkpoint_interval=2.0)
    assert ds["q_sat"].sel({"domain.length_x": 120.0, "shields": 0.4}).item() == ref["q_sat"]
    plot = subprocess.run([exe, "plot", str(out), "--x", "domain.length_x"], capture_output=True, text=True)
    assert plot.returncode == 0 and plot.stdout.strip().endswith(".png"), plot.stderr


def test_the_example_sweep_file_is_valid(repo_root):
    spec = sweeps.load_spec(os.path.join(repo_root, "examples", "sweep-water-flux.toml"))
    points = sweeps.expand(spec)
    assert len(points) == 15
    names = {sweeps.point_name(p) for p in points}
    assert len(names) == 15
    for p in points:  # every point builds a valid scene
        scene = scenes.from_spec(sweeps.point_spec(spec["scene"], p))
        assert scene.fluid.shields == p["shields"] and scene.bed.seed == p["seed"]


def test_an_interrupt_that_outlasts_its_wait_names_the_late_points(tmp_path, capsys):
    """Ctrl-C with points that do not stop within the wait: no exception escapes (a TimeoutError
    used to end `pysed validate` with an empty message, skipping what the interrupt keeps), the late
    points are named, and they still stop with a checkpoint; several jobs are stopped together."""
    spec = {"scene": {"preset": "paper-water", "size": "small", "bed": {"thickness": 3.0}},
            "grid": {"shields": [0.4]}, "run": {"until": 200.0, "sample_interval": 0.5, "checkpoint_interval": 2.0}}
    conn = sweeps._Connection(None, 1)
    try:
        jobs = [sweeps._SweepJob(spec, output=str(tmp_path / name), progress=False) for name in ("a", "b")]
        for k, job in enumerate(jobs):
            job.submit(conn.client, priority=-k)
        path = tmp_path / "a" / "points" / "shields-0.4.h5"
        deadline = time.time() + 120
        while time.time() < deadline:
            try:
                with h5py.File(path, "r", locking=False) as h5:
                    if "checkpoint" in h5 and h5.attrs["status"] == "running":
                        break
            except (OSError, KeyError, RuntimeError):
                pass
            time.sleep(0.05)
        else:
            pytest.fail("the point never ran")
        late = sweeps.interrupt_all(jobs, timeout=0.0)
        assert late == ["a/shields-0.4", "b/shields-0.4"]  # a's in flight, b's queued: no time for either
        assert "did not stop within 0 s (a/shields-0.4, b/shields-0.4)" in capsys.readouterr().err
        for job in jobs:
            job.finish()
        assert jobs[0].records["shields-0.4"]["status"] == "interrupted"
        assert jobs[1].records["shields-0.4"]["action"] == "not started: the sweep was stopped"
        with h5py.File(path, "r", locking=False) as h5:
            assert h5.attrs["status"] == "interrupted" and h5["checkpoint"].attrs["time"] > 0
    finally:
        conn.close()


def test_a_cluster_the_sweep_makes_keeps_its_housekeeping_light():
    """The LocalCluster a sweep makes runs the quieter event-loop tick and system monitor of
    sweeps.OWN_CLUSTER_CONFIG in the scheduler and in the worker processes (they took 5 % of a core
    from the points at Dask's defaults), and leaves the caller's own Dask configuration as it was."""
    import dask
    before = dask.config.get("distributed.admin.tick.interval")
    conn = sweeps._Connection(None, 1)
    try:
        assert dask.config.get("distributed.admin.tick.interval") == before
        for key, value in sweeps.OWN_CLUSTER_CONFIG.items():
            on_workers = conn.client.run(lambda k=key: __import__("dask").config.get(k))
            assert list(on_workers.values()) == [value], key
        ticks = conn.client.run_on_scheduler(
            lambda dask_scheduler: dask_scheduler.periodic_callbacks["tick"].callback_time)
        assert ticks == 1000.0  # ms: the scheduler's own tick follows the setting
        # a worker paused or suspended for minutes is not restarted (its point's work kept)
        assert conn.client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.worker_ttl) == 7200.0
    finally:
        conn.close()


def test_a_point_carried_to_another_machine_goes_on_from_its_checkpoint(client, tmp_path, capsys):
    """`pysed sweep --keep` (sweeps.keep) carries an unfinished point, cut at its checkpoint
    (pysed.carry), into the sweep's in-progress/; the sweep run on another machine (a new folder
    holding only what was kept) resumes it from there, to the same results as a run never
    stopped, and drops the carried file once the point is finished."""
    import shutil

    from pysed.cli import main
    spec = {"scene": BASE, "grid": {"shields": [0.4]},
            "run": {"until": 4.0, "sample_interval": 0.5, "checkpoint_interval": 1.0}}
    here, there, name = tmp_path / "here", tmp_path / "there", "shields-0.4"
    # the point as the sweep runs it, stopped at t = 2 (the machine's session ended)
    sim = pysed.Simulation(sweeps._point_scene(sweeps.point_spec(BASE, {"shields": 0.4}), 1))
    (here / "points").mkdir(parents=True)
    sim.run(4.0, output=str(here / "points" / f"{name}.h5"), sample_interval=0.5, checkpoint_interval=1.0,
            stop=lambda: sim.time >= 2.0 - 1e-9)
    assert sweeps.keep(here) == 1
    assert main(["sweep", "unused.toml", "-o", str(here), "--keep"]) == 0  # nothing newer to carry
    assert "0 unfinished point(s) carried" in capsys.readouterr().out
    shutil.copytree(here / "in-progress", there / "in-progress")
    ds = pysed.sweep(spec, output=str(there), scheduler=client, progress=False)
    manifest = json.loads((there / "sweep.json").read_text())
    assert manifest["points"][0]["action"].startswith("resumed at t = 2")
    assert os.listdir(there / "in-progress") == []
    whole = pysed.sweep(spec, output=str(tmp_path / "whole"), scheduler=client, progress=False)
    for key in ("q_sat", "q_sat_stderr", "n", "ubar", "time"):
        assert ds[key].item() == whole[key].item(), key


def test_keep_drops_the_carried_copy_of_a_point_finished_since(tmp_path):
    """A sweep interrupted right after a point finished has not dropped that point's carried copy
    from in-progress/ yet: the next keep drops it, and carries nothing for it."""
    import shutil
    out, name = tmp_path / "sweep", "shields-0.4"
    (out / "points").mkdir(parents=True)
    run_file = out / "points" / f"{name}.h5"
    sim = pysed.Simulation(sweeps._point_scene(sweeps.point_spec(BASE, {"shields": 0.4}), 1))
    sim.run(2.0, output=str(run_file), sample_interval=0.5, checkpoint_interval=1.0, stop=lambda: sim.time >= 1.0 - 1e-9)
    assert sweeps.keep(out) == 1 and (out / "in-progress" / f"{name}.h5").exists()
    pysed.resume(str(run_file)).run(2.0, output=str(run_file), sample_interval=0.5, checkpoint_interval=1.0)
    assert pysed.open(run_file).summary()["status"] == "finished"
    assert sweeps.keep(out) == 0
    assert not (out / "in-progress" / f"{name}.h5").exists()


def test_a_set_aside_run_file_never_replaces_an_earlier_one_and_is_never_carried(tmp_path):
    """A point's run file set aside (its scene changed, or it could not be resumed) goes to the first
    free <name>.<kind>[-N].h5; keep carries none of them, whatever their checkpoint."""
    out, name = tmp_path / "sweep", "shields-0.4"
    points = out / "points"
    points.mkdir(parents=True)
    run_file = points / f"{name}.h5"
    sim = pysed.Simulation(sweeps._point_scene(sweeps.point_spec(BASE, {"shields": 0.4}), 1))
    sim.run(2.0, output=str(run_file), sample_interval=0.5, checkpoint_interval=1.0, stop=lambda: sim.time >= 1.0 - 1e-9)
    data = run_file.read_bytes()
    kept = []
    for kind in ("stale", "stale", "unresumable", "stale"):
        run_file.write_bytes(data)
        kept.append(sweeps._set_aside(str(points), name, kind))
    assert kept == [f"{name}.stale.h5", f"{name}.stale-2.h5", f"{name}.unresumable.h5", f"{name}.stale-3.h5"]
    assert not run_file.exists() and all((points / k).read_bytes() == data for k in kept)
    assert all(sweeps.is_set_aside(k) for k in kept)
    assert not any(sweeps.is_set_aside(f) for f in (f"{name}.h5", "stale.h5", "shields-0.4-stale.h5", "a.stale-x.h5"))
    assert sweeps.keep(out) == 0
    assert not (out / "in-progress").exists() or not os.listdir(out / "in-progress")
    from pysed import carry
    assert carry.copy_files(str(points), str(tmp_path / "copy"), lambda dst, src: False) == 0  # (seeding a record)


def test_a_point_starts_from_another_point_s_final_state(client, tmp_path, capsys):
    out = tmp_path / "warm"
    spec = {"scene": BASE, "grid": {"shields": [0.3, 0.5]}, "run": {"until": 2.0, "sample_interval": 0.5},
            "start_from": {"shields-0.5": "shields-0.3"}}
    ds = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert list(ds["status"].values) == ["finished", "finished"]
    points = out / "points"
    with h5py.File(points / "shields-0.5.h5", "r") as warm, h5py.File(points / "shields-0.3.h5", "r") as cold:
        started = json.loads(warm.attrs["started_from"])
        assert started["file"] == str(points / "shields-0.3.h5") and "started_from" not in cold.attrs
        # from the start point's last checkpoint (t = 2), its clock from 0, in its own scene
        assert started["time"] == cold["checkpoint"].attrs["time"] and warm["timeseries/time"][0] == pytest.approx(0.5, abs=0.01)
        assert warm["checkpoint"].attrs["time"] == pytest.approx(2.0, abs=0.01)
        assert pysed.runfile.scene_from_json(warm.attrs["scene"]).fluid.shields == 0.5
    manifest = {p["name"]: p for p in json.loads((out / "sweep.json").read_text())["points"]}
    assert manifest["shields-0.5"]["action"].startswith("run from the state of shields-0.3 at t = 2")
    # the same as starting it by hand: bit-identical measurements
    by_hand = pysed.from_checkpoint(str(points / "shields-0.3.h5"),
                                    scene=sweeps._point_scene(sweeps.point_spec(BASE, {"shields": 0.5}), 1),
                                    restart_clock=True)
    assert by_hand.time == 0.0 and by_hand.steps == 0
    ref = by_hand.run(2.0, output=str(tmp_path / "by-hand.h5"), sample_interval=0.5)
    assert ds["q_sat"].sel(shields=0.5).item() == ref["q_sat"]
    # run again: both skipped; keep carries no start state (no point needs one)
    again = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
    assert again["q_sat"].equals(ds["q_sat"])
    sweeps.keep(str(out))
    assert not list((out / "start-states").glob("*.h5"))
    # a point not run yet that starts from shields-0.3: keep carries 0.3's final state, which stands
    # for its run file once that is gone (a summary holds no state): the same start, the same run
    spec2 = {**spec, "grid": {"shields": [0.3, 0.4]}, "start_from": {"shields-0.4": "shields-0.3"}}
    sweeps._SweepJob(spec2, output=str(out), progress=False)  # (its manifest: 0.4 not run)
    from pysed.cli import main
    assert main(["sweep", "unused.toml", "-o", str(out), "--keep"]) == 0  # what `pysed sweep --keep` says
    assert f"0 unfinished point(s) carried into {out}/in-progress/; 1 start state(s) in {out}/start-states/" in \
        capsys.readouterr().out
    carried = out / "start-states" / "shields-0.3.h5"
    assert carried.exists() and carried.stat().st_size < (points / "shields-0.3.h5").stat().st_size
    scene_04 = sweeps._point_scene(sweeps.point_spec(BASE, {"shields": 0.4}), 1)
    ref = pysed.from_checkpoint(str(points / "shields-0.3.h5"), scene=scene_04, restart_clock=True).run(
        2.0, output=str(tmp_path / "by-hand-0.4.h5"), sample_interval=0.5)
    os.remove(points / "shields-0.3.h5")
    ds2 = pysed.sweep(spec2, output=str(out), scheduler=client, progress=False)
    manifest = {p["name"]: p for p in json.loads((out / "sweep.json").read_text())["points"]}
    assert manifest["shields-0.4"]["action"].startswith("run from the state of shields-0.3 at t = 2")
    with h5py.File(points / "shields-0.4.h5", "r") as h5:
        assert json.loads(h5.attrs["started_from"])["file"] == str(carried)
    assert ds2["q_sat"].sel(shields=0.4).item() == ref["q_sat"]
    sweeps.keep(str(out))  # every point finished: the carried state goes
    assert not carried.exists()
    # with neither the run file nor a carried state, a new point fails and says why (run from the
    # bed instead, its result would stand for a warm start)
    spec3 = {**spec, "grid": {"shields": [0.3, 0.45]}, "start_from": {"shields-0.45": "shields-0.3"}}
    ds3 = pysed.sweep(spec3, output=str(out), scheduler=client, progress=False)
    assert ds3["status"].sel(shields=0.45).item() == "failed"
    assert ("start_from: shields-0.45 starts from shields-0.3, which left no final state of its scene"
            in str(ds3["error"].sel(shields=0.45).item()))
    # a finished point stands for itself only with the start it had: started from another point
    # now, shields-0.5 runs again (its old file kept aside); its summary records its start
    kept = json.loads((points / "shields-0.5.summary.json").read_text())
    assert kept["started_from"]["time"] == started["time"]
    spec4 = {**spec, "grid": {"shields": [0.4, 0.5]}, "start_from": {"shields-0.5": "shields-0.4"}}
    ds4 = pysed.sweep(spec4, output=str(out), scheduler=client, progress=False)
    assert list(ds4["status"].values) == ["finished", "finished"] and (points / "shields-0.5.stale.h5").exists()
    with h5py.File(points / "shields-0.5.h5", "r") as h5:
        assert json.loads(h5.attrs["started_from"])["file"] == str(points / "shields-0.4.h5")
    assert ds4["q_sat"].sel(shields=0.5).item() != ds["q_sat"].sel(shields=0.5).item()
    # and a stale start state (another scene's) is not used
    assert sweeps._start_state({"name": "shields-0.4", "status": "finished", "file": str(points / "shields-0.4.h5")},
                               json.dumps({"not": "this scene"}), str(out)) is None


@pytest.mark.parametrize("start_from, message", [
    ({"shields-0.5": "shields-0.7"}, r"start point 'shields-0.7' is not a point of the sweep"),
    ({"shields-9": "shields-0.3"}, r"point 'shields-9' is not a point of the sweep"),
    ({"shields-0.5": "shields-0.3", "shields-0.3": "shields-0.5"}, r"shields-0.5 -> shields-0.3 -> shields-0.5 is a cycle"),
    ({"shields-0.5": "shields-0.5"}, r"is a cycle"),
    ({"shields-0.5": 0.3}, r"start_from = .* is invalid: a table of point names"),
    (["shields-0.5"], r"start_from = .* is invalid"),
])
def test_bad_start_points_are_refused_before_anything_runs(start_from, message, tmp_path):
    spec = {"scene": BASE, "grid": {"shields": [0.3, 0.5]}, "run": {"until": 2.0}, "start_from": start_from}
    with pytest.raises(pysed.ParameterError, match=message):
        sweeps.expand(spec)  # (what the validation suite's cases and --status read, too)
    with pytest.raises(pysed.ParameterError, match=message):
        pysed.sweep(spec, output=str(tmp_path / "s"), progress=False)
    assert not (tmp_path / "s" / "sweep.json").exists()  # refused before the sweep wrote anything


def test_a_start_point_on_another_bed_is_refused_with_the_specification(tmp_path):
    spec = {"scene": BASE, "grid": {"shields": [0.3]}, "points": [{"bed.thickness": 3.0}, {"bed.thickness": 4.0}],
            "run": {"until": 2.0}, "start_from": {"bed.thickness-4.0__shields-0.3": "bed.thickness-3.0__shields-0.3"}}
    with pytest.raises(pysed.ParameterError, match=r"start_from: point bed.thickness-4.0__shields-0.3: scene: "
                                                   r"bed.thickness = 4.0 differs from the checkpoint's 3.0"):
        pysed.sweep(spec, output=str(tmp_path / "s"), progress=False)


def test_a_sweep_says_which_points_drew_a_soft_contact_warning(client, tmp_path):
    """Creyssels' air on the preset's k_n = 6e4: Shields 0.07's fastest impacts (10 u*) would overlap
    past the stop, 0.01's would not; sweep.nc and the point summaries say so, also when the points
    are skipped on a second call."""
    air = {"preset": "paper-air", "size": "small", "domain": {"length_x": 20.0}, "bed": {"thickness": 2.0},
           "fluid": {"density_ratio": 2041.0, "galileo_number": 35.5}}
    spec = {"scene": air, "grid": {"shields": [0.01, 0.07]}, "run": {"until": 0.2, "sample_interval": 0.1}}
    out = tmp_path / "soft"
    for _ in range(2):  # run, then skipped (from the summaries)
        ds = pysed.sweep(spec, output=str(out), scheduler=client, progress=False)
        assert list(ds["status"].values) == ["finished", "finished"]
        assert ds["soft_contact_warning"].sel(shields=0.01).item() == ""
        assert "contact.normal_stiffness = 60000 may be too soft for a long run" in \
            ds["soft_contact_warning"].sel(shields=0.07).item()
    assert pysed.open_sweep(out)["soft_contact_warning"].sel(shields=0.07).item().startswith("contact.normal_stiffness")
