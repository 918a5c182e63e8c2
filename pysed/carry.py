"""Carrying unfinished runs from one machine to the next: a point of a sweep that takes longer
than the machine is there (a working session, a batch job's wall-time limit) goes on elsewhere
from its last checkpoint instead of starting again.

:func:`carry` cuts a run file at its checkpoint into a file of a few MB (the paper's size: 4.4 MB,
against the run file's tens of MB; what it leaves out is listed there), small enough to keep in
version control or copy to another machine. :func:`keep_unfinished` carries every unfinished run
of a sweep's ``points/`` folder into a folder of carried runs; :func:`seed_unfinished` copies them
back into a ``points/`` folder, where the sweep resumes them; :func:`drop_finished` removes those
whose points have finished since. :func:`keep_start_states` carries, the same way, the final state
of a finished point that an unfinished one starts from (a sweep's ``start_from``), into
``start-states/`` (:data:`START_FOLDER`), where the sweep looks for it once the point's run file is
gone (a validation record keeps digests of finished points, not their run files).

Where they live: a sweep's ``<output>/in-progress/`` (:data:`FOLDER`; ``pysed sweep FILE --keep``
writes it, every run of the sweep reads it), and a validation case's record
(``validation/results/<mode>/<case>/in-progress/``, :mod:`pysed.validation.record`).

A carried run resumed on the same build continues bit-identically to the run that wrote it; on
another machine or build, it is a realisation of the same scene that differs after the checkpoint
in the rounding, as any rerun there would.
"""
from __future__ import annotations

import math
import os
import platform
import shutil

from . import _core
from .sweeps import is_set_aside

#: A sweep's folder of carried runs, beside its ``points/``.
FOLDER = "in-progress"
#: A sweep's folder of the carried final states of finished start points (``start_from``).
START_FOLDER = "start-states"


def _checkpoint_time(path: str, finished: bool = False) -> float:
    """The time of a run file's checkpoint (nan: none, a digest, unreadable, or, unless
    ``finished``, a finished run's)."""
    import h5py
    from .runfile import checkpoint_group
    try:
        with h5py.File(path, "r", locking=False) as h5:
            done = str(h5.attrs.get("status")) == "finished" and not finished
            ck = checkpoint_group(h5)
            if h5.attrs.get("digest", False) or done or ck is None:
                return math.nan
            return float(h5[ck].attrs["time"])
    except (OSError, KeyError, RuntimeError, ValueError):
        return math.nan


#: The most profiles a carried run keeps of its run so far (:func:`carry`): a run writes one per
#: sample on the whole fluid grid (10 profiles of 4000 cells, ~100 kB compressed, at the paper's
#: size), so all of them would make a carried point tens of MB.
CARRIED_PROFILES = 16


def _copy_until(src, dst, t: float, rows=None, empty: bool = False) -> None:
    """Copies the HDF5 group ``src`` into ``dst`` (attributes, subgroups, datasets with their
    chunking and maximum shape, compressed), leaving out what was written after time ``t``: the
    samples and snapshots after the checkpoint (a resumed run writes them again) and a checkpoint
    being written (``checkpoint-new``). ``rows``: the rows of the growing datasets to keep (indices,
    in place of all those up to ``t``); ``empty``: keep none of them."""
    import h5py
    import numpy as np
    from .runfile import rows_until
    for k, v in src.attrs.items():
        dst.attrs[k] = v
    keep = None  # the rows up to t of this group's growing datasets, if they have a time axis
    if "time" in src and isinstance(src["time"], h5py.Dataset) and src["time"].maxshape[0] is None:
        keep = rows_until(src["time"], t)
    for name, item in src.items():
        if name == "checkpoint-new":
            continue
        if isinstance(item, h5py.Group):
            _copy_until(item, dst.create_group(name), t, rows, empty)
            continue
        growing = item.maxshape and item.maxshape[0] is None and name != "z"
        if growing and empty:
            data = item[()][:0] if item.shape[0] == 0 else item[:1][:0]
        elif growing and keep is not None:
            # only the rows up to t are read, whatever was appended since (a sample flushed while
            # this group is copied, or one a kill tore): every series cut at the same row
            if item.shape[0] < keep:
                raise ValueError(f"{item.name}: {item.shape[0]} rows, fewer than the {keep} samples up to t = {t:g}")
            data = item[:keep] if rows is None else (item[np.asarray(rows)] if len(rows) else item[:0])
        else:
            data = item[()]
        kw = {}
        if item.chunks is not None:
            kw.update(chunks=item.chunks, maxshape=item.maxshape)
        if data.size and data.dtype.kind in "fiub":
            kw.update(compression="gzip", shuffle=True)
        out = dst.create_dataset(name, data=data, dtype=item.dtype, **kw)
        for k, v in item.attrs.items():
            out.attrs[k] = v


