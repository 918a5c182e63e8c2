"""Contact laws: the registry of the C++ core.

``names()`` lists the registered laws ("linear", "hertz-mindlin"); a law is chosen by the
``contact={"law": ..., ...}`` keyword of :func:`pysed.prepare_bed` and :class:`pysed.Simulation`.
Options (reduced units): normal_stiffness [m g/d] (5000), normal_damping [m sqrt(g/d)] (4.7) or
restitution (0, 1], tangential_stiffness_ratio (2/7), friction (0.5), tangential_damping_ratio (0),
rolling_friction (0 = off), rolling_damping, and for Hertz young_modulus [m g/d^2], poisson_ratio,
reference_velocity [sqrt(g d)].
"""
from __future__ import annotations

from typing import Any, Mapping, Optional

from . import _core
from ._options import as_float, contact_options


def names() -> list[str]:
    """Names of the registered contact laws."""
    return list(_core.contact_names())


def options(**kwargs: Any) -> _core.ContactOptions:
    """Validated contact options from keyword arguments (see the module docstring)."""
    return contact_options(kwargs)


def contact_time(d_i: float = 1.0, d_j: float = 1.0, fixed_partner: bool = False,
                 **kwargs: Any) -> float:
    """Duration of a head-on binary contact [sqrt(d/g)] for the law given by ``kwargs``."""
    return _core.binary_contact_time(contact_options(kwargs), as_float("d_i", d_i), as_float("d_j", d_j),
                                     bool(fixed_partner))


def stable_time_step(d_min: float = 0.8, **kwargs: Any) -> float:
    """Largest stable velocity-Verlet step [sqrt(d/g)] for the stiffest binary contact."""
    return _core.stability_time_step(contact_options(kwargs), as_float("d_min", d_min))


__all__ = ["names", "options", "contact_time", "stable_time_step"]
