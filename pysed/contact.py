"""Contact laws: the registry of the C++ core.

``names()`` lists the registered laws ("linear", "hertz-mindlin"); a law is chosen by the
``contact={"law": ..., ...}`` keyword of :func:`pysed.prepare_bed` and :class:`pysed.Simulation`.
Options (reduced units): normal_stiffness [m g/d] (5000), normal_damping [m sqrt(g/d)] (4.7) or
restitution (0, 1], tangential_stiffness_ratio (2/7), friction (0.5), tangential_damping_ratio (0),
rolling_friction (0 = off), rolling_damping, and for Hertz young_modulus [m g/d^2], poisson_ratio,
reference_velocity [sqrt(g d)].

A new law is written in C++ (one header and one registry line; see the docs' "Adding a model"):
it runs once per contact per step. Its normal force is prototyped here first:
:func:`binary_collision` integrates a head-on collision under a Python force law, and
:func:`simulated_collision` measures the same collision through the C++ law in a simulation, so
the prototype and the law it becomes can be compared number for number.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional

from . import _core
from ._options import as_float, as_int, contact_options


def names() -> list[str]:
    """Names of the registered contact laws."""
    return list(_core.contact_names())


def options(**kwargs: Any) -> _core.ContactOptions:
    """Validated contact options from keyword arguments (see the module docstring)."""
    return contact_options(kwargs)


def contact_time(d_i: float = 1.0, d_j: float = 1.0, fixed_partner: bool = False,
                 **kwargs: Any) -> float:
    """Duration of a head-on binary contact [sqrt(d/g)] for the law given by ``kwargs``."""
    if not isinstance(fixed_partner, bool):
        raise _core.ParameterError(f"fixed_partner = {fixed_partner!r} is invalid: True or False")
    return _core.binary_contact_time(contact_options(kwargs), as_float("d_i", d_i), as_float("d_j", d_j),
                                     fixed_partner)


def stable_time_step(d_min: float = 0.8, **kwargs: Any) -> float:
    """Largest stable velocity-Verlet step [sqrt(d/g)] for the stiffest binary contact."""
    return _core.stability_time_step(contact_options(kwargs), as_float("d_min", d_min))


@dataclass(frozen=True)
class Collision:
    """A head-on binary collision: restitution e (rebound over impact speed), contact time
    [sqrt(d/g)] and largest overlap [d]."""
    restitution: float
    contact_time: float
    max_overlap: float


def binary_collision(normal_force: Callable[[float, float, float], float], speed: float, *,
                     m_eff: float = 0.5, r_eff: float = 0.25, steps_per_contact: int = 4000) -> Collision:
    """A head-on collision under a prototype normal force law, integrated in Python (RK4).

    ``normal_force(delta, rate, r_eff)`` is the repulsive force [m g] at overlap ``delta`` [d] > 0
    closing at ``rate`` = d(delta)/dt [sqrt(g d)] (negative while the grains part), for the
    effective radius ``r_eff`` [d]; the grains approach at ``speed`` [sqrt(g d)] > 0 with effective
    mass ``m_eff`` [m] (two mean grains: 0.5 and 0.25). The step is the undamped contact time
    (estimated from the energy balance) over ``steps_per_contact``; a pair still touching after 50
    such times counts as stuck (e = 0). Compare with :func:`simulated_collision` once the law is in C++.
    """
    v = as_float("speed", speed)
    m, r = as_float("m_eff", m_eff), as_float("r_eff", r_eff)
    for name, value in (("speed", v), ("m_eff", m), ("r_eff", r)):
        if not value > 0 or math.isinf(value):
            raise _core.ParameterError(f"{name} = {value!r} is invalid: must be a finite number > 0")
    steps_per_contact = as_int("steps_per_contact", steps_per_contact, 100, 10 ** 7)  # beyond: hours in Python
    if not callable(normal_force):
        raise _core.ParameterError(f"normal_force = {normal_force!r} is invalid: a function (delta, rate, r_eff) -> force")

    def force(delta: float, rate: float) -> float:
        f = float(normal_force(max(delta, 0.0), rate, r))
        if not math.isfinite(f):
            raise _core.ParameterError(f"normal_force({delta!r}, {rate!r}, {r!r}) = {f!r}: must be finite")
        return f

    # The undamped largest overlap from the energy balance (integral of F(delta, 0) = m v^2 / 2),
    # then a contact time of about pi delta_max / v (exact for a linear spring).
    def work(delta: float, n: int = 64) -> float:
        h = delta / n
        return h * (0.5 * force(delta, 0.0) + sum(force(k * h, 0.0) for k in range(1, n)))
    lo, hi, kinetic = 0.0, 1e-6, 0.5 * m * v * v
    while work(hi) < kinetic:
        hi *= 2.0
        if hi > 1e3:
            raise _core.ParameterError("normal_force: never stops the grains (no repulsion within 1000 d)")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if work(mid) < kinetic else (lo, mid)
    dt = math.pi * hi / v / int(steps_per_contact)
    accel = lambda x, u: -force(x, u) / m  # noqa: E731
    x, u, t, peak = 0.0, v, 0.0, 0.0
    while t < 50 * math.pi * hi / v:
        k1x, k1v = u, accel(x, u)
        k2x, k2v = u + 0.5 * dt * k1v, accel(x + 0.5 * dt * k1x, u + 0.5 * dt * k1v)
        k3x, k3v = u + 0.5 * dt * k2v, accel(x + 0.5 * dt * k2x, u + 0.5 * dt * k2v)
        k4x, k4v = u + dt * k3v, accel(x + dt * k3x, u + dt * k3v)
        nx = x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        nu = u + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if nx <= 0.0 < t:
            f = x / (x - nx)
            return Collision(-(u + f * (nu - u)) / v, t + f * dt, peak)
        x, u, t = nx, nu, t + dt
        peak = max(peak, x)
    return Collision(0.0, t, peak)


def simulated_collision(speed: float, *, d_i: float = 1.0, d_j: float = 1.0, time_step_fraction: float = 1 / 400,
                        **law: Any) -> Collision:
    """The same collision through a registered C++ law (keywords as :func:`options`): two grains
    of diameters ``d_i``, ``d_j`` [d] meet head-on at ``speed`` in a simulation without gravity."""
    from .simulation import Simulation
    v, di, dj = as_float("speed", speed), as_float("d_i", d_i), as_float("d_j", d_j)
    if not v > 0 or math.isinf(v):
        raise _core.ParameterError(f"speed = {speed!r} is invalid: must be a finite number > 0")
    gap = 0.01 + 0.05 * v * contact_time(di, dj, **law)  # closes within a few contact times
    x0, x1 = 10.0 - 0.25 * (di + dj) - gap, 10.0 + 0.25 * (di + dj)
    g = _core.Grains.from_arrays(x=[x0, x1], y=[5.0, 5.0], z=[5.0, 5.0], diameter=[di, dj])
    mi, mj = di ** 3, dj ** 3
    sim = Simulation(g, domain={"length_x": 20.0, "width_y": 10.0, "height_z": 10.0, "bottom": "flat"},
                     contact=law, gravity=(0.0, 0.0, 0.0), time_step_fraction=time_step_fraction)
    sim.grains.vx[:] = [v * mj / (mi + mj), -v * mi / (mi + mj)]
    overlap = lambda: 0.5 * (di + dj) - (sim.grains.x[1] - sim.grains.x[0])  # noqa: E731
    t0 = t1 = None
    t_prev, f_prev, peak = sim.time, overlap(), 0.0
    while t1 is None and sim.time < 1e3:
        sim.step()
        f, t = overlap(), sim.time
        peak = max(peak, f)
        if t0 is None and f_prev <= 0 < f:
            t0 = t_prev + (t - t_prev) * f_prev / (f_prev - f)
        if t0 is not None and f_prev > 0 >= f:
            t1 = t_prev + (t - t_prev) * f_prev / (f_prev - f)
        t_prev, f_prev = t, f
    if t1 is None:
        return Collision(0.0, math.inf, peak)
    sim.step(5)
    return Collision(float(sim.grains.vx[1] - sim.grains.vx[0]) / v, t1 - t0, peak)


__all__ = ["names", "options", "contact_time", "stable_time_step", "Collision", "binary_collision",
           "simulated_collision"]
