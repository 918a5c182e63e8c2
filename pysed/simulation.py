"""The DEM engine, driven from Python."""
from __future__ import annotations

import math
from typing import Any, Mapping, Optional, Sequence, Union

from . import _core
from ._options import contact_options, domain_options


class Simulation:
    """Grains moved by the DEM core (velocity Verlet with rotation).

    Parameters
    ----------
    grains: a :class:`pysed.Bed` (its grains and domain are used) or :class:`pysed.Grains`.
    domain: box options (required when ``grains`` is not a Bed), see :func:`pysed.prepare_bed`.
    contact: contact-law options, see :mod:`pysed.contact`.
    time_step: [sqrt(d/g)]; default ``time_step_fraction`` (1/20) of the binary contact time.
    skin: Verlet skin [d] (0.2).
    gravity: (gx, gy, gz) in units of g; tilt it to model an incline.
    density_ratio: rho_p / rho_f for buoyancy; ``inf`` (default) means no fluid.
    threads: OpenMP threads; results do not depend on it.
    """

    def __init__(self, grains: Union[_core.Bed, _core.Grains], *,
                 domain: Optional[Mapping[str, Any]] = None,
                 contact: Optional[Mapping[str, Any]] = None,
                 time_step: Optional[float] = None, time_step_fraction: float = 1.0 / 20.0,
                 skin: float = 0.2, gravity: Sequence[float] = (0.0, 0.0, -1.0),
                 density_ratio: float = math.inf, threads: int = 1,
                 max_overlap_fraction: float = 0.25) -> None:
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
                f"grains: expected a pysed.Bed or pysed.Grains, got {type(grains).__name__}")
        opts.contact = contact_options(contact)
        opts.time_step = math.nan if time_step is None else float(time_step)
        opts.time_step_fraction = float(time_step_fraction)
        opts.skin = float(skin)
        if len(gravity) != 3:
            raise _core.ParameterError(f"gravity = {gravity!r} is invalid: must be 3 numbers (g)")
        opts.gravity_x, opts.gravity_y, opts.gravity_z = (float(g) for g in gravity)
        opts.density_ratio = float(density_ratio)
        opts.threads = int(threads)
        opts.max_overlap_fraction = float(max_overlap_fraction)
        self._sim = _core.Simulation(opts, state)

    # --- running
    def step(self, n: int = 1) -> None:
        """Advances ``n`` time steps."""
        if n < 0:
            raise _core.ParameterError(f"n = {n} is invalid: must be >= 0")
        self._sim.step(n)

    def run_until(self, t: float) -> None:
        """Steps until the simulated time reaches ``t`` [sqrt(d/g)]."""
        self._sim.run_until(float(t))

    def add_body_force(self, *, z_min: float, acceleration_x: float) -> None:
        """A horizontal force ``mass * acceleration_x`` [m g] on every mobile grain above ``z_min`` [d]."""
        self._sim.add_horizontal_body_force(float(z_min), float(acceleration_x))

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
