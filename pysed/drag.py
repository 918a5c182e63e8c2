"""Drag laws: the registry of the C++ core.

``names()`` lists the laws: "ferguson-church" (the paper's, C_inf = 0.5, R_c = 24), "stokes",
"schiller-naumann", "dallavalle", and "user": a law written in Python for prototyping,
``fluid={"drag": pysed.drag.user(lambda re: ...)}`` with the function G(Re) = Re C_d(Re). It is
called once per grain and step, from the core: ``bench/python_drag.py`` measures its cost against
the built-in law (see the README). A user law is not saved in run files (resume needs it again).
"""
from __future__ import annotations

from typing import Any, Mapping, Union

from . import _core
from ._options import as_float, fill


def names() -> list[str]:
    """Names of the registered drag laws."""
    return list(_core.drag_names())


def terminal_velocity(law: Union[str, Mapping[str, Any], "_core.DragOptions"] = "ferguson-church", *,
                      diameter: float = 1.0, density_ratio: float, galileo_number: float) -> float:
    """Settling velocity [sqrt(g d)] of a grain of ``diameter`` [d] in fluid at rest (s = rho_p/rho_f,
    R = (d/nu) sqrt((s-1) g d)), the root of the law's own force balance. ``law``: a law's name (its
    default constants), or drag options (a ``DragOptions``, e.g. ``scene.fluid.drag``, or their dict:
    ``{"law": "ferguson-church", "c_inf": 1.0}``). The grain is alone (phi = 0), so a hindrance
    exponent in the options has no effect."""
    args = (as_float("diameter", diameter), as_float("density_ratio", density_ratio),
            as_float("galileo_number", galileo_number))
    if isinstance(law, str):
        return _core.terminal_velocity(law, *args)
    if isinstance(law, Mapping):
        law = fill(_core.DragOptions(), law, "drag")
    if not isinstance(law, _core.DragOptions):
        raise _core.ParameterError(f"terminal_velocity: law = {law!r} is invalid: a law's name ({', '.join(names())}), "
                                   "a DragOptions or a dict of drag options")
    return _core.terminal_velocity(law, *args)


def user(re_times_cd) -> dict:
    """Drag options for a law given as a Python function G(Re) = Re C_d(Re) (finite, >= 0)."""
    if not callable(re_times_cd):
        raise _core.ParameterError(f"drag.user: expected a function G(Re), got {type(re_times_cd).__name__}")
    return {"law": "user", "user_re_times_cd": re_times_cd}


__all__ = ["names", "terminal_velocity", "user"]
