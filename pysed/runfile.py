"""One HDF5 file per run: provenance, time series, profiles, particle snapshots, a checkpoint.

Layout (format "pysed-run", version 1), group by group. Everything is in reduced units: lengths in
mean grain diameters d, times in sqrt(d/g), velocities in sqrt(g d), masses in m = (pi/6) rho_p d^3;
z is measured from the bottom of the box (z = 0), the frame of the grain positions. Every group can
be read while the run goes on: every sample is flushed, and :func:`pysed.open` takes no file lock
(the writer holds HDF5's lock: open the file with h5py's ``locking=False``).

``/`` attributes
    ``format`` ("pysed-run"), ``format_version`` (1), ``pysed_version``, ``git_commit``,
    ``created`` (ISO 8601, UTC), ``scene`` (the full scene as JSON, every field), ``status``
    (running | finished | interrupted), ``wall_seconds`` [s] (the run's wall time, updated at each
    checkpoint and at the end, continued by a resume), ``sample_interval``,
    ``checkpoint_interval`` and ``snapshot_interval`` [sqrt(d/g)] (0: no snapshots). Only when
    they apply: ``bed_eroded_at`` [sqrt(d/g)] (the bed was eroded down to its fixed bottom, see
    :meth:`pysed.Simulation.run`), ``transport_ceased_at`` [sqrt(d/g)] (the run ended with the bed
    at rest: the time from which no grain moved, see :func:`pysed.measure.ceased_since`),
    ``started_from`` (a run started from another run's checkpoint by :func:`pysed.from_checkpoint`:
    JSON with that run file's ``file``, the checkpoint's ``time`` and ``steps`` and that run's
    ``scene``), ``soft_contact_warning`` (the message of the :class:`pysed.SoftContactWarning` the
    scene drew), ``cpu_seconds`` [s] (a sweep's point: the worker's CPU time, all threads, summed
    over the calls that ran it), ``copied_from`` (a sweep's point that is the same run as another:
    the absolute path of the run file it is a copy of), ``carried_from``, ``digest`` and
    ``digest_of`` (the derived files described on the file-format page).
``/bed``
    the initial bed. Attributes ``volume_fraction`` (phi_b, the bed's volume fraction: the
    normalisation of ``phi``, ``q_sat`` and ``flux_density``), ``surface_height`` and
    ``bottom_height`` [d], ``seed``. Group ``grains``: one dataset of N values per grain array,
    as in ``/checkpoint/grains``.
``/timeseries/<name>``
    one float64 value per sample (every ``sample_interval``): ``time`` [sqrt(d/g)]; ``q_sat``, the
    saturated flux of Eq. 12 already rescaled, Q = q_sat / sqrt((s-1) g d^3) (dimensionless; in
    [sqrt(g d) d] for a scene without a fluid); ``n`` [1/d^2]; ``ubar`` [sqrt(g d)];
    ``kinetic_energy`` [m g d]; ``bed_surface`` [d] (where phi falls through phi_b / 2, from z = 0);
    ``steps``; ``wall_seconds`` [s]; ``peak_overlap`` [d] (the largest contact overlap in any step
    since the previous sample); ``moving_grains`` (how many mobile grains move faster than
    :data:`pysed.measure.MOVING_FRACTION` of the settling velocity, or of sqrt(g d) without a
    fluid). ``peak_overlap`` and ``moving_grains`` are nan in samples written before they were
    recorded. Definitions in :mod:`pysed.measure`.
``/profiles``
    only with a fluid: ``z`` (nz) [d], the centres of the fluid grid's layers, from z = 0 (the
    box bottom, not the bed surface); ``time`` (one per sample) [sqrt(d/g)]; and per name in
    :data:`pysed.measure.PROFILES` a (time x nz) dataset: ``phi`` (phi/phi_b), ``u`` (u/u*),
    ``mixing_length`` (l/d), ``tau_f`` (tau_f/(rho_f u*^2)), ``tau_viscous`` (nu du/dz / u*^2),
    ``tau_turbulent`` ((l du/dz)^2 / u*^2), ``tau_p`` (1 - tau_f), ``grain_velocity`` [sqrt(g d)]
    (the drag-conductance weighted mean streamwise grain velocity) and ``flux_density``
    (phi u_p / phi_b [sqrt(g d)]). Stored gzip-compressed with the shuffle filter, one chunk per
    sample: any HDF5 reader decompresses them transparently. A run without a fluid has an empty
    ``/profiles``.
``/particles/all`` (H5MD 1.1 layout; ``/h5md`` holds ``version`` and the ``creator`` and ``author``)
    ``position/value`` (snapshots x N x 3) [d] and ``velocity/value`` [sqrt(g d)], each with
    ``step`` (int64) and ``time`` [sqrt(d/g)] per snapshot; ``diameter`` (N) [d]; ``fixed`` (N,
    uint8: 1 for the fixed bottom grains); ``box/edges`` (length_x, width_y, height_z) [d] with
    attributes ``dimension`` (3) and ``boundary`` (periodic, periodic, none). The group is always
    there; its snapshot datasets stay empty unless the run asks for snapshots
    (``snapshot_interval`` of :meth:`pysed.Simulation.run`, ``pysed run --snapshot-interval``).
``/checkpoint``
    the complete state between two steps. Attributes ``time`` [sqrt(d/g)], ``steps``,
    ``wall_seconds`` [s]. Subgroups, one dataset per array:

    - ``grains`` (N each): ``x``, ``y``, ``z`` [d]; ``vx``, ``vy``, ``vz`` [sqrt(g d)]; ``wx``,
      ``wy``, ``wz`` [sqrt(g/d)]; ``fx``, ``fy``, ``fz`` [m g] and ``tx``, ``ty``, ``tz`` [m g d]
      (the loads of the current step); ``diameter`` [d]; ``mass`` [m]; ``inv_mass`` [1/m] and
      ``inv_inertia`` [1/(m d^2)] (0 for fixed grains); ``fixed`` (uint8); ``drag_k``
      [m g / sqrt(g d)] and ``drag_ux``, ``drag_uy``, ``drag_uz`` [sqrt(g d)] (the semi-implicit
      drag: conductance and fluid velocity at the grain; empty where no drag was applied, as in
      ``/bed/grains`` and without a fluid); with sleeping on,
      ``sleep_state`` and ``sleep_clock`` [sqrt(d/g)];
    - ``history``, the contact springs: per pair with a nonzero spring ``pair_i``, ``pair_j``
      (int32), ``shift_x``, ``shift_y`` (int8, the periodic image of j), ``tangential_*`` and
      ``rolling_*`` [d]; per grain ``wall_tangential_*`` and ``wall_rolling_*`` [d];
    - ``fluid`` (only with a fluid): the column on its grid, ``u``, ``tau``, ``mixing_length`` on
      the nz + 1 faces, ``phi``, ``conductance``, ``grain_velocity``, ``dtau_dz``,
      ``sum_volume``, ``sum_conductance``, ``sum_conductance_velocity``, ``column_u`` on the nz
      layers (with sleeping on also ``frozen_volume``, ``frozen_conductance``, ``frozen``), and
      the attributes ``time``, ``column_time``, ``column_step``, ``last_update_time``,
      ``samples``, ``calls``, ``updates``. Internal state for restarting, not a measurement: the
      profiles are in ``/profiles``.

    It is written as ``/checkpoint-new``, flushed and synced to disk (fsync), marked ``complete``
    (an attribute, synced again), then moved over ``/checkpoint``, so a kill at any moment leaves a complete checkpoint in
    the file (``/checkpoint-new`` is read when ``/checkpoint`` is missing, and only once marked
    complete). A resume reads nothing written after the checkpoint (the samples after it are
    dropped and written again), so a kill in the middle of a sample's flush, which can leave that
    sample's rows torn, does not keep a run from going on.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import subprocess
import time as _time
from typing import Any, Optional

import h5py
import numpy as np

from . import _core, measure
from ._options import to_dict, from_dict
from .statistics import mean_and_error

FORMAT = "pysed-run"
FORMAT_VERSION = 1
_SERIES = measure.SCALARS + ("steps", "wall_seconds", "peak_overlap", "moving_grains")


def git_commit() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    for where in (here, os.getcwd()):
        try:
            out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=5)
            if out.returncode == 0 and out.stdout.strip():
                return out.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            pass
    return "unknown"


def scene_to_json(scene: _core.Scene) -> str:
    return json.dumps(to_dict(scene), sort_keys=True)


def scene_from_json(text: str) -> _core.Scene:
    scene = _core.Scene()
    from_dict(scene, json.loads(text), "scene")
    scene.validate()
    return scene


def _write_dict(group: h5py.Group, values: dict) -> None:
    for key, value in values.items():
        if isinstance(value, dict):
            _write_dict(group.create_group(key), value)
        elif isinstance(value, np.ndarray):
            group.create_dataset(key, data=value)
        else:
            group.attrs[key] = value


def _read_dict(group: h5py.Group) -> dict:
    out: dict[str, Any] = {k: (v.item() if hasattr(v, "item") else v) for k, v in group.attrs.items()}
    for key, item in group.items():
        out[key] = _read_dict(item) if isinstance(item, h5py.Group) else item[()]
    return out


class RunFile:
    """Writes a run to ``path`` (see the module docstring for the layout)."""

    def __init__(self, path: str | os.PathLike, sim, *, resume: bool = False, sample_interval: float = 0.5,
                 checkpoint_interval: float = 50.0, snapshot_interval: Optional[float] = None) -> None:
        self.path = os.fspath(path)
        self.sim = sim
        if resume:
            self.h5 = h5py.File(self.path, "r+")
            self.h5.attrs["status"] = "running"
            ts = self.h5["timeseries"]
            for name in _SERIES:  # a series added since the file was written: nan for the samples before
                if name not in ts:
                    ts.create_dataset(name, data=np.full(ts["time"].shape[0], math.nan), maxshape=(None,),
                                      dtype="f8", chunks=(1024,))
            return
        if sim.scene is None:
            raise _core.ParameterError("output: a run file needs a Simulation built from a Scene")
        self.h5 = h5py.File(self.path, "w")
        a = self.h5.attrs
        a["format"], a["format_version"] = FORMAT, FORMAT_VERSION
        a["pysed_version"], a["git_commit"] = _core.__version__, git_commit()
        a["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        a["scene"] = scene_to_json(sim.scene)
        started_from = getattr(sim, "_started_from", None)
        if started_from:  # (pysed.from_checkpoint: the state this run started from)
            a["started_from"] = json.dumps(started_from, sort_keys=True)
        if getattr(sim, "soft_contact_warning", ""):  # (pysed.SoftContactWarning when it was built)
            a["soft_contact_warning"] = sim.soft_contact_warning
        a["status"], a["wall_seconds"] = "running", 0.0
        a["sample_interval"], a["checkpoint_interval"] = float(sample_interval), float(checkpoint_interval)
        a["snapshot_interval"] = float(snapshot_interval) if snapshot_interval else 0.0
        bed = self.h5.create_group("bed")
        _write_dict(bed.create_group("grains"), sim.bed.grains.state())
        for key in ("volume_fraction", "surface_height", "bottom_height", "seed"):
            bed.attrs[key] = getattr(sim.bed, key)
        ts = self.h5.create_group("timeseries")
        for name in _SERIES:
            ts.create_dataset(name, shape=(0,), maxshape=(None,), dtype="f8", chunks=(1024,))
        nz = len(sim.fluid.z) - 1 if sim.fluid is not None else 0
        pr = self.h5.create_group("profiles")
        if nz:
            z = np.asarray(sim.fluid.z)
            pr.create_dataset("z", data=0.5 * (z[1:] + z[:-1]))
            pr.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8", chunks=(256,))
            # one chunk per sample, compressed (lossless; a third of the size): each sample's chunk is
            # written once, at its flush, and never rewritten as a chunk of several rows would be
            for name in measure.PROFILES:
                pr.create_dataset(name, shape=(0, nz), maxshape=(None, nz), dtype="f8", chunks=(1, nz),
                                  compression="gzip", shuffle=True)
        h5md = self.h5.create_group("h5md")
        h5md.attrs["version"] = np.array([1, 1])
        h5md.create_group("creator").attrs.update({"name": "pysed", "version": _core.__version__})
        h5md.create_group("author").attrs["name"] = os.environ.get("USER", "pysed user")
        part = self.h5.create_group("particles/all")
        g = sim.grains
        n = len(g)
        part.create_dataset("diameter", data=np.asarray(g.diameter))
        part.create_dataset("fixed", data=np.asarray(g.fixed))
        box = part.create_group("box")
        box.attrs["dimension"], box.attrs["boundary"] = 3, np.array([b"periodic", b"periodic", b"none"])
        d = sim.options.domain
        box.create_dataset("edges", data=np.array([d.length_x, d.width_y, d.height_z]))
        for name in ("position", "velocity"):
            grp = part.create_group(name)
            grp.create_dataset("value", shape=(0, n, 3), maxshape=(None, n, 3), dtype="f8", chunks=(1, n, 3))
            grp.create_dataset("step", shape=(0,), maxshape=(None,), dtype="i8")
            grp.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8")
        self.h5.flush()

    # --- appending
    @staticmethod
    def _append(ds: h5py.Dataset, value) -> None:
        ds.resize(ds.shape[0] + 1, axis=0)
        ds[-1] = value

    def sample(self, values: dict, profiles: Optional[dict]) -> None:
        ts = self.h5["timeseries"]
        for name in _SERIES:
            self._append(ts[name], values.get(name, math.nan))
        if profiles is not None and "time" in self.h5["profiles"]:
            pr = self.h5["profiles"]
            self._append(pr["time"], values["time"])
            for name in measure.PROFILES:
                self._append(pr[name], profiles[name])
        self.h5.flush()

    def snapshot(self) -> None:
        g, part = self.sim.grains, self.h5["particles/all"]
        for name, arrays in (("position", (g.x, g.y, g.z)), ("velocity", (g.vx, g.vy, g.vz))):
            grp = part[name]
            self._append(grp["value"], np.stack([np.asarray(a) for a in arrays], axis=1))
            self._append(grp["step"], self.sim.steps)
            self._append(grp["time"], self.sim.time)
        self.h5.flush()
        write_xdmf(self.path, self.h5)

    def checkpoint(self, wall_seconds: float) -> None:
        state = self.sim._sim.checkpoint()
        if "checkpoint-new" in self.h5:
            del self.h5["checkpoint-new"]
        grp = self.h5.create_group("checkpoint-new")
        grp.attrs["complete"] = False  # (until its data are on disk: see checkpoint_group)
        grp.attrs["time"], grp.attrs["steps"] = state["time"], state["steps"]
        grp.attrs["wall_seconds"] = wall_seconds
        _write_dict(grp.create_group("grains"), dict(state["grains"]))
        _write_dict(grp.create_group("history"), dict(state["history"]))
        if self.sim.fluid is not None:
            _write_dict(grp.create_group("fluid"), dict(self.sim.fluid.state()))
        self._sync()  # its data on disk before the mark says so (a crash of the machine, not only a kill)
        grp.attrs["complete"] = True
        self._sync()
        if "checkpoint" in self.h5:
            del self.h5["checkpoint"]
        self.h5.move("checkpoint-new", "checkpoint")
        self.h5.attrs["wall_seconds"] = wall_seconds
        self._sync()

    def _sync(self) -> None:
        """Flushes the file and has the system write it to disk (fsync): a flush alone survives a
        killed process, not a machine that stops (power, a VM taken away) before its cache is written."""
        self.h5.flush()
        try:
            os.fsync(self.h5.id.get_vfd_handle())
        except (OSError, TypeError, ValueError, RuntimeError):  # a driver without a file descriptor
            pass

    def close(self, status: str, wall_seconds: float) -> None:
        self.h5.attrs["status"] = status
        self.h5.attrs["wall_seconds"] = wall_seconds
        self._sync()  # (the final status on disk too: a "finished" lost would make the run look unfinished)
        self.h5.close()


def write_xdmf(path: str, h5: h5py.File) -> None:
    """An XDMF 3 sidecar (``path`` + ``.xdmf``) so ParaView shows the snapshots as points."""
    part = h5["particles/all"]
    nt, n = part["position/value"].shape[:2]
    name = os.path.basename(path)
    steps = []
    for t in range(nt):
        time = float(part["position/time"][t])
        hyper = lambda ds: (  # noqa: E731 - a slab of snapshot t
            f'<DataItem ItemType="HyperSlab" Dimensions="{n} 3" Type="HyperSlab">'
            f'<DataItem Dimensions="3 3" Format="XML">{t} 0 0 1 1 1 1 {n} 3</DataItem>'
            f'<DataItem Dimensions="{nt} {n} 3" NumberType="Float" Precision="8" Format="HDF">{name}:{ds}</DataItem>'
            '</DataItem>')
        steps.append(
            f'<Grid Name="t{t}" GridType="Uniform"><Time Value="{time:.17g}"/>'
            f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>'
            f'<Geometry GeometryType="XYZ">{hyper("/particles/all/position/value")}</Geometry>'
            f'<Attribute Name="velocity" AttributeType="Vector" Center="Node">'
            f'{hyper("/particles/all/velocity/value")}</Attribute>'
            f'<Attribute Name="diameter" AttributeType="Scalar" Center="Node">'
            f'<DataItem Dimensions="{n}" NumberType="Float" Precision="8" Format="HDF">{name}:/particles/all/diameter'
            '</DataItem></Attribute></Grid>')
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0"><Domain>'
            '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">'
            + "".join(steps) + "</Grid></Domain></Xdmf>\n")
    tmp = path + ".xdmf.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path + ".xdmf")


def checkpoint_group(h5: h5py.File) -> Optional[str]:
    """The name of a run file's complete checkpoint: ``checkpoint``, or ``checkpoint-new`` where a
    run was killed after ``/checkpoint`` was deleted and before ``/checkpoint-new`` took its name
    (it was flushed whole and marked ``complete`` before that delete: see
    :meth:`RunFile.checkpoint`; files written before the mark have none and are trusted, as
    then); None: no checkpoint, or only a first one that a kill left half written."""
    if "checkpoint" in h5:
        return "checkpoint"
    if "checkpoint-new" in h5 and bool(h5["checkpoint-new"].attrs.get("complete", True)):
        return "checkpoint-new"
    return None


def resume_info(path: str | os.PathLike) -> tuple[dict, float]:
    """(the file's attributes, its checkpoint time; NaN without a checkpoint) of a run file, read
    from its attributes and its checkpoint's alone: what a sweep needs to decide whether a point
    can go on from its file, without reading the samples (those after the checkpoint, which a
    resume drops, may be torn by a kill in the middle of their flush)."""
    with h5py.File(os.fspath(path), "r", locking=False) as h5:
        if h5.attrs.get("format") != FORMAT:
            raise _core.IoError(f"{os.fspath(path)}: not a pysed run file")
        attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in h5.attrs.items()}
        ck = checkpoint_group(h5)
        return attrs, (float(h5[ck].attrs["time"]) if ck else math.nan)


def rows_until(times, t: float) -> int:
    """How many rows of a run file's growing datasets lie at or before time ``t`` (their time axis
    ``times``, a dataset or its array, which grows one row per sample): the rows a resume or a
    carry keeps."""
    return int((times[()] <= t + 1e-12).sum())


def load_checkpoint(path: str | os.PathLike):
    """(scene, bed, checkpoint dict, attributes) from a run file."""
    with h5py.File(os.fspath(path), "r", locking=False) as h5:
        if h5.attrs.get("format") != FORMAT:
            raise _core.IoError(f"{os.fspath(path)}: not a pysed run file (no format = '{FORMAT}' attribute)")
        name = checkpoint_group(h5)
        if name is None:
            raise _core.IoError(f"{os.fspath(path)}: no checkpoint in the file: nothing to resume from")
        scene = scene_from_json(h5.attrs["scene"])
        b = h5["bed"]
        bed = _core.Bed.from_state(scene.bed.domain, _read_dict(b["grains"]), float(b.attrs["volume_fraction"]),
                                   float(b.attrs["surface_height"]), float(b.attrs["bottom_height"]),
                                   int(b.attrs["seed"]))
        ck = _read_dict(h5[name])
        attrs = dict(h5.attrs)
    return scene, bed, ck, attrs


def _nanmax(values) -> float:
    """The largest finite value (nan if none: a file written before the series existed)."""
    v = np.asarray(values if values is not None else [], dtype=float)
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else math.nan


class Result:
    """A run file opened for reading (:func:`pysed.open`); works on a file a run is still writing
    (no HDF5 file lock is taken; what was flushed is read)."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = os.fspath(path)
        with h5py.File(self.path, "r", locking=False) as h5:
            if h5.attrs.get("format") != FORMAT:
                raise _core.IoError(f"{self.path}: not a pysed run file")
            self.attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in h5.attrs.items()}
            self.timeseries = {k: v[()] for k, v in h5["timeseries"].items()}
            self.profiles = {k: v[()] for k, v in h5["profiles"].items()}
            # a digest (pysed.validation.record) keeps no particles
            self.snapshots = int(h5["particles/all/position/value"].shape[0]) if "particles" in h5 else 0
            ck = checkpoint_group(h5)
            self.checkpoint_time = float(h5[ck].attrs["time"]) if ck else math.nan
        self.scene = scene_from_json(self.attrs["scene"])

    def estimate(self, name: str = "q_sat"):
        """Mean and standard error of a scalar over its steady part (:func:`pysed.statistics.mean_and_error`)."""
        return mean_and_error(self.timeseries[name])

    def summary(self) -> dict:
        q, n, u = self.estimate("q_sat"), self.estimate("n"), self.estimate("ubar")
        f = self.scene.fluid
        t = self.timeseries["time"]
        steps = self.timeseries["steps"]
        summary = {"q_sat": q.mean, "q_sat_stderr": q.stderr, "n": n.mean, "n_stderr": n.stderr, "ubar": u.mean,
                   "ubar_stderr": u.stderr, "shields": f.shields, "density_ratio": f.density_ratio,
                   "grain_reynolds": f.galileo_number, "time": float(t[-1]) if len(t) else 0.0,
                   "steps": int(steps[-1]) if len(steps) else 0,
                   "wall_seconds": float(self.attrs.get("wall_seconds", 0.0)),
                   "steady_from_time": float(t[q.start]) if len(t) else 0.0, "samples": q.samples,
                   "q_sat_drift": q.drift,
                   "status": self.attrs.get("status"), "preset": self.scene.preset, "size": self.scene.size,
                   "settings": self.scene.settings,
                   "bed_eroded_at": float(self.attrs.get("bed_eroded_at", math.nan)),
                   "peak_overlap": _nanmax(self.timeseries.get("peak_overlap")),
                   "soft_contact_warning": str(self.attrs.get("soft_contact_warning", ""))}
        return measure.at_rest(summary, self.transport_ceased_at())

    def transport_ceased_at(self) -> float:
        """When the run's bed came to rest for good (nan: transport went on to its end), from the
        ``moving_grains`` series (see :func:`pysed.measure.ceased_since`)."""
        ts = self.timeseries
        if "moving_grains" not in ts or not self.scene.with_fluid:
            return math.nan
        return measure.ceased_since(ts["time"], ts["moving_grains"], measure.cessation_span(self.scene))

    def to_xarray(self):
        """Time series and profiles as an ``xarray.Dataset`` (coordinates ``time``, ``profile_time``, ``z``)."""
        import xarray as xr
        ts = {k: ("time", v) for k, v in self.timeseries.items() if k != "time"}
        ds = xr.Dataset(ts, coords={"time": self.timeseries["time"]})
        if "z" in self.profiles:
            for k in measure.PROFILES:
                ds[k] = (("profile_time", "z"), self.profiles[k])
            ds = ds.assign_coords(z=self.profiles["z"], profile_time=self.profiles["time"])
        ds.attrs.update({k: v for k, v in self.attrs.items() if isinstance(v, (str, int, float))})
        return ds


def open_run(path: str | os.PathLike) -> Result:
    return Result(path)


__all__ = ["FORMAT", "Result", "RunFile", "checkpoint_group", "load_checkpoint", "open_run", "resume_info",
           "rows_until", "scene_from_json", "scene_to_json", "write_xdmf"]
