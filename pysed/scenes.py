"""The paper's scenes as presets, in two sizes.

``paper_water(shields=0.3, size="small")`` (s = 2, R = 10), ``paper_air(...)`` (s = 2000, R = 10),
``paper_viscous(...)`` (s = 2, R = 0.1) return a :class:`pysed.Scene` to give to
:class:`pysed.Simulation`. Sizes: ``"paper"`` is the paper's box (1000 d x 1 d, a bed of about 15000
grains, 11 d thick); ``"small"`` a short box for tests and demos (40 d with 6 d of bed; for air
200 d with 4 d of bed, because the wind carries only a few grains per 50 d of bed near threshold).
Three numerical settings trade speed for accuracy (``settings=``, see :func:`settings_names` and
docs/speed-accuracy.md): ``"paper"`` (the paper's, the default), ``"accurate"`` (the converged
reference of ``bench/accuracy.py``: 4 times the stiffness, dt = t_c/40, the column solved every 10
steps) and ``"fast"`` (the cheapest settings measured within 5 % of it; paper-water only).
Any field can be changed through the nested keyword dictionaries: ``bed={"thickness": 4,
"seed": 2}``, ``domain={"length_x": 100}``, ``fluid={"dz": 0.2}``, ``contact={...}``,
``simulation={"threads": 2}``, or on the returned scene (``scene.fluid.height = 100``).
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Optional

from . import _core
from ._options import as_float, contact_changes, from_dict, refuse_scene_owned


def names() -> list[str]:
    """The preset names."""
    return list(_core.scene_preset_names())


def sizes() -> list[str]:
    """The size names ("paper", "small")."""
    return list(_core.scene_size_names())


def settings_names() -> list[str]:
    """The numerical settings a preset comes in: "paper", "accurate", "fast" (see :func:`preset`)."""
    return list(_core.scene_settings_names())


#: The "accurate" settings: stiffness over the preset's k_0 [-] (the dashpot scaled by its square
#: root where the preset fixes it, so restitution is kept), dt / t_c [-], DEM steps per column solve.
ACCURATE_STIFFNESS_FACTOR: float = _core.ACCURATE_STIFFNESS_FACTOR
ACCURATE_TIME_STEP_FRACTION: float = _core.ACCURATE_TIME_STEP_FRACTION
ACCURATE_UPDATE_INTERVAL: int = _core.ACCURATE_UPDATE_INTERVAL
#: The "fast" settings (paper-water only): the stiffness over k_0 (a fixed dashpot scaled by its
#: square root, restitution kept), dt / t_c [-], DEM steps per column solve, the box length and bed
#: thickness [d] at the paper's size (the small size keeps its own), and whether grains sleep
#: (``simulation.sleep`` with its default speed, duration and drag fraction).
FAST_STIFFNESS_FACTOR: float = _core.FAST_STIFFNESS_FACTOR
FAST_TIME_STEP_FRACTION: float = _core.FAST_TIME_STEP_FRACTION
FAST_UPDATE_INTERVAL: int = _core.FAST_UPDATE_INTERVAL
FAST_PAPER_LENGTH_X: float = _core.FAST_PAPER_LENGTH_X
FAST_PAPER_BED_THICKNESS: float = _core.FAST_PAPER_BED_THICKNESS
FAST_SLEEP: bool = _core.FAST_SLEEP


def _apply(scene: _core.Scene, *, bed, domain, fluid, contact, simulation, launch_speed,
           launch_fraction=None) -> None:
    """Changes the given fields of ``scene`` (nested dictionaries, see :func:`preset`)."""
    changes: dict[str, Any] = {}
    for section, value in (("bed", bed), ("domain", domain), ("fluid", fluid), ("contact", contact),
                           ("simulation", simulation)):
        if value is not None and not isinstance(value, Mapping):
            raise _core.ParameterError(f"{section} = {value!r} is invalid: expected a dict (a table) of options")
    b = dict(bed or {})
    if domain:
        b["domain"] = dict(domain)
    if contact:
        b["contact"] = contact_changes(contact)
    if b:
        changes["bed"] = b
    if fluid:
        changes["fluid"] = dict(fluid)
    if simulation:
        refuse_scene_owned(simulation, "simulation")
        changes["simulation"] = dict(simulation)
    if launch_speed is not None:
        changes["launch_speed"] = as_float("launch_speed", launch_speed)
    if launch_fraction is not None:
        changes["launch_fraction"] = as_float("launch_fraction", launch_fraction)
    from_dict(scene, changes, "scene")


def _refuse_replaced(scene: _core.Scene, simulation: Optional[Mapping[str, Any]]) -> None:
    """A ParameterError for ``simulation`` fields that building the run replaces for this scene: with
    a fluid its density ratio sets the buoyancy, and an open channel's slope tilts gravity."""
    if not simulation or not scene.with_fluid:
        return
    if "density_ratio" in simulation:
        raise _core.ParameterError(
            f"simulation.density_ratio = {simulation['density_ratio']!r} is not used by a scene with a fluid (its "
            f"fluid.density_ratio = {scene.fluid.density_ratio:g} sets the buoyancy): give fluid={{'density_ratio': ...}}")
    tilted = [k for k in ("gravity_x", "gravity_y", "gravity_z") if k in simulation]
    if tilted and scene.fluid.slope > 0:
        raise _core.ParameterError(
            f"simulation.{tilted[0]} is not used by an open channel: its gravity is tilted by fluid.slope = "
            f"{scene.fluid.slope:g}")


