"""The DEM engine, driven from Python."""
from __future__ import annotations

import math
from typing import Any, Mapping, Optional, Sequence, Union

from . import _core
from ._options import as_float, as_int, contact_options, domain_options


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
    gravity: (gx, gy, gz) in units of g; tilt it to model an incline.
    density_ratio: rho_p / rho_f for buoyancy; ``inf`` (default) means no fluid.
    threads: OpenMP threads; results do not depend on it.
    """

    def __init__(self, grains: Union[_core.Scene, _core.Bed, _core.Grains], *,
                 bed: Optional[_core.Bed] = None,
                 domain: Optional[Mapping[str, Any]] = None,
                 contact: Optional[Mapping[str, Any]] = None,
                 time_step: Optional[float] = None, time_step_fraction: float = 1.0 / 20.0,
                 skin: float = 0.2, gravity: Sequence[float] = (0.0, 0.0, -1.0),
                 density_ratio: float = math.inf, threads: int = 1,
                 max_overlap_fraction: float = 0.25) -> None:
        self.bed: Optional[_core.Bed] = None
        self.fluid: Optional[_core.CoupledFluid] = None
        self.scene: Optional[_core.Scene] = None
        if isinstance(grains, _core.Scene):
            scene = grains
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
            self.bed, self._sim, self.fluid = _core.build_run(scene, bed)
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
        if isinstance(gravity, (str, bytes)) or not hasattr(gravity, "__len__") or len(gravity) != 3:
            raise _core.ParameterError(f"gravity = {gravity!r} is invalid: must be 3 numbers (g)")
        opts.gravity_x, opts.gravity_y, opts.gravity_z = (as_float("gravity", g) for g in gravity)
        opts.density_ratio = as_float("density_ratio", density_ratio)
        opts.threads = as_int("threads", threads, 1, 256)
        opts.max_overlap_fraction = as_float("max_overlap_fraction", max_overlap_fraction)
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
        """Wall seconds per phase since the last :meth:`reset_phase_times`."""
        p = self._sim.phase_times
        return {"neighbours": p.neighbours, "contacts": p.contacts,
                "integration": p.integration, "external": p.external}

    def reset_phase_times(self) -> None:
        self._sim.reset_phase_times()

    @property
    def pair_count(self) -> int:
        return self._sim.pair_count

    @property
    def neighbour_builds(self) -> int:
        return self._sim.neighbour_builds
