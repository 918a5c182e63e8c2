"""Mixing-length closures of the fluid column: the registry of the C++ core.

"duran" (the paper's Eq. 11: kappa = 0.4, gamma = 1/2, R_c = 7; another gamma without R_c takes
the R_c calibrated for the log-law intercept B = 5.2), "van-driest" (A+ = 26), "prandtl"
(l = kappa z), "laminar" (l = 0), "user" (an algebraic l(z, u*, nu) written in Python, see
:func:`user`). The clear fluid over a smooth wall can be computed here, in wall units.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

from . import _core
from ._options import as_float


def names() -> list[str]:
    """Names of the registered mixing-length closures."""
    return list(_core.closure_names())


def calibrate_r_c(gamma: float, *, kappa: float = 0.4, intercept: float = 5.2) -> float:
    """The duran closure's R_c giving the clear-water log-law intercept ``intercept`` for ``gamma``."""
    return _core.calibrate_r_c(as_float("gamma", gamma), as_float("kappa", kappa), as_float("intercept", intercept))


def clear_water_profile(z_plus: Sequence[float], closure: str = "duran", *, kappa: float = 0.4,
                        gamma: float = 0.5, r_c: Optional[float] = None, rtol: float = 1e-8) -> list[float]:
    """u+ at the (increasing) heights z+ above a smooth wall, solved with SUNDIALS CVODE."""
    return list(_core.clear_water_profile([as_float("z_plus", z) for z in z_plus], str(closure),
                                          as_float("kappa", kappa), as_float("gamma", gamma),
                                          math.nan if r_c is None else as_float("r_c", r_c),
                                          as_float("rtol", rtol)))


def user(mixing_length) -> dict:
    """Closure options for an algebraic mixing length written in Python, ``l(z, ustar, nu)`` [d]
    at height z above the wall (finite, >= 0), for prototyping: ``fluid={"closure":
    pysed.closure.user(f)}``. It is called at every face of the fluid grid in every column solve;
    not saved in run files."""
    if not callable(mixing_length):
        raise _core.ParameterError(f"closure.user: expected a function l(z, ustar, nu), got {type(mixing_length).__name__}")
    return {"closure": "user", "user_mixing_length": mixing_length}


__all__ = ["names", "calibrate_r_c", "clear_water_profile", "user"]
