"""The paper's scenes as presets, in two sizes.

``paper_water(shields=0.3, size="small")`` (s = 2, R = 10), ``paper_air(...)`` (s = 2000, R = 10),
``paper_viscous(...)`` (s = 2, R = 0.1) return a :class:`pysed.Scene` to give to
:class:`pysed.Simulation`. Sizes: ``"paper"`` is the paper's box (1000 d x 1 d, a bed of about 15000
grains, 11 d thick); ``"small"`` a short box for tests and demos (40 d with 6 d of bed; for air
200 d with 4 d of bed, because the wind carries only a few grains per 50 d of bed near threshold).
Any field can be changed through the nested keyword dictionaries: ``bed={"thickness": 4,
"seed": 2}``, ``domain={"length_x": 100}``, ``fluid={"dz": 0.2}``, ``contact={...}``,
``simulation={"threads": 2}``, or on the returned scene (``scene.fluid.height = 100``).
"""
from __future__ import annotations

from typing import Any, Mapping, Optional

from . import _core
from ._options import as_float, fill


def names() -> list[str]:
    """The preset names."""
    return list(_core.scene_preset_names())


def sizes() -> list[str]:
    return list(_core.scene_size_names())


def preset(name: str, *, shields: float, size: str = "small",
           bed: Optional[Mapping[str, Any]] = None, domain: Optional[Mapping[str, Any]] = None,
           fluid: Optional[Mapping[str, Any]] = None, contact: Optional[Mapping[str, Any]] = None,
           simulation: Optional[Mapping[str, Any]] = None,
           launch_speed: Optional[float] = None) -> _core.Scene:
    """The scene ``name`` (see :func:`names`) at the Shields number ``shields`` (> 0) in ``size``
    ("small" | "paper"), with the given fields changed, validated."""
    scene = _core.scene_preset(str(name), as_float("shields", shields), str(size))
    if bed:
        b = scene.bed
        fill(b, bed, "bed")
        scene.bed = b
    if domain:
        b = scene.bed
        d = b.domain
        fill(d, domain, "domain")
        b.domain = d
        scene.bed = b
    if contact:
        b = scene.bed
        c = b.contact
        fill(c, {k: v for k, v in contact.items() if v is not None}, "contact")
        if contact.get("restitution", 0.0) is None:
            c.restitution = float("nan")
        c.validate()
        b.contact = c
        scene.bed = b
    if fluid:
        f = scene.fluid
        nested = {k: fluid[k] for k in ("drag", "closure") if k in fluid}
        fill(f, {k: v for k, v in fluid.items() if k not in nested}, "fluid")
        for key, values in nested.items():
            part = getattr(f, key)
            fill(part, values, f"fluid.{key}")
            setattr(f, key, part)
        scene.fluid = f
    if simulation:
        o = scene.simulation
        fill(o, simulation, "simulation")
        scene.simulation = o
    if launch_speed is not None:
        scene.launch_speed = as_float("launch_speed", launch_speed)
    scene.validate()
    return scene


def paper_water(shields: float = 0.3, size: str = "small", **fields: Any) -> _core.Scene:
    """The paper's water-like scene: s = 2, R = 10 (threshold Shields ~0.12)."""
    return preset("paper-water", shields=shields, size=size, **fields)


def paper_air(shields: float = 0.01, size: str = "small", **fields: Any) -> _core.Scene:
    """The paper's air-like scene: s = 2000, R = 10 (threshold Shields ~0.004); saltation is seeded
    (``launch_speed``) and the fluid column is the paper's steady one."""
    return preset("paper-air", shields=shields, size=size, **fields)


def paper_viscous(shields: float = 0.5, size: str = "small", **fields: Any) -> _core.Scene:
    """The paper's viscous scene: s = 2, R = 0.1."""
    return preset("paper-viscous", shields=shields, size=size, **fields)


__all__ = ["names", "sizes", "preset", "paper_water", "paper_air", "paper_viscous"]


class Scene(_core.Scene):
    """A scene from keyword arguments, validated.

    ``Scene(preset="paper-water", shields=0.3, size="small", bed={...}, ...)`` starts from a preset
    (see :func:`preset` for the nested dictionaries); ``Scene(shields=0.3, fluid={"density_ratio":
    2.65, "galileo_number": 20}, bed={...})`` without a preset starts from the defaults: the paper's
    box (1000 d x 1 d x 1000 d), an 11 d bed, the paper's contact law and the steady fluid column.
    Units: lengths in d, times in sqrt(d/g), velocities in sqrt(g d) (see :class:`pysed.UnitSystem`).
    ``with_fluid=False`` leaves the grains without fluid (buoyancy from ``simulation.density_ratio``).
    """

    def __init__(self, *, preset: Optional[str] = None, shields: Optional[float] = None, size: str = "small",
                 bed: Optional[Mapping[str, Any]] = None, domain: Optional[Mapping[str, Any]] = None,
                 fluid: Optional[Mapping[str, Any]] = None, contact: Optional[Mapping[str, Any]] = None,
                 simulation: Optional[Mapping[str, Any]] = None, launch_speed: Optional[float] = None,
                 with_fluid: bool = True) -> None:
        super().__init__()
        if preset is not None:
            if shields is None:
                raise _core.ParameterError("shields: required with a preset")
            base = globals()["preset"](preset, shields=shields, size=size, bed=bed, domain=domain, fluid=fluid,
                                        contact=contact, simulation=simulation, launch_speed=launch_speed)
            for name in ("preset", "size", "bed", "simulation", "with_fluid", "fluid", "launch_speed"):
                setattr(self, name, getattr(base, name))
        else:
            f = self.fluid
            f.column = "steady"
            if shields is not None:
                f.shields = as_float("shields", shields)
            self.fluid = f
            for section, values in (("bed", bed), ("simulation", simulation)):
                if values:
                    obj = getattr(self, section)
                    fill(obj, values, section)
                    setattr(self, section, obj)
            if domain:
                b = self.bed
                d = b.domain
                fill(d, domain, "domain")
                b.domain = d
                self.bed = b
            if contact:
                b = self.bed
                c = b.contact
                fill(c, {k: v for k, v in contact.items() if v is not None}, "contact")
                b.contact = c
                self.bed = b
            if fluid:
                f = self.fluid
                nested = {k: fluid[k] for k in ("drag", "closure") if k in fluid}
                fill(f, {k: v for k, v in fluid.items() if k not in nested}, "fluid")
                for key, values in nested.items():
                    part = getattr(f, key)
                    fill(part, values, f"fluid.{key}")
                    setattr(f, key, part)
                self.fluid = f
            if launch_speed is not None:
                self.launch_speed = as_float("launch_speed", launch_speed)
        self.with_fluid = bool(with_fluid)
        self.validate()


__all__.append("Scene")
