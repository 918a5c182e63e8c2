import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def small_bed():
    import pysed

    return pysed.prepare_bed(domain={"length_x": 30.0, "width_y": 1.0, "height_z": 100.0},
                             thickness=6.0, seed=2)


@pytest.fixture
def repo_root():
    return ROOT


def interruptible() -> dict:
    """Popen keyword arguments for a child that a test stops with SIGINT (Ctrl-C): its SIGINT reset
    to the default. A suite started in the background without job control (`make test &` in a
    script, nohup) inherits SIGINT ignored, and a Python child then never sees its KeyboardInterrupt."""
    import signal
    return {"preexec_fn": lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)}


def one_finished_one_in_flight(finished, in_flight, proc, timeout, min_checkpoint_time=0.0):
    """Polls two run files (read while they are written) until the first is finished and the second
    has a checkpoint at or after ``min_checkpoint_time`` and is still running; kills ``proc`` and
    fails the test if that does not happen within ``timeout`` seconds."""
    import time

    import h5py
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with h5py.File(finished, "r", locking=False) as a, h5py.File(in_flight, "r", locking=False) as b:
                if (a.attrs["status"] == "finished" and "checkpoint" in b and b.attrs["status"] == "running"
                        and b["checkpoint"].attrs["time"] >= min_checkpoint_time):
                    return
        except (OSError, KeyError, RuntimeError):  # read mid-write (no lock): HDF5 may see a torn file
            pass
        time.sleep(0.05)
    proc.kill()
    pytest.fail("the run never had one finished and one checkpointed point in flight")


def tear_after_checkpoint(path) -> float:
    """Leaves a closed run file as a kill in the middle of a sample's flush, after its last
    checkpoint, can: that sample's rows ragged (the time and q_sat series one row longer than the
    others) and its profile row's compressed chunk garbage on disk (indexed, never written).
    Returns the checkpoint's time; reading the whole file (pysed.open) then fails."""
    import h5py
    import numpy as np
    with h5py.File(path, "r+") as h5:
        t = float(h5["checkpoint"].attrs["time"])
        assert h5["timeseries/time"][-1] <= t + 1e-12  # (a file that ends at its checkpoint)
        for name, value in (("time", t + 0.5), ("q_sat", 7.0)):
            ds = h5["timeseries"][name]
            ds.resize(ds.shape[0] + 1, axis=0)
            ds[-1] = value
        pr = h5["profiles"]
        for name in ("time", "u"):
            ds = pr[name]
            ds.resize(ds.shape[0] + 1, axis=0)
            ds[-1] = t + 0.5 if name == "time" else np.ones(ds.shape[1])
        h5.flush()
        chunk = pr["u"].id.get_chunk_info_by_coord((pr["u"].shape[0] - 1, 0))
    with open(path, "r+b") as f:
        f.seek(chunk.byte_offset)
        f.write(b"\xff" * chunk.size)
    return t
