"""pysed: grain-resolved simulation of sediment transport by a fluid.

Grains are spheres moved by a discrete element method (the C++ core libsed, exposed as the
private extension ``pysed._core``), coupled to a Reynolds-averaged fluid column
(:mod:`pysed.fluid`); the paper's scenes are in :mod:`pysed.scenes`. Everything is in
the reduced units of Duran, Andreotti & Claudin (2014): lengths in mean grain diameters d, times
in sqrt(d/g), masses in m = (pi/6) rho_p d^3 (see :class:`UnitSystem` for SI conversion).
"""
from __future__ import annotations

from . import _core
from ._core import (
    Bed,
    Grains,
    InstabilityError,
    IoError,
    ParameterError,
    SleepOptions,
    SolverError,
    UnitSystem,
    __version__,
)
from . import closure, contact, drag, fluid, measure, scenes, statistics
from .bed import load_bed, prepare_bed, save_bed
from .scenes import Scene
from .simulation import (BedErodedWarning, Simulation, SoftContactWarning, TransportCeasedWarning, from_checkpoint,
                         resume)
from .runfile import open_run as open  # noqa: A001 - pysed.open("out.h5")
from .sweeps import open_sweep, sweep

__all__ = [
    "Bed",
    "BedErodedWarning",
    "SoftContactWarning",
    "TransportCeasedWarning",
    "Grains",
    "InstabilityError",
    "IoError",
    "ParameterError",
    "Scene",
    "Simulation",
    "SleepOptions",
    "SolverError",
    "UnitSystem",
    "__version__",
    "closure",
    "contact",
    "drag",
    "fluid",
    "load_bed",
    "prepare_bed",
    "save_bed",
    "open",
    "resume",
    "scenes",
    "statistics",
    "measure",
    "open_sweep",
    "sweep",
]