def _profile_rows(times, t: float, most: int):
    """The rows of the profiles up to ``t`` that a carried point keeps: all when there are at most
    ``most``, else the ``most`` nearest to times evenly spread over the run so far (evenly in time,
    not by row, so that a point carried again keeps its earlier part as sparse as before)."""
    import numpy as np
    from .runfile import rows_until
    n = rows_until(times, t)
    if n <= most:
        return np.arange(n)
    targets = np.linspace(times[0], times[n - 1], most)
    return np.unique(np.abs(times[:n][None, :] - targets[:, None]).argmin(axis=1))


def carry(source: str, target: str, *, tries: int = 5, finished: bool = False) -> float:
    """Writes ``target``: the unfinished run file ``source`` up to its last checkpoint, in the
    run-file format, compressed, status ``interrupted``; copied into a runs folder, the sweep
    resumes from it. To stay a few MB at the paper's size it leaves out:

    - the particle snapshots (their datasets kept, empty: results of the run, not its state);
    - most profiles: :data:`CARRIED_PROFILES` of them, evenly spread over the run so far, stay
      (``profiles`` attribute ``carried``). The digest averages the steady part's profiles: from a
      carried point, over those kept and all written after (``averaged_over`` says how many), an
      average of the same steady state over fewer samples;
    - the initial bed: ``/bed/grains`` are the checkpoint's grains (links to them; ``/bed``
      attribute ``grains``). A resumed run only takes the bed's attributes and then the
      checkpoint's state; the initial bed stays in the run file that started the point.

    Safe while the run goes on: a copy torn by a write (the checkpoint moved on while it was read)
    is made again. Returns the checkpoint time; raises ``IoError`` when the file has no checkpoint
    to carry. With ``finished`` a finished run's final state is carried too (its status kept: a
    start state, :func:`keep_start_states`, not a run to resume)."""
    import h5py
    from .runfile import checkpoint_group, load_checkpoint, rows_until
    tmp = target + ".tmp"
    os.makedirs(os.path.dirname(os.path.abspath(target)), exist_ok=True)
    last = None
    for _ in range(tries):
        t = _checkpoint_time(source, finished)
        if not math.isfinite(t):  # (none, or the run finished since the last try)
            if os.path.exists(tmp):
                os.remove(tmp)
            raise _core.IoError(f"{source}: no checkpoint of {'a' if finished else 'an unfinished'} run to carry")
        try:
            with h5py.File(source, "r", locking=False) as src, h5py.File(tmp, "w") as dst:
                for k, v in src.attrs.items():
                    dst.attrs[k] = v
                for name in src:
                    if name not in ("bed", "profiles", "particles", "checkpoint", "checkpoint-new"):
                        _copy_until(src[name], dst.create_group(name), t)
                # the complete checkpoint, as /checkpoint (/checkpoint-new where a kill left only it)
                _copy_until(src[checkpoint_group(src)], dst.create_group("checkpoint"), t)
                _copy_until(src["particles"], dst.create_group("particles"), t, empty=True)
                pr = src["profiles"]
                rows = _profile_rows(pr["time"][()], t, CARRIED_PROFILES) if "time" in pr else None
                _copy_until(pr, dst.create_group("profiles"), t, rows=rows)
                if rows is not None:
                    n = rows_until(pr["time"], t)
                    dst["profiles"].attrs["carried"] = (f"{len(rows)} of the {n} profiles up to t = {t:.6g} "
                                                        "(carried: evenly spread in time)")
                bed = dst.create_group("bed")
                for k, v in src["bed"].attrs.items():
                    bed.attrs[k] = v
                grains = bed.create_group("grains")
                for name in dst["checkpoint/grains"]:
                    grains[name] = dst["checkpoint/grains"][name]  # a hard link: no second copy
                bed.attrs["grains"] = f"the grains at the carried checkpoint (t = {t:.6g}), not the initial bed"
                if not finished:
                    dst.attrs["status"] = "interrupted"
                dst.attrs["carried_from"] = f"{os.path.basename(source)} on {platform.node()}"
            load_checkpoint(tmp)  # complete and readable
            if _checkpoint_time(source, finished) == t:  # not moved on while it was read
                _fsync_path(tmp)  # on disk before it replaces the last one (a machine that stops)
                os.replace(tmp, target)
                return t
        except Exception as err:  # noqa: BLE001 - read while the run wrote it: HDF5's view may be any mix
            # (a group seen as a dataset, a dataset without its chunks): make the copy again
            last = err
    if os.path.exists(tmp):
        os.remove(tmp)
    raise _core.IoError(f"{source}: could not be read consistently in {tries} tries (the run writes it): {last}")