def _preset(name, shields, size, settings="paper", **fields) -> _core.Scene:
    if not isinstance(name, str):
        raise _core.ParameterError(f"preset = {name!r} is invalid: a preset name, one of {', '.join(names())}")
    if not isinstance(size, str):
        raise _core.ParameterError(f"size = {size!r} is invalid: one of {', '.join(sizes())}")
    if not isinstance(settings, str):
        raise _core.ParameterError(f"settings = {settings!r} is invalid: one of {', '.join(settings_names())}")
    scene = _core.scene_preset(name, as_float("shields", shields), size, settings)
    _apply(scene, **fields)
    return scene


def preset(name: str, *, shields: float, size: str = "small", settings: str = "paper",
           bed: Optional[Mapping[str, Any]] = None, domain: Optional[Mapping[str, Any]] = None,
           fluid: Optional[Mapping[str, Any]] = None, contact: Optional[Mapping[str, Any]] = None,
           simulation: Optional[Mapping[str, Any]] = None,
           launch_speed: Optional[float] = None, launch_fraction: Optional[float] = None) -> _core.Scene:
    """The scene ``name`` (see :func:`names`) at the Shields number ``shields`` (> 0) in ``size``
    ("small" | "paper"), in the numerical ``settings`` (:func:`settings_names`), with the given
    fields changed, validated. ``launch_speed`` [sqrt(g d)] and ``launch_fraction`` (0, 1] seed
    saltation: that share of the top layer's grains starts at (launch_speed, 0, launch_speed / 2).

    ``settings``:

    - ``"paper"`` (default): the paper's: the preset's stiffness k_0, dt = t_c / 20, the column
      solved every 50 steps.
    - ``"accurate"``: the converged reference of ``bench/accuracy.py``: k_n =
      :data:`ACCURATE_STIFFNESS_FACTOR` k_0 (a fixed dashpot scaled by its square root, so every
      pair keeps the paper's restitution), dt = :data:`ACCURATE_TIME_STEP_FRACTION` t_c, the column
      solved every :data:`ACCURATE_UPDATE_INTERVAL` steps; 3.7 times the paper's CPU time.
    - ``"fast"``: the paper's with each cost setting at the cheapest value measured within 5 % of
      the reference (two standard errors, each setting alone); so far the column solved every
      :data:`FAST_UPDATE_INTERVAL` steps (16 % less CPU time) and, at the paper's size where it was
      measured, a box of :data:`FAST_PAPER_LENGTH_X` d on a bed :data:`FAST_PAPER_BED_THICKNESS` d
      thick (a third of the grains), grain sleeping on (:data:`FAST_SLEEP`; 46 % less CPU time),
      :data:`FAST_STIFFNESS_FACTOR` k_0 (restitution kept; steps sqrt(5) times as long) and dt =
      :data:`FAST_TIME_STEP_FRACTION` t_c (steps twice as long as the paper's t_c/20). The single
      settings' errors add up to about -5 %; all at once, on 8 beds, they are -0.0 % +- 0.8 from
      the reference (bench/accuracy.py). Measured on paper-water only; other presets refuse it.

    The fields given are changed after the settings, so ``settings="accurate", fluid={"update_interval":
    50}`` keeps the accurate contacts and step with the paper's update interval."""
    scene = _preset(name, shields, size, settings, bed=bed, domain=domain, fluid=fluid, contact=contact, simulation=simulation,
                    launch_speed=launch_speed, launch_fraction=launch_fraction)
    _refuse_replaced(scene, simulation)
    scene.validate()
    return scene


