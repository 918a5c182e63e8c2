"""The DEM engine, driven from Python."""
from __future__ import annotations

import inspect
import math
import os
from typing import Any, Callable, Mapping, Optional, Sequence, Union

from . import _core
from ._options import as_float, as_int, contact_options, domain_options


class BedErodedWarning(UserWarning):
    """The bed was eroded down to its fixed bottom layer during a run: the flux is then limited by
    the supply of grains and is not the saturated flux (see :meth:`Simulation.run`)."""


class SoftContactWarning(UserWarning):
    """The scene's contacts may be too soft for a long run: the fastest impacts and pile-ups of
    developed transport (about 10 u*, see :func:`pysed.scenes.estimate_impacts`) would overlap past
    the run's stop, ``simulation.max_overlap_fraction``. The run is built (short runs may well
    finish); the message names the stiffness that keeps those impacts near 2/3 of the stop."""


class TransportCeasedWarning(UserWarning):
    """No grain has moved for :func:`pysed.measure.cessation_span` (50 sqrt(d/g) plus 5 fluid
    averaging times, at least 20 samples): the bed has come to rest, the saturated flux is 0 (see
    :meth:`Simulation.run`)."""


def _outside_pysed() -> int:
    """The warnings.warn stacklevel, for a warning raised in the caller of this function, that names
    the first frame outside the pysed package (the user's line, also through from_checkpoint,
    resume or a sweep)."""
    import sys
    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    frame, level = sys._getframe(1), 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package):
        frame, level = frame.f_back, level + 1
    return level


