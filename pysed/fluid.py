"""The fluid column coupled to the grains (for whole scenes see :mod:`pysed.scenes`).

``options(preset="paper-water", shields=0.3, **fields)`` builds validated fluid options:
presets "paper-water" (s = 2, R = 10), "paper-air" (s = 2000, R = 10), "paper-viscous"
(s = 2, R = 0.1); fields: density_ratio, galileo_number, shields, dz [d], height [d],
update_interval [steps], averaging_time [sqrt(d/g)] (the ensemble average: an exponential
moving average of the grain windows over that time; 0 = each window alone), rtol, atol [u*],
linear_solver ("band" | "gmres"), archimedes_shear, column ("transient": with the fluid's inertia | "steady": the paper's steady column, solved by
Newton on the grid at each update), steady_tolerance [u*], top ("shear": the paper's
stress rho_f u*^2 at the top | "free-surface": an open channel, no stress at the water surface,
driven by the water's weight down the slope), slope (sin of the bed angle, [0, 0.5]),
water_depth [d] (for a free-surface scene: the depth above the bed surface; the scene then sets
height and the Shields number; see :func:`pysed.scenes.open_channel`), and the nested
``drag={...}`` (law, c_inf, r_c) and ``closure={...}`` (closure, kappa, gamma, r_c).
Use it with :meth:`pysed.Simulation.add_fluid`.
"""
from __future__ import annotations

from typing import Any, Mapping, Optional

from . import _core
from ._options import as_float, fill, from_dict


def from_si(units: _core.UnitSystem, *, shear_velocity: float, **fields: Any) -> _core.FluidOptions:
    """Fluid options from SI: s = rho_p/rho_f, R and the Shields number of ``shear_velocity`` [m/s]
    come from ``units`` (a :class:`pysed.UnitSystem`); other fields as in :func:`options`."""
    opts = _core.fluid_from_si(units, as_float("shear_velocity", shear_velocity))
    fill(opts, fields, "fluid")
    opts.validate()
    return opts


def preset_names() -> list[str]:
    return list(_core.fluid_preset_names())


def options(preset: Optional[str] = "paper-water", *, shields: float = 0.3,
            drag: Optional[Mapping[str, Any]] = None, closure: Optional[Mapping[str, Any]] = None,
            **fields: Any) -> _core.FluidOptions:
    opts = _core.fluid_preset(str(preset), as_float("shields", shields)) if preset else _core.FluidOptions()
    if not preset:
        opts.shields = as_float("shields", shields)
    from_dict(opts, {**fields, **({"drag": drag} if drag else {}), **({"closure": closure} if closure else {})},
              "fluid")
    opts.validate()
    return opts


__all__ = ["from_si", "preset_names", "options"]
