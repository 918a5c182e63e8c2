"""Bed preparation: random deposition settled under gravity, saved to and loaded from HDF5."""
from __future__ import annotations

import os
from typing import Any, Mapping, Optional

from . import _core
from ._options import as_float, as_int, contact_options, domain_options, grain_size_options


def prepare_bed(*, domain: Optional[Mapping[str, Any]] = None,
                grain_size: Optional[Mapping[str, Any]] = None,
                contact: Optional[Mapping[str, Any]] = None,
                grains: int = 0, thickness: float = 11.0, seed: int = 1,
                kinetic_energy_tolerance: float = 1e-6, rattler_fraction: float = 0.005,
                max_time: float = 1000.0, threads: int = 1) -> _core.Bed:
    """Deposits grains above a rough bottom and lets them settle.

    Parameters
    ----------
    domain: ``length_x`` (1000 d), ``width_y`` (1 d: quasi-2-D), ``height_z`` (1000 d),
        ``top`` ("open" | "lid"), ``bottom`` ("rough" | "flat").
    grain_size: ``distribution`` ("uniform" | "monodisperse" | "lognormal"),
        ``uniform_half_width`` (0.2), ``lognormal_sigma`` (0.2), ...
    contact: contact-law options, see :mod:`pysed.contact`.
    grains: number of mobile grains; 0 derives it from ``thickness`` [d].
    kinetic_energy_tolerance: settled when the mean kinetic energy per grain [m g d], the most
        energetic ``rattler_fraction`` left out, is below it.
    max_time: give up after this simulated time [sqrt(d/g)]; the bed then has ``settled = False``.

    The paper's reference bed is ``prepare_bed()`` itself: 1000 d x 1 d, about 15000 grains.
    """
    opts = _core.BedOptions()
    opts.domain = domain_options(domain)
    opts.grain_size = grain_size_options(grain_size)
    opts.contact = contact_options(contact)
    opts.grains = as_int("grains", grains, 0, 2 ** 31 - 1)
    opts.thickness = as_float("thickness", thickness)
    opts.seed = as_int("seed", seed, 0, 2 ** 64 - 1)
    opts.kinetic_energy_tolerance = as_float("kinetic_energy_tolerance", kinetic_energy_tolerance)
    opts.rattler_fraction = as_float("rattler_fraction", rattler_fraction)
    opts.max_time = as_float("max_time", max_time)
    opts.threads = as_int("threads", threads, 1, 256)
    return _core.prepare_bed(opts)


def save_bed(path: str | os.PathLike, bed: _core.Bed) -> None:
    """Writes a bed to an HDF5 file (layout documented in libsed/io/bed_file.hpp and the README)."""
    if not isinstance(bed, _core.Bed):
        raise _core.ParameterError(f"bed = {bed!r} is invalid: a pysed.Bed (from prepare_bed or load_bed)")
    _core.save_bed(os.fspath(path), bed)


def load_bed(path: str | os.PathLike) -> _core.Bed:
    """Reads a bed written by :func:`save_bed`."""
    return _core.load_bed(os.fspath(path))
