"""Keyword arguments -> validated C++ option structs (unknown names are errors, not ignored)."""
from __future__ import annotations

import math
from typing import Any, Mapping, Optional

from . import _core
from ._core import ParameterError


def _fields(obj: Any) -> list[str]:
    return sorted(n for n in dir(obj) if not n.startswith("_") and not callable(getattr(obj, n)))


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
        try:
            setattr(obj, key, value)
        except TypeError as err:
            current = getattr(obj, key)
            raise ParameterError(
                f"{what}.{key} = {value!r} has the wrong type: expected {type(current).__name__}"
            ) from err
    return obj


def contact_options(values: Optional[Mapping[str, Any]] = None) -> _core.ContactOptions:
    opts = fill(_core.ContactOptions(), values, "contact")
    if values is not None and "restitution" in values and values["restitution"] is None:
        opts.restitution = math.nan
    opts.validate()
    return opts


def domain_options(values: Optional[Mapping[str, Any]] = None) -> _core.DomainOptions:
    return fill(_core.DomainOptions(), values, "domain")


def grain_size_options(values: Optional[Mapping[str, Any]] = None) -> _core.GrainSizeOptions:
    opts = fill(_core.GrainSizeOptions(), values, "grain_size")
    opts.validate()
    return opts