def _fsync_path(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def keep_unfinished(points: str, into: str) -> int:
    """Carries every unfinished run file of ``points`` (a sweep's ``points/`` folder) that has a
    checkpoint into ``into``, where that has none of it or an earlier one; returns how many it
    wrote. A finished run's carried copy in ``into`` is removed (a sweep interrupted after the point
    finished has not dropped it yet). A file that cannot be read consistently now (the run writes it)
    is left for the next call."""
    if not os.path.isdir(points):
        return 0
    written = 0
    for name in sorted(os.listdir(points)):
        if not name.endswith(".h5") or is_set_aside(name):
            continue
        if _finished(os.path.join(points, name)):
            if os.path.exists(os.path.join(into, name)):
                os.remove(os.path.join(into, name))
            continue
        t = _checkpoint_time(os.path.join(points, name))
        if not math.isfinite(t):
            continue
        dst = os.path.join(into, name)
        if os.path.exists(dst) and _checkpoint_time(dst) >= t:
            continue
        try:
            carry(os.path.join(points, name), dst)
            written += 1
        except _core.IoError:
            pass
    return written


def _finished(path: str) -> bool:
    import h5py
    try:
        with h5py.File(path, "r", locking=False) as h5:
            return str(h5.attrs.get("status")) == "finished"
    except OSError:
        return False


def copy_files(source: str, target: str, skip) -> int:
    """Copies every ``.h5`` file of the folder ``source`` into the folder ``target`` except where
    ``skip(target_file, source_file)`` says the file there stands (called only when there is one);
    returns how many it copied (none when ``source`` does not exist)."""
    if not os.path.isdir(source):
        return 0
    os.makedirs(target, exist_ok=True)
    copied = 0
    for name in sorted(os.listdir(source)):
        if not name.endswith(".h5") or is_set_aside(name):
            continue
        src, dst = os.path.join(source, name), os.path.join(target, name)
        if os.path.exists(dst) and skip(dst, src):
            continue
        shutil.copy2(src, dst)
        copied += 1
    return copied


def seed_unfinished(into: str, points: str) -> int:
    """Copies the carried runs of ``into`` into ``points`` where that has no finished run of the
    point and none checkpointed as late; returns how many. (The sweep then resumes each from its
    checkpoint if its scene is the point's, and runs the point again if not.)"""
    return copy_files(into, points, lambda dst, src: _finished(dst) or _checkpoint_time(dst) >= _checkpoint_time(src))


def drop_finished(into: str, names) -> int:
    """Removes the carried runs of the points ``names`` (finished since); returns how many."""
    dropped = 0
    for name in names:
        path = os.path.join(into, name + ".h5")
        if os.path.exists(path):
            os.remove(path)
            dropped += 1
    return dropped


def _same_state(carried: str, source: str) -> bool:
    """Whether ``carried`` holds the final state of the run file ``source``: the same scene and
    checkpoint time."""
    import h5py
    try:
        with h5py.File(carried, "r", locking=False) as a, h5py.File(source, "r", locking=False) as b:
            return a.attrs.get("scene") == b.attrs.get("scene") and \
                _checkpoint_time(carried, finished=True) == _checkpoint_time(source, finished=True)
    except OSError:
        return False


def keep_start_states(runs: str, into: str) -> int:
    """Carries into ``into`` the final state of every finished point of the sweep in ``runs`` (its
    ``sweep.json``) that a point not finished yet starts from (``start_from``), where ``into`` has
    none of it or another (another scene or checkpoint), and removes the states no unfinished point
    needs any more; returns how many it wrote. The carried file is the start point's run cut at its
    last checkpoint (:func:`carry`), from which the sweep starts its dependants as from the run
    file itself."""
    import json
    manifest_path = os.path.join(runs, "sweep.json")
    if not os.path.exists(manifest_path):
        return 0
    with open(manifest_path) as f:
        manifest = json.load(f)
    start_from = (manifest.get("spec") or {}).get("start_from") or {}
    status = {p["name"]: p.get("status") for p in manifest.get("points", [])}
    needed = {source for point, source in start_from.items() if status.get(point) != "finished"}
    written = 0
    for name in sorted(needed):
        src, dst = os.path.join(runs, "points", name + ".h5"), os.path.join(into, name + ".h5")
        if not os.path.exists(src) or not _finished(src) or _same_state(dst, src):
            continue
        try:
            carry(src, dst, finished=True)
            written += 1
        except _core.IoError:
            pass
    if os.path.isdir(into):
        for name in os.listdir(into):
            if name.endswith(".h5") and name[:-len(".h5")] not in needed:
                os.remove(os.path.join(into, name))
    return written


__all__ = ["CARRIED_PROFILES", "FOLDER", "START_FOLDER", "carry", "copy_files", "drop_finished", "keep_start_states",
           "keep_unfinished", "seed_unfinished"]