def _short(value: Any, limit: int = 60) -> str:
    """repr(value), cut to ``limit`` characters, for a message naming a bad value."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


#: The bed counts as eroded when less than this thickness of mobile bed [d] is left above the top of
#: the fixed grains (the bed surface is where phi = phi_b / 2).
EROSION_MARGIN = 1.0


def check_run_arguments(until: Union[float, str], *, time: float = 0.0, resumed: bool = False, rtol: float = 0.05,
                        quantity: str = "q_sat", min_time: float = 20.0, max_time: float = 1e4,
                        sample_interval: float = 0.5, checkpoint_interval: float = 50.0,
                        snapshot_interval: Optional[float] = None, stop: Any = None) -> tuple:
    """:meth:`Simulation.run`'s arguments checked (ParameterError naming the argument, its value and
    the allowed range), for a simulation at ``time`` (``resumed``: it has samples already, so
    ``until`` may equal ``time``); returns (end time, whether ``until`` is "converged"). The CLI
    calls it before it builds the bed."""
    converged = isinstance(until, str)
    if converged and until != "converged":
        raise _core.ParameterError(f"until = {until!r} is invalid: a time (sqrt(d/g)) or 'converged'")
    for name, value in (("sample_interval", sample_interval), ("checkpoint_interval", checkpoint_interval),
                        ("min_time", min_time), ("max_time", max_time)):
        if not 0 < as_float(name, value) < math.inf:
            raise _core.ParameterError(f"{name} = {value!r} is invalid: must be a finite time > 0 [sqrt(d/g)]")
    if not 0 < as_float("rtol", rtol) < 1:
        raise _core.ParameterError(f"rtol = {rtol!r} is invalid: must be in (0, 1) (a relative standard error)")
    if snapshot_interval is not None and not 0 < as_float("snapshot_interval", snapshot_interval) < math.inf:
        raise _core.ParameterError(f"snapshot_interval = {snapshot_interval!r} is invalid: must be a finite "
                                   "time > 0 or None")
    if stop is not None and not callable(stop):
        raise _core.ParameterError(f"stop = {stop!r} is invalid: must be a function returning True to stop, or None")
    if converged:
        if float(min_time) > float(max_time):
            raise _core.ParameterError(f"min_time = {min_time!r} exceeds max_time = {max_time!r}: a run that must "
                                       "sample at least min_time but stop at max_time can never converge")
        end = float(max_time)
    else:
        end = as_float("until", until)
        resumed_at_end = end == time and resumed  # only closes the file
        if not math.isfinite(end) or (end <= time and not resumed_at_end):
            raise _core.ParameterError(f"until = {until!r} is invalid: must be a finite time after the current "
                                       f"t = {time:g} [sqrt(d/g)] (or 'converged')")
    if quantity not in ("q_sat", "n", "ubar"):
        raise _core.ParameterError(f"quantity = {quantity!r} is unknown; valid: 'n', 'q_sat', 'ubar'")
    return end, converged


class Terminated(KeyboardInterrupt):
    """A run (or a command) stopped by SIGTERM: like Ctrl-C, it checkpointed first (exit status 143)."""


class Simulation:
    """Grains moved by the DEM core (velocity Verlet with rotation).

    ``Simulation(scene)`` builds a whole run from a :class:`pysed.Scene` (see :mod:`pysed.scenes`):
    it prepares the scene's bed (or uses ``bed=`` if given), applies its DEM options and couples its
    fluid (:attr:`fluid`); ``threads`` may override the scene's; the other keywords below are for
    grains given directly.

    Parameters
    ----------
    grains: a :class:`pysed.Scene`, a :class:`pysed.Bed` (its grains and domain are used) or
        :class:`pysed.Grains`.
    domain: box options (required when ``grains`` is not a Bed), see :func:`pysed.prepare_bed`.
    contact: contact-law options, see :mod:`pysed.contact`.
    time_step: [sqrt(d/g)]; default ``time_step_fraction`` (1/20) of the binary contact time.
    skin: Verlet skin [d] (0.2).
    neighbour_rebuild: ``"moved"`` (default): when grains have moved more than skin/2, only they are
        searched for neighbours again (the whole list when more than 1/8 of them did); ``"all"``: the
        whole list is rebuilt. The same contacts; forces differ by rounding (summation order).
    gravity: (gx, gy, gz) in units of g; tilt it to model an incline.
    density_ratio: rho_p / rho_f for buoyancy; ``inf`` (default) means no fluid.
    threads: OpenMP threads; results do not depend on it.
    sleep: grain sleeping, e.g. ``{"speed": 1e-3, "duration": 1.0, "drag_fraction": 0.1}`` (given means
        enabled; see :class:`pysed.SleepOptions`); a scene sets it as ``simulation={"sleep": {...}}``.
    """

    def __init__(self, grains: Union[_core.Scene, _core.Bed, _core.Grains], *,
                 bed: Optional[_core.Bed] = None,
                 domain: Optional[Mapping[str, Any]] = None,
                 contact: Optional[Mapping[str, Any]] = None,
                 time_step: Optional[float] = None, time_step_fraction: float = 1.0 / 20.0,
                 skin: float = 0.2, neighbour_rebuild: str = "moved", gravity: Sequence[float] = (0.0, 0.0, -1.0),
                 density_ratio: float = math.inf, threads: int = 1,
                 max_overlap_fraction: float = 0.25, sleep: Optional[Mapping[str, Any]] = None) -> None:
        self.bed: Optional[_core.Bed] = None
        self.fluid: Optional[_core.CoupledFluid] = None
        self.scene: Optional[_core.Scene] = None
        #: The SoftContactWarning's message when the scene's contacts may be too soft for the fastest
        #: impacts of a long run ("" when not, or without a scene); a run file keeps it as an attribute.
        self.soft_contact_warning: str = ""
        if isinstance(grains, _core.Scene):
            scene = grains
            given = dict(domain=domain, contact=contact, time_step=time_step, time_step_fraction=time_step_fraction,
                         skin=skin, neighbour_rebuild=neighbour_rebuild, gravity=gravity, density_ratio=density_ratio,
                         max_overlap_fraction=max_overlap_fraction, sleep=sleep)
            for key, value in given.items():  # the keywords for grains given directly: a scene has its own
                default = _DIRECT_DEFAULTS[key]
                same = value is default or (isinstance(value, (tuple, list)) and tuple(value) == default) or \
                    (not isinstance(value, (tuple, list, Mapping)) and value == default)
                if not same:
                    where = {"domain": "domain={...}", "contact": "contact={...}",
                             "density_ratio": "fluid={'density_ratio': ...}"}.get(key, f"simulation={{'{key}': ...}}")
                    raise _core.ParameterError(
                        f"Simulation(scene): {key} = {value!r} is not used with a scene, whose own settings apply: "
                        f"give it when the scene is made ({where}, see pysed.scenes.preset)")
            if threads != 1:
                o = scene.simulation
                o.threads = as_int("threads", threads, 1, 256)
                scene.simulation = o
                b = scene.bed
                b.threads = o.threads
                scene.bed = b
            if bed is not None and not isinstance(bed, _core.Bed):
                raise _core.ParameterError(f"bed: expected a pysed.Bed, got {type(bed).__name__}")
            self.scene = scene
            self.bed, self._sim, self.fluid, soft = _core.build_run(scene, bed)
            self.soft_contact_warning = soft
            if soft:
                import warnings
                warnings.warn(soft, SoftContactWarning, stacklevel=_outside_pysed())
            return
        if bed is not None:
            raise _core.ParameterError("bed: only used with a Scene (pass the Bed as the first argument)")
        opts = _core.SimulationOptions()
        if isinstance(grains, _core.Bed):
            opts.domain = grains.domain if domain is None else domain_options(domain)
            state = grains.grains
        elif isinstance(grains, _core.Grains):
            if domain is None:
                raise _core.ParameterError("domain: required when grains is not a Bed")
            opts.domain = domain_options(domain)
            state = grains
        else:
            raise _core.ParameterError(
                f"grains: expected a pysed.Scene, pysed.Bed or pysed.Grains, got {type(grains).__name__}")
        opts.contact = contact_options(contact)
        if time_step is None:
            opts.time_step = math.nan  # the core's "default": time_step_fraction * t_c
        else:
            opts.time_step = as_float("time_step", time_step)
            if not opts.time_step > 0 or math.isinf(opts.time_step):
                raise _core.ParameterError(
                    f"time_step = {time_step!r} is invalid: must be a finite number > 0 (sqrt(d/g)), "
                    "or None for the default")
        opts.time_step_fraction = as_float("time_step_fraction", time_step_fraction)
        opts.skin = as_float("skin", skin)
        opts.neighbour_rebuild = str(neighbour_rebuild)
        if isinstance(gravity, (str, bytes)) or not hasattr(gravity, "__len__") or len(gravity) != 3:
            raise _core.ParameterError(f"gravity = {gravity!r} is invalid: must be 3 numbers (g)")
        opts.gravity_x, opts.gravity_y, opts.gravity_z = (as_float("gravity", g) for g in gravity)
        if not all(-10.0 <= g <= 10.0 for g in (opts.gravity_x, opts.gravity_y, opts.gravity_z)):
            raise _core.ParameterError(f"gravity = {tuple(gravity)!r} is invalid: each component must be a finite "
                                       "number in [-10, 10] (g)")
        opts.density_ratio = as_float("density_ratio", density_ratio)
        opts.threads = as_int("threads", threads, 1, 256)
        opts.max_overlap_fraction = as_float("max_overlap_fraction", max_overlap_fraction)
        if sleep is not None:
            from ._options import fill
            if not isinstance(sleep, Mapping):
                raise _core.ParameterError(f"sleep = {sleep!r} is invalid: a dict of sleep options (see pysed.SleepOptions)")
            so = fill(_core.SleepOptions(), {"enabled": True, **dict(sleep)}, "sleep")
            so.validate()
            opts.sleep = so
        self._sim = _core.Simulation(opts, state)

    # --- running
    def step(self, n: int = 1) -> None:
        """Advances ``n`` time steps."""
        self._sim.step(as_int("n", n, 0, 2 ** 62))

    def run_until(self, t: float) -> None:
        """Steps until the simulated time reaches ``t`` [sqrt(d/g)]."""
        self._sim.run_until(as_float("t", t))

    def add_fluid(self, options: Optional[_core.FluidOptions] = None, **kwargs: Any) -> _core.CoupledFluid:
        """Couples the grains to the fluid column (see :func:`pysed.fluid.options`; keywords are
        passed to it). The fluid's density ratio should match this simulation's ``density_ratio``
        (buoyancy): a mismatch is an error. Returns the fluid (profiles ``z``, ``u``, ...)."""
        from .fluid import options as fluid_options
        if options is not None and not isinstance(options, _core.FluidOptions):
            raise _core.ParameterError(f"options = {options!r} is invalid: a pysed.FluidOptions (pysed.fluid.options) "
                                       "or None with keywords")
        if options is not None and kwargs:
            raise _core.ParameterError(f"add_fluid: give options or keywords, not both (keywords: {', '.join(kwargs)})")
        opts = options if options is not None else fluid_options(**kwargs)
        if opts.density_ratio != self.options.density_ratio:
            raise _core.ParameterError(
                f"density_ratio = {self.options.density_ratio!r} of the simulation differs from the fluid's "
                f"{opts.density_ratio!r}: pass density_ratio={opts.density_ratio!r} to Simulation")
        return self._sim.add_fluid(opts)

    def add_body_force(self, *, z_min: float, acceleration_x: float) -> None:
        """A horizontal force ``mass * acceleration_x`` [m g] on every mobile grain above ``z_min`` [d]."""
        self._sim.add_horizontal_body_force(as_float("z_min", z_min), as_float("acceleration_x", acceleration_x))

    # --- state
    @property
    def grains(self) -> _core.Grains:
        """The grain state; its arrays are zero-copy numpy views (writes change the simulation)."""
        return self._sim.grains

    @property
    def time(self) -> float:
        return self._sim.time

    @property
    def steps(self) -> int:
        return self._sim.steps

    @property
    def time_step(self) -> float:
        return self._sim.time_step

    @property
    def contact_time(self) -> float:
        """Binary contact time of the two smallest grains [sqrt(d/g)]."""
        return self._sim.contact_time

    @property
    def stable_time_step(self) -> float:
        return self._sim.stable_time_step

    @property
    def options(self) -> _core.SimulationOptions:
        return self._sim.options

    def kinetic_energy(self) -> float:
        return self._sim.kinetic_energy()

    def potential_energy(self) -> float:
        return self._sim.potential_energy()

    def phase_times(self) -> dict[str, float]:
        """Wall seconds per phase since the last :meth:`reset_phase_times`: neighbours, contacts,
        integration, external (all force terms); with a fluid, external splits into fluid_forces
        (drag, Archimedes shear and the coupling sums, per grain) and fluid_solve (the column)."""
        p = self._sim.phase_times
        out = {"neighbours": p.neighbours, "contacts": p.contacts,
               "integration": p.integration, "external": p.external}
        if self.fluid is not None:
            out["fluid_solve"] = self.fluid.solve_seconds
            out["fluid_forces"] = max(p.external - self.fluid.solve_seconds, 0.0)
        return out

    def reset_phase_times(self) -> None:
        self._sim.reset_phase_times()
        if self.fluid is not None:
            self.fluid.reset_times()

    @property
    def pair_count(self) -> int:
        return self._sim.pair_count

    @property
    def neighbour_builds(self) -> int:
        return self._sim.neighbour_builds

    @property
    def neighbour_refreshes(self) -> int:
        """Partial rebuilds of the neighbour list (only the grains that moved more than skin/2)."""
        return self._sim.neighbour_refreshes

    def overlaps(self) -> dict:
        """The touching pairs' overlaps now, as fractions of the smaller diameter: ``contacts``,
        ``max_fraction``, ``mean_fraction``, ``worst_pair`` (a stability diagnostic)."""
        return dict(self._sim.overlaps())

    @property
    def peak_overlap(self) -> float:
        """The largest overlap any evaluated contact (grain-grain or grain-wall) reached in a step
        since the simulation was built or restored, or since :meth:`reset_peak_overlap` [d]: how
        close the run came to the stop at ``max_overlap_fraction`` of the smaller diameter (the
        fastest impacts happen between samples, where :meth:`overlaps` does not see them). Contacts
        between two sleeping grains are not evaluated and do not count. :meth:`run` reads and resets
        it at each sample: the values go to ``peak_overlap`` in the run file's time series, the
        largest of the simulation's runs so far to the summary's ``peak_overlap``."""
        return self._sim.peak_overlap

    def reset_peak_overlap(self) -> None:
        self._sim.reset_peak_overlap()

    @property
    def sleeping(self) -> int:
        """Grains asleep now (0 with sleeping off; fixed grains not counted)."""
        return self._sim.sleeping

    # --- runs with measurements and a run file
    def run(self, until: Union[float, str], *, output: Optional[str] = None, rtol: float = 0.05,
            quantity: str = "q_sat", min_time: float = 20.0, max_time: float = 1e4,
            sample_interval: float = 0.5, checkpoint_interval: float = 50.0,
            snapshot_interval: Optional[float] = None, progress: bool = False,
            stop: Optional[Callable[[], bool]] = None) -> dict:
        """Runs with measurements (see :mod:`pysed.measure`), optionally into a run file.

        Parameters
        ----------
        until: a time [sqrt(d/g)], or ``"converged"``: until ``quantity``'s standard error over its
            steady part (:mod:`pysed.statistics`) is below ``rtol`` of its mean and the series has
            stopped drifting (:meth:`pysed.statistics.Estimate.converged`: the two halves of the
            steady part agree, the steady part is at least 3 times the transient cut off, at least
            10 autocorrelation times sampled), after at least ``min_time`` of sampling and at most
            up to ``max_time``.
        output: the HDF5 run file (layout in :mod:`pysed.runfile`); needs a Simulation built from a
            Scene. A checkpoint is written every ``checkpoint_interval``, at the end and on Ctrl-C
            (the current sample is finished first; then ``KeyboardInterrupt`` propagates after the
            file is closed cleanly). Resuming from any of them is bit-identical to not stopping.
        sample_interval: time between samples of the scalars and profiles; ``snapshot_interval``:
            between particle snapshots (None: none).
        progress: a tqdm bar with the simulated time, ETA and the current flux.
        stop: polled after every sample; when it returns True the run stops as after Ctrl-C (a
            checkpoint, status "interrupted") but returns normally, with ``status`` in the summary
            (used by :func:`pysed.sweep` to stop the points in flight).

        Returns
        -------
        dict
            The summary: q_sat, q_sat_stderr, q_sat_drift (the two halves of its steady part apart
            in standard errors, :func:`pysed.statistics.drift_score`: beyond 2 the flux was still
            drifting), n, ubar (with errors), time, steps, wall_seconds,
            bed_eroded_at, transport_ceased_at, peak_overlap (the largest contact overlap in any step [d],
            see :attr:`peak_overlap`); with ``until="converged"`` also ``converged``: True when the
            stopping rule (or the bed's coming to rest) ended the run, False when ``max_time`` (or an
            interruption) did.

        A bed that comes to rest (no grain faster than a tenth of its settling velocity for
        :func:`pysed.measure.cessation_span`, 50 sqrt(d/g) plus 5 fluid averaging times, and at least
        20 samples) is detected
        the same way: a :class:`TransportCeasedWarning`, ``transport_ceased_at`` (the time from which
        nothing moved; nan while transport goes on) in the summary and the run file, and Q = 0, n =
        0, ubar = nan, the steady state being rest. With the steady fluid column nothing restarts it,
        so a ``"converged"`` run stops there; with the transient column it runs on.

        A bed eroded down to its fixed bottom (less than :data:`EROSION_MARGIN` of mobile bed left above
        the fixed grains) is detected at the sample where it happens: a :class:`BedErodedWarning` says
        when and what to change, the summary's ``bed_eroded_at`` (and the run file's attribute of that
        name) holds the time (nan when the bed held), and sweeps and the validation report leave such a
        point out of their fits and list it, since its flux is supply-limited, not saturated.
        """
        from .runfile import RunFile
        end, converged = check_run_arguments(until, time=self.time, resumed=bool(getattr(self, "_series", None)),
                                             rtol=rtol, quantity=quantity, min_time=min_time, max_time=max_time,
                                             sample_interval=sample_interval, checkpoint_interval=checkpoint_interval,
                                             snapshot_interval=snapshot_interval, stop=stop)
        file = getattr(self, "_resumed_file", None)
        if output is not None and file is None:
            file = RunFile(output, self, sample_interval=sample_interval, checkpoint_interval=checkpoint_interval,
                           snapshot_interval=snapshot_interval)
        return self._run_loop(file, end, converged, rtol, quantity, min_time, sample_interval, checkpoint_interval,
                              snapshot_interval, progress, stop)

    def _run_loop(self, file, end, converged, rtol, quantity, min_time, sample_interval, checkpoint_interval,
                  snapshot_interval, progress, stop=None) -> dict:
        import time as _time

        from . import measure
        from .statistics import mean_and_error
        phi_b = self.bed.volume_fraction if self.bed is not None else 0.6
        s = self.options.density_ratio
        series = getattr(self, "_series", None) or {k: [] for k in ("time", "q_sat", "n", "ubar", "moving_grains")}
        series.setdefault("moving_grains", [math.nan] * len(series["time"]))  # nan: counted as moving
        self._series = series
        wall0 = _time.perf_counter() - getattr(self, "_wall_before", 0.0)
        fixed_top = measure.fixed_top(self)
        # ceased transport: detected only with a fluid (without one nothing drives the grains)
        moving_speed = measure.moving_speed(self.scene if self.fluid is not None else None)
        rest_span = measure.cessation_span(self.scene) if self.fluid is not None else math.inf
        # a converged run stops when the bed has come to rest, unless the fluid column has inertia (a
        # transient column recovers from the grains' drag over hundreds of sqrt(d/g) and may restart them)
        stop_at_rest = converged and self.fluid is not None and self.scene.fluid.column == "steady"
        warned_rest = False
        if file is not None and "bed_eroded_at" in file.h5.attrs:
            self._bed_eroded_at = float(file.h5.attrs["bed_eroded_at"])

        def next_multiple(t, every):
            return (math.floor(t / every + 1e-9) + 1) * every

        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=end, initial=self.time, unit="t", bar_format="{l_bar}{bar}| t={n:.1f}/{total:.0f} "
                       "[{elapsed}<{remaining}] {postfix}")
        status = "finished"
        reached = False  # with until="converged": whether the stopping rule ended the run
        next_checkpoint = next_multiple(self.time, checkpoint_interval)
        next_snapshot = next_multiple(self.time, snapshot_interval) if snapshot_interval else math.inf
        if file is not None and snapshot_interval and self.steps == 0:
            file.snapshot()
        # Ctrl-C or SIGTERM (a batch scheduler's time limit, a shutdown): the first one finishes the
        # current sample, writes a checkpoint and stops (a second one stops at once). Every sample
        # canonicalizes the neighbour list, in every run, so a checkpoint at any sample is a state
        # the uninterrupted run also went through: resuming from it is bit-identical to not having
        # stopped. A second signal between samples (`at_sample` False: the state is not a sample's,
        # or the sample is half written) writes no checkpoint: the last one stays where a resume
        # goes on, and the rows after it are dropped then.
        import signal
        import threading
        interrupted = []
        previous = {}
        if threading.current_thread() is threading.main_thread():
            def on_signal(signum, frame):
                if interrupted:
                    raise KeyboardInterrupt
                interrupted.append(signum)
            for sig in (signal.SIGINT, signal.SIGTERM):
                previous[sig] = signal.signal(sig, on_signal)
        at_sample = True
        try:
            while self.time < end - 1e-9:
                t_sample = min(next_multiple(self.time, sample_interval), end)
                at_sample = False
                before = self.steps
                self._sim.run_until(t_sample)
                if self.steps == before:
                    self._sim.step(1)
                peak = self._sim.peak_overlap
                self._sim.reset_peak_overlap()
                self._sim.canonicalize()
                values = measure.scalars(self, phi_b, s, moving_speed)
                values["peak_overlap"] = peak
                self._peak_overlap = max(getattr(self, "_peak_overlap", 0.0), peak)
                values["steps"] = self.steps
                values["wall_seconds"] = _time.perf_counter() - wall0
                profiles = None
                if self.fluid is not None:
                    profiles = measure.profiles(self.fluid, phi_b)
                    values["bed_surface"] = measure.surface_height(profiles["phi"] * phi_b, profiles["z"], phi_b)
                else:
                    values["bed_surface"] = measure.bed_surface(self, phi_b)
                for k in series:
                    series[k].append(values[k])
                if (fixed_top is not None and values["bed_surface"] < fixed_top + EROSION_MARGIN
                        and math.isnan(getattr(self, "_bed_eroded_at", math.nan))):
                    self._bed_eroded_at = self.time
                    import warnings
                    thickness = self.scene.bed.thickness if self.scene is not None else math.nan
                    warnings.warn(
                        f"t = {self.time:.4g}: the bed is eroded down to its fixed bottom (bed surface at "
                        f"{values['bed_surface']:.3g} d, fixed grains up to {fixed_top:.3g} d): from here the flux is "
                        f"limited by the supply of grains and is not the saturated flux; use a thicker bed "
                        f"(bed.thickness = {thickness:g} now) or a lower Shields number", BedErodedWarning, stacklevel=3)
                    if file is not None:
                        file.h5.attrs["bed_eroded_at"] = self.time
                if file is not None:
                    file.sample(values, profiles)
                    if self.time >= next_snapshot - 1e-9:
                        file.snapshot()
                        next_snapshot = next_multiple(self.time, snapshot_interval)
                    if self.time >= next_checkpoint - 1e-9:
                        file.checkpoint(_time.perf_counter() - wall0)
                        next_checkpoint = next_multiple(self.time, checkpoint_interval)
                at_sample = True
                if bar is not None:
                    bar.update(min(self.time, end) - bar.n)
                    bar.set_postfix_str(f"Q={values['q_sat']:.4g}")
                ceased_at = measure.ceased_since(series["time"], series["moving_grains"], rest_span)
                if math.isfinite(ceased_at) and not warned_rest:
                    import warnings
                    warned_rest = True
                    f = self.scene.fluid
                    warnings.warn(
                        f"t = {self.time:.4g}: no grain has moved faster than {moving_speed:.3g} sqrt(g d) (a tenth "
                        f"of the settling velocity) since t = {ceased_at:.4g}: transport has ceased at Shields {f.shields:g} "
                        "(below the threshold this bed sustains, or near it and died out), the saturated flux is 0"
                        + ("; the run stops" if stop_at_rest else ""), TransportCeasedWarning, stacklevel=3)
                elif not math.isfinite(ceased_at):
                    warned_rest = False
                if interrupted:
                    raise KeyboardInterrupt
                if stop_at_rest and math.isfinite(ceased_at):
                    reached = True
                    break
                if stop is not None and stop():
                    status = "interrupted"
                    break
                if converged and self.time - series["time"][0] >= min_time:
                    if mean_and_error(series[quantity]).converged(rtol):
                        reached = True
                        break
        except KeyboardInterrupt:
            status = "interrupted"
            for sig in previous:  # (a further signal must not tear the checkpoint written now)
                signal.signal(sig, signal.SIG_IGN)
            if file is not None and file.h5.id.valid:
                by = " (SIGTERM)" if interrupted and interrupted[0] == signal.SIGTERM else ""
                if at_sample:
                    file.checkpoint(_time.perf_counter() - wall0)
                    done = "checkpoint written"
                else:
                    from .runfile import checkpoint_group
                    ck = checkpoint_group(file.h5)
                    done = (f"stopped at once: a resume goes on from the last checkpoint, t = "
                            f"{float(file.h5[ck].attrs['time']):.3f}" if ck else None)
                file.close(status, _time.perf_counter() - wall0)
                print(f"\ninterrupted{by} at t = {self.time:.3f}: " +
                      (f"{done}; continue with: pysed resume {file.path}" if done else
                       f"stopped at once, before the first checkpoint: nothing to resume from in {file.path}"),
                      flush=True)
            if interrupted and interrupted[0] == signal.SIGTERM:
                raise Terminated
            raise
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            if bar is not None:
                bar.close()
        wall = _time.perf_counter() - wall0
        self._wall_before = wall
        ceased_at = measure.ceased_since(series["time"], series["moving_grains"], rest_span)
        if file is not None:
            if math.isfinite(ceased_at):
                file.h5.attrs["transport_ceased_at"] = ceased_at
            elif "transport_ceased_at" in file.h5.attrs:
                del file.h5.attrs["transport_ceased_at"]
            file.checkpoint(wall)
            file.close(status, wall)
            self._resumed_file = None
        est = {k: mean_and_error(series[k]) for k in ("q_sat", "n", "ubar")}
        summary = {"q_sat": est["q_sat"].mean, "q_sat_stderr": est["q_sat"].stderr, "q_sat_drift": est["q_sat"].drift,
                   "n": est["n"].mean,
                   "n_stderr": est["n"].stderr, "ubar": est["ubar"].mean, "ubar_stderr": est["ubar"].stderr,
                   "time": self.time, "steps": self.steps, "wall_seconds": wall, "status": status,
                   "bed_eroded_at": getattr(self, "_bed_eroded_at", math.nan),
                   "peak_overlap": getattr(self, "_peak_overlap", math.nan)}
        measure.at_rest(summary, ceased_at)
        if converged:
            summary["converged"] = reached
        if self.scene is not None:
            f = self.scene.fluid
            summary.update({"shields": f.shields, "density_ratio": f.density_ratio, "grain_reynolds": f.galileo_number})
        return summary



#: Simulation's keywords for grains given directly, with their defaults (a Scene brings its own).
_DIRECT_DEFAULTS = {name: p.default for name, p in inspect.signature(Simulation.__init__).parameters.items()
                    if name not in ("self", "grains", "bed", "threads")}


#: The fluid options that shape its grid: a checkpoint's fluid state lies on its grid, so a run
#: started from it keeps them (:func:`from_checkpoint`).
_FLUID_GRID = ("height", "dz", "water_depth")


def from_checkpoint(path: str, *, threads: Optional[int] = None,
                    simulation: Optional[Mapping[str, Any]] = None,
                    contact: Optional[Mapping[str, Any]] = None,
                    fluid: Optional[Mapping[str, Any]] = None,
                    scene: Optional[_core.Scene] = None, restart_clock: bool = False) -> "Simulation":
    """A new Simulation in the state of a run file's checkpoint (positions, velocities, contact
    history, sleep states, the fluid), not attached to the file: a developed state to start other
    runs from (another output file, other numerical settings, another flow). ``simulation`` changes
    fields of the scene's :class:`SimulationOptions` first (for example ``{"skin": 0.3}``, nested
    ones as nested dictionaries: ``{"sleep": {"enabled": True}}``), ``contact`` those of its contact
    law (for example ``{"normal_stiffness": 4e4}``; the time step follows from it), ``fluid`` those
    of its :class:`FluidOptions` (for example ``{"shields": 0.05}``: saltation developed at one
    Shields number starts a run at another, without the hundreds of sqrt(d/g) it takes to develop
    from a bed at rest; for an open channel ``{"slope": ...}``, the Shields number follows). The
    fluid's grid (``height``, ``dz``, an open channel's ``water_depth``) stays the checkpoint's,
    and so does a preset's stiffness chosen for its Shields number (the impact check still
    refuses contacts too soft for the new flow). Changing the time step, the contact law or the
    flow makes it a different run, not a continuation: its transient toward the new steady state
    is the run's own (the statistics find where it ends), and its run file records where it
    started (the attribute ``started_from``). ``scene`` instead gives the new run's whole scene
    (what :func:`pysed.sweep` does for a point started from another's state): its bed section but
    for the contact law and its fluid's grid must be the checkpoint's. ``restart_clock`` sets the
    time and step count to 0 (the fluid's clocks shifted alike), so that the new run's times count
    from its start (a sweep's points started from another's state do this). The file is only read."""
    from .runfile import load_checkpoint, scene_to_json
    from ._options import contact_changes, from_dict, refuse_scene_owned
    if not isinstance(restart_clock, bool):
        raise _core.ParameterError(f"restart_clock = {restart_clock!r} has the wrong type: expected True or False")
    source, bed, ck, _ = load_checkpoint(path)
    source_scene = scene_to_json(source)
    if scene is not None:
        if simulation is not None or contact is not None or fluid is not None:
            raise _core.ParameterError("from_checkpoint: give either scene or simulation/contact/fluid changes, not both "
                                       "(set them in the scene)")
        if not isinstance(scene, _core.Scene):
            raise _core.ParameterError(f"scene = {_short(scene)} is invalid: expected a pysed Scene, got "
                                       f"{type(scene).__name__}")
        _check_same_state(source, scene, path)
        from .runfile import scene_from_json
        scene = scene_from_json(scene_to_json(scene))  # (a copy: the caller's scene is left alone)
    else:
        scene = source
    if fluid is not None:
        if not isinstance(fluid, Mapping):
            raise _core.ParameterError(f"fluid = {_short(fluid)} is invalid: expected a dict of options, got "
                                       f"{type(fluid).__name__}")
        if not scene.with_fluid:
            raise _core.ParameterError(f"fluid: the checkpoint of {path} has no fluid (Scene.with_fluid is False)")
        grid = [k for k in _FLUID_GRID if k in fluid]
        if grid:
            raise _core.ParameterError(
                f"fluid.{grid[0]}: the fluid's grid cannot change from a checkpoint (its state lies on the "
                f"checkpoint's grid: height {scene.fluid.height:g} d, dz {scene.fluid.dz:g} d); start from a bed instead")
        if "shields" in fluid and scene.fluid.top == "free-surface":
            raise _core.ParameterError("fluid.shields: an open channel's Shields number follows from its slope and "
                                       "water depth (shields = slope * water_depth / (s - 1)); give fluid.slope")
        f = scene.fluid
        from_dict(f, fluid, "fluid")
        scene.fluid = f
    o = scene.simulation
    if threads is not None:
        o.threads = as_int("threads", threads, 1, 256)
    if simulation is not None and not isinstance(simulation, Mapping):
        raise _core.ParameterError(f"simulation: expected a dict of options, got {type(simulation).__name__}")
    refuse_scene_owned(simulation, "simulation")
    from_dict(o, simulation or {}, "simulation")
    scene.simulation = o
    if contact is not None:
        if not isinstance(contact, Mapping):
            raise _core.ParameterError(f"contact: expected a dict of options, got {type(contact).__name__}")
        b = scene.bed
        b.contact = from_dict(b.contact, contact_changes(contact), "contact")
        scene.bed = b
    scene.validate()
    sim = Simulation(scene, bed=bed)
    t0 = float(ck["time"]) if restart_clock else 0.0
    sim._sim.restore({"time": ck["time"] - t0, "steps": 0 if restart_clock else ck["steps"], "grains": ck["grains"],
                      "history": ck["history"]})
    if sim.fluid is not None:
        state = dict(ck["fluid"])
        for key in ("column_time", "last_update_time", "time"):  # (the fluid's clocks, shifted with the run's)
            state[key] = float(state[key]) - t0
        sim.fluid.restore(state)
    sim._wall_before = 0.0  # a run of its own: its wall time starts here (resume() continues the file's)
    sim._started_from = {"file": os.path.abspath(path), "time": float(ck["time"]), "steps": int(ck["steps"]),
                         "scene": source_scene}
    sim._checkpoint_wall = float(ck.get("wall_seconds", 0.0))
    return sim


def _check_same_state(source: _core.Scene, scene: _core.Scene, path: str) -> None:
    """A ParameterError unless a checkpoint of ``source`` can start a run of ``scene``: the same bed
    (its box, grains and preparation; the contact law and thread counts may differ) and, with a
    fluid, the same fluid grid."""
    from ._options import to_dict

    def differences(a: Any, b: Any, where: str) -> list:
        if isinstance(a, dict) and isinstance(b, dict):
            return [d for k in sorted(a) for d in differences(a[k], b.get(k), f"{where}.{k}")]
        same = a == b or (isinstance(a, float) and isinstance(b, float) and a != a and b != b)
        return [] if same else [(where, a, b)]

    a, b = to_dict(source.bed), to_dict(scene.bed)
    for key in ("contact", "threads"):
        a.pop(key, None), b.pop(key, None)
    diff = differences(a, b, "bed")
    if scene.with_fluid != source.with_fluid:
        diff.append(("with_fluid", source.with_fluid, scene.with_fluid))
    elif scene.with_fluid:
        diff += [d for k in _FLUID_GRID
                 for d in differences(getattr(source.fluid, k), getattr(scene.fluid, k), f"fluid.{k}")]
    if diff:
        where, was, now = diff[0]
        raise _core.ParameterError(f"scene: {where} = {now!r} differs from the checkpoint's {was!r} ({path}): a run "
                                   "starts from another's state only on the same bed and fluid grid")


def resume(path: str, *, threads: Optional[int] = None) -> "Simulation":
    """Reopens a run file at its checkpoint: the returned Simulation continues bit-identically to
    the run that wrote it (same thread count or not: results do not depend on it). Call
    :meth:`Simulation.run` on it to go on; it appends to the same file."""
    from .runfile import RunFile
    sim = from_checkpoint(path, threads=threads)
    sim._started_from = None  # (the file's own record stays)
    sim._wall_before = sim._checkpoint_wall  # the same run: its wall time goes on
    # the samples so far, for the convergence test and the error bars: only the rows up to the
    # checkpoint are read (those after it are dropped, and a kill mid-flush may have torn them)
    import h5py
    from .runfile import rows_until
    with h5py.File(path, "r", locking=False) as h5:
        ts = h5["timeseries"]
        keep = rows_until(ts["time"], sim.time)
        short = [k for k in ts if ts[k].shape[0] < keep]
        if short:
            raise _core.IoError(f"{path}: the series {', '.join(short)} end before the checkpoint at t = {sim.time:g} "
                                f"({keep} samples): the file is damaged")
        sim._series = {k: list(ts[k][:keep]) for k in ("time", "q_sat", "n", "ubar")}
        if "moving_grains" in ts:  # (older files lack it: _run_loop counts their samples as moving)
            sim._series["moving_grains"] = list(ts["moving_grains"][:keep])
        if "peak_overlap" in ts:  # (run files written before it was recorded lack it)
            from .runfile import _nanmax
            peak = _nanmax(ts["peak_overlap"][:keep])
            if math.isfinite(peak):
                sim._peak_overlap = peak
    file = RunFile(path, sim, resume=True)
    _truncate_after(file.h5, sim.time)
    sim._resumed_file = file
    return sim


def _truncate_after(h5, t: float) -> None:
    """Drops samples and snapshots written after the checkpoint (they will be written again). A
    checkpoint left as ``/checkpoint-new`` by a kill between its delete and its move (see
    :meth:`pysed.runfile.RunFile.checkpoint`) takes its name first, so the file is never without one."""
    if "checkpoint" not in h5 and "checkpoint-new" in h5:
        h5.move("checkpoint-new", "checkpoint")
    from .runfile import rows_until
    ts = h5["timeseries"]
    keep = rows_until(ts["time"], t)
    for ds in ts.values():
        ds.resize(keep, axis=0)
    pr = h5["profiles"]
    if "time" in pr:
        keep = rows_until(pr["time"], t)
        for name, ds in pr.items():
            if name != "z":
                ds.resize(keep, axis=0)
    part = h5["particles/all"]
    keep = rows_until(part["position/time"], t)
    for name in ("position", "velocity"):
        for ds in part[name].values():
            ds.resize(keep, axis=0)
    h5.flush()