def paper_water(shields: float = 0.3, size: str = "small", **fields: Any) -> _core.Scene:
    """The paper's water-like scene: s = 2, R = 10 (threshold Shields ~0.12)."""
    return preset("paper-water", shields=shields, size=size, **fields)


def paper_air(shields: float = 0.01, size: str = "small", **fields: Any) -> _core.Scene:
    """The paper's air-like scene: s = 2000, R = 10 (threshold Shields ~0.004); saltation is seeded
    (``launch_speed``, ``launch_fraction``) and the fluid column is the paper's steady one."""
    return preset("paper-air", shields=shields, size=size, **fields)


def open_channel(*, slope: float, water_depth: float, density_ratio: float = 2.65, galileo_number: float = 1000.0,
                 size: str = "small", fluid: Optional[Mapping[str, Any]] = None, **fields: Any) -> _core.Scene:
    """A flume as it was run: water flowing down a bed of slope ``slope`` (sin of the angle) with a
    free surface ``water_depth`` [d] above the bed surface (``fluid.top = "free-surface"``: no stress
    at the surface, the flow driven by its weight, the mixing length damped towards the surface; see
    :class:`pysed.FluidOptions`). The grains' gravity is tilted by the slope; the bed Shields number
    is slope * water_depth / (s - 1). Built on the paper-water scene's box and contacts."""
    s = as_float("density_ratio", density_ratio)
    depth = as_float("water_depth", water_depth)
    S = as_float("slope", slope)
    if not 1 < s < math.inf:
        raise _core.ParameterError(f"density_ratio = {density_ratio!r} is invalid: must be a finite number > 1")
    if not 0 < depth < math.inf:
        raise _core.ParameterError(f"water_depth = {water_depth!r} is invalid: must be a finite depth > 0 [d]")
    if not 0 < S < 1:
        raise _core.ParameterError(f"slope = {slope!r} is invalid: must be in (0, 1) (the sine of the bed's angle)")
    if fluid is not None and not isinstance(fluid, Mapping):
        raise _core.ParameterError(f"fluid = {fluid!r} is invalid: expected a dict (a table) of options")
    given = [k for k in ("shields", "slope", "water_depth", "top", "density_ratio", "galileo_number")
             if k in (fluid or {})]
    if given:
        raise _core.ParameterError(f"open_channel: fluid.{given[0]} is set by the channel (slope and water_depth are "
                                   "its arguments, as are density_ratio and galileo_number; the Shields number is "
                                   "slope * water_depth / (s - 1), the top a free surface)")
    shields = S * depth / (s - 1.0)
    f = {"density_ratio": s, "galileo_number": as_float("galileo_number", galileo_number), "top": "free-surface",
         "slope": S, "water_depth": depth, **dict(fluid or {})}
    scene = _core.scene_preset("paper-water", shields, str(size))
    b = scene.bed
    d = b.domain
    d.height_z = max(d.height_z, b.thickness + depth + 4.0)  # room for the water above the bed
    b.domain = d
    scene.bed = b
    simulation = fields.pop("simulation", None)
    _apply(scene, bed=fields.pop("bed", None), domain=fields.pop("domain", None), fluid=f,
           contact=fields.pop("contact", None), simulation=simulation,
           launch_speed=fields.pop("launch_speed", None), launch_fraction=fields.pop("launch_fraction", None))
    if fields:
        raise _core.ParameterError(f"open_channel: unknown keyword(s) {', '.join(sorted(fields))}")
    _refuse_replaced(scene, simulation)
    scene.validate()
    return scene


def paper_viscous(shields: float = 0.5, size: str = "small", **fields: Any) -> _core.Scene:
    """The paper's viscous scene: s = 2, R = 0.1."""
    return preset("paper-viscous", shields=shields, size=size, **fields)


