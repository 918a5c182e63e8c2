"""Keyword arguments -> validated C++ option structs (unknown names are errors, not ignored)."""
from __future__ import annotations

import math
import numbers
from typing import Any, Mapping, Optional

from . import _core
from ._core import ParameterError


def as_float(name: str, value: Any) -> float:
    """A real number, or a ParameterError naming the parameter (range checks happen in the core)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {value!r} has the wrong type: expected a number")
    return float(value)


def as_int(name: str, value: Any, lo: int, hi: int) -> int:
    """An integer in [lo, hi], or a ParameterError naming the parameter."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{name} = {value!r} has the wrong type: expected an integer")
    if not lo <= int(value) <= hi:
        raise ParameterError(f"{name} = {value!r} is invalid: must be in [{lo}, {hi}]")
    return int(value)


def _fields(obj: Any) -> list[str]:
    return sorted(n for n in dir(obj) if not n.startswith("_") and not callable(getattr(obj, n)))


def _set(obj: Any, key: str, value: Any, what: str) -> None:
    """``obj.key = value``. The core takes only a value of the field's own type (a flag only True
    or False, a number only a number and not a flag, so that nan, 2 or "no" never become True and
    True never becomes 1) and names the struct's type in its ParameterError; this names ``what``."""
    try:
        setattr(obj, key, value)
    except ParameterError as err:
        own = f"{type(obj).__name__}.{key} = "
        if not str(err).startswith(own):
            raise
        raise ParameterError(f"{what}.{key} = {str(err)[len(own):]}") from None


def fill(obj: Any, values: Optional[Mapping[str, Any]], what: str) -> Any:
    """Sets each key of ``values`` on ``obj``; an unknown key lists the valid ones."""
    if values is None:
        return obj
    if not isinstance(values, Mapping):
        raise ParameterError(f"{what}: expected a dict of options, got {type(values).__name__}")
    valid = _fields(obj)
    for key, value in values.items():
        if key not in valid:
            raise ParameterError(f"{what}: unknown option '{key}'; valid options: {', '.join(valid)}")
        _set(obj, key, value, what)
    return obj


#: SimulationOptions fields that a scene sets from its own sections when the run is built (so a
#: value given under ``simulation`` would be silently replaced): where to give each instead.
SCENE_OWNED = {"contact": "the scene's contact law is bed.contact: give contact={...}",
               "domain": "the scene's box is bed.domain (domain={...} when the scene is made)"}


def refuse_scene_owned(values: Optional[Mapping[str, Any]], what: str) -> None:
    """A ParameterError for ``simulation`` keys that the scene would overwrite (see SCENE_OWNED)."""
    for key in SCENE_OWNED:
        if values and key in values:
            raise ParameterError(f"{what}.{key} is not used by a scene ({SCENE_OWNED[key]})")


def contact_changes(values: Mapping[str, Any]) -> dict:
    """Contact fields to set on a scene's ``bed.contact``; ``restitution=None`` means damping from
    ``normal_damping`` (stored as NaN)."""
    c = dict(values)
    if "restitution" in c and c["restitution"] is None:
        c["restitution"] = math.nan
    return c


def contact_options(values: Optional[Mapping[str, Any]] = None) -> _core.ContactOptions:
    """``restitution=None`` (the default) means: damping from ``normal_damping``."""
    if isinstance(values, Mapping):
        values = contact_changes(values)
    opts = fill(_core.ContactOptions(), values, "contact")
    opts.validate()
    return opts


def domain_options(values: Optional[Mapping[str, Any]] = None) -> _core.DomainOptions:
    return fill(_core.DomainOptions(), values, "domain")


def grain_size_options(values: Optional[Mapping[str, Any]] = None) -> _core.GrainSizeOptions:
    opts = fill(_core.GrainSizeOptions(), values, "grain_size")
    opts.validate()
    return opts


def _is_options(value: Any) -> bool:
    return type(value).__module__.endswith("_core") and not isinstance(value, (str, bytes))


def to_dict(obj: Any) -> dict:
    """The fields of an option struct (nested structs as nested dicts); NaN stays NaN."""
    out = {}
    for name in _fields(obj):
        value = getattr(obj, name)
        out[name] = to_dict(value) if _is_options(value) else value
    return out


def from_dict(obj: Any, values: Mapping[str, Any], what: str) -> Any:
    """Sets the fields of ``obj`` from ``values`` (as written by :func:`to_dict`), recursively."""
    if not isinstance(values, Mapping):
        raise ParameterError(f"{what}: expected a table of options, got {values!r}")
    valid = _fields(obj)
    for key, value in values.items():
        if key not in valid:
            raise ParameterError(f"{what}: unknown option '{key}'; valid options: {', '.join(valid)}")
        current = getattr(obj, key)
        if _is_options(current) and isinstance(value, type(current)):  # a struct given whole
            setattr(obj, key, value)
        elif _is_options(current):
            if not isinstance(value, Mapping):
                raise ParameterError(f"{what}.{key}: expected a table of options, got {value!r}")
            from_dict(current, value, f"{what}.{key}")
            setattr(obj, key, current)
        else:
            _set(obj, key, value, what)
    return obj