SECTIONS = ("bed", "domain", "fluid", "contact", "simulation")
TOP_LEVEL = ("preset", "shields", "size", "settings", "launch_speed", "launch_fraction")
#: The scene builders that ``from_spec`` knows besides the C++ presets, with their own top-level keys.
BUILDERS = {"open-channel": ("slope", "water_depth")}


def from_spec(spec: Mapping[str, Any]) -> _core.Scene:
    """A scene from a specification as written in a scene file (TOML) or a sweep point:
    ``{"preset": ..., "shields": ..., "size": ..., "settings": ..., "launch_speed": ..., "launch_fraction": ...,
    "bed": {...}, "domain": {...}, "fluid": {...}, "contact": {...}, "simulation": {...}}``.
    ``preset = "open-channel"`` builds :func:`open_channel` instead: ``slope`` and ``water_depth``
    replace ``shields`` (which follows from them), ``fluid.density_ratio`` and
    ``fluid.galileo_number`` are its arguments. Unknown keys are refused with the list of valid ones."""
    if not isinstance(spec, Mapping):
        raise _core.ParameterError(f"scene = {spec!r} is invalid: expected a table (dict) with a preset and its fields")
    spec = dict(spec)
    name = spec.pop("preset", None)
    extra = BUILDERS.get(str(name), ())
    unknown = set(spec) - set(SECTIONS) - set(TOP_LEVEL) - set(extra)
    if unknown:
        raise _core.ParameterError(f"scene: unknown key(s) {', '.join(sorted(map(str, unknown)))}; valid: "
                                   f"{', '.join(sorted(SECTIONS + TOP_LEVEL + extra))}")
    if name is None:
        raise _core.ParameterError(f"scene: a preset is required (presets: {', '.join(names() + list(BUILDERS))})")
    for section in SECTIONS:
        if section in spec and not isinstance(spec[section], Mapping):
            raise _core.ParameterError(f"scene: {section} must be a table of fields, got {spec[section]!r}")
    if name == "open-channel":
        if "settings" in spec:
            raise _core.ParameterError("settings: not a field of the open-channel scene (the numerical settings are "
                                       "measured for the paper's presets; change contact.normal_stiffness, "
                                       "simulation.time_step_fraction or fluid.update_interval instead)")
        if "shields" in spec:
            raise _core.ParameterError("shields: not a field of the open-channel scene (it follows from slope and "
                                       "water_depth: shields = slope * water_depth / (s - 1)); give slope and water_depth")
        missing = [k for k in extra if k not in spec]
        if missing:
            raise _core.ParameterError(f"open-channel scene: {', '.join(missing)} missing (slope: sin of the bed's "
                                       "angle, > 0; water_depth: the free surface's height above the bed [d], > 0)")
        fluid = dict(spec.pop("fluid", None) or {})
        args = {k: fluid.pop(k) for k in ("density_ratio", "galileo_number") if k in fluid}
        return open_channel(slope=spec.pop("slope"), water_depth=spec.pop("water_depth"),
                            size=str(spec.pop("size", "small")), fluid=fluid, **args, **spec)
    shields = spec.pop("shields", None)
    if shields is None:
        raise _core.ParameterError("shields: missing (a Shields number > 0)")
    return preset(str(name), shields=shields, size=str(spec.pop("size", "small")),
                  settings=spec.pop("settings", "paper"), **spec)


#: The impact estimate's result (see :func:`estimate_impacts`).
ImpactEstimate = _core.ImpactEstimate
#: Typical saltation impact speed over u* (refused when two mean grains meeting head-on at it overlap
#: past the run's stop).
TYPICAL_IMPACT_FACTOR: float = _core.TYPICAL_IMPACT_FACTOR
#: Fastest impact speed of a long developed run over u* (a SoftContactWarning at the stop).
FASTEST_IMPACT_FACTOR: float = _core.FASTEST_IMPACT_FACTOR


def estimate_impacts(scene: _core.Scene) -> _core.ImpactEstimate:
    """The impacts ``scene``'s contacts must absorb, before anything is built: the largest overlap
    [d] of two mean grains meeting head-on (undamped) at the typical impact speed of saltation,
    :data:`TYPICAL_IMPACT_FACTOR` u* = 3 u*, and at the fastest of a long developed run,
    :data:`FASTEST_IMPACT_FACTOR` u* = 10 u* (the largest overlaps of whole measured runs, from
    s = 2 to 2041, matched 5.3 to 9.3 u*). :class:`pysed.Simulation` refuses a scene whose typical
    impacts reach the run's stop (``stop``, ``simulation.max_overlap_fraction``, a fraction of the
    smaller diameter: for the mean pair, compared as if in d) and warns
    (:class:`pysed.SoftContactWarning`) when the fastest would; ``stiffness_for_fastest(target)``
    gives the stiffness that puts the fastest at ``target`` [d]. Without a fluid nothing is
    estimated (all zero, and ``stiffness_for_fastest`` refuses). The paper-air preset draws the
    warning from Shields ~0.04 on (its measured largest overlaps there came near the stop).
    """
    if not isinstance(scene, _core.Scene):
        from .simulation import _short
        raise _core.ParameterError(f"scene = {_short(scene)} is invalid: expected a pysed Scene, got "
                                   f"{type(scene).__name__}")
    return _core.estimate_impacts(scene)


__all__ = ["names", "sizes", "settings_names", "ACCURATE_STIFFNESS_FACTOR", "ACCURATE_TIME_STEP_FRACTION",
           "ACCURATE_UPDATE_INTERVAL", "FAST_STIFFNESS_FACTOR", "FAST_TIME_STEP_FRACTION", "FAST_UPDATE_INTERVAL", "FAST_PAPER_LENGTH_X",
           "FAST_PAPER_BED_THICKNESS", "FAST_SLEEP", "preset", "from_spec", "open_channel", "paper_water", "paper_air", "paper_viscous",
           "estimate_impacts", "ImpactEstimate", "TYPICAL_IMPACT_FACTOR", "FASTEST_IMPACT_FACTOR"]


class Scene(_core.Scene):
    """A scene from keyword arguments, validated.

    ``Scene(preset="paper-water", shields=0.3, size="small", settings="paper", bed={...}, ...)``
    starts from a preset (see :func:`preset` for the numerical settings and the nested dictionaries); ``Scene(shields=0.3, fluid={"density_ratio":
    2.65, "galileo_number": 20}, bed={...})`` without a preset starts from the defaults: the paper's
    box (1000 d x 1 d x 1000 d), an 11 d bed, the paper's contact law and the steady fluid column.
    Units: lengths in d, times in sqrt(d/g), velocities in sqrt(g d) (see :class:`pysed.UnitSystem`).
    ``with_fluid=False`` leaves the grains without fluid (buoyancy from ``simulation.density_ratio``).
    """

    def __init__(self, *, preset: Optional[str] = None, shields: Optional[float] = None, size: str = "small",
                 settings: str = "paper", bed: Optional[Mapping[str, Any]] = None, domain: Optional[Mapping[str, Any]] = None,
                 fluid: Optional[Mapping[str, Any]] = None, contact: Optional[Mapping[str, Any]] = None,
                 simulation: Optional[Mapping[str, Any]] = None, launch_speed: Optional[float] = None,
                 launch_fraction: Optional[float] = None, with_fluid: bool = True) -> None:
        super().__init__()
        if preset is not None:
            if shields is None:
                raise _core.ParameterError("shields: required with a preset")
            base = _preset(preset, shields, size, settings, bed=bed, domain=domain, fluid=fluid, contact=contact,
                           simulation=simulation, launch_speed=launch_speed, launch_fraction=launch_fraction)
            for name in ("preset", "size", "settings", "bed", "simulation", "with_fluid", "fluid", "launch_speed",
                         "launch_fraction"):
                setattr(self, name, getattr(base, name))
        else:
            f = self.fluid
            f.column = "steady"
            if shields is not None:
                f.shields = as_float("shields", shields)
            self.fluid = f
            _apply(self, bed=bed, domain=domain, fluid=fluid, contact=contact, simulation=simulation,
                   launch_speed=launch_speed, launch_fraction=launch_fraction)
        if not isinstance(with_fluid, bool):
            raise _core.ParameterError(f"with_fluid = {with_fluid!r} is invalid: True or False")
        self.with_fluid = with_fluid
        _refuse_replaced(self, simulation)
        self.validate()


__all__.append("Scene")
