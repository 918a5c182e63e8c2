"""The measured scalars against their definitions on a state with known velocities."""
import math

import numpy as np
import pytest

import pysed
from pysed import measure, scenes


def test_flux_density_and_mean_velocity_of_a_uniform_slide():
    sim = pysed.Simulation(scenes.paper_water(0.3, bed={"thickness": 2.0}, domain={"length_x": 8.0}))
    g = sim.grains
    mobile = np.asarray(g.fixed) == 0
    vx = np.asarray(g.vx)
    vx[:] = 0.0
    vx[mobile] = 1.5  # every mobile grain slides at 1.5 sqrt(g d)
    phi_b, s = sim.bed.volume_fraction, 2.0
    area = 8.0 * 1.0
    volume = (np.pi / 6 * np.asarray(g.diameter) ** 3)[mobile].sum()
    m = measure.scalars(sim, phi_b, s)
    assert m["q_sat"] == pytest.approx(1.5 * volume / (area * phi_b) / math.sqrt(s - 1), rel=1e-12)  # Eq. 12
    assert m["n"] == pytest.approx(mobile.sum() / area, rel=1e-12)  # Eq. 14: all grains count as moving
    assert m["ubar"] == pytest.approx(1.5, rel=1e-12)
    # half of them at rest: n halves, ubar stays the speed of the moving ones
    idx = np.nonzero(mobile)[0]
    vx[idx[::2]] = 0.0
    m = measure.scalars(sim, phi_b, s)
    assert m["n"] == pytest.approx(len(idx[1::2]) / area, rel=1e-12)
    assert m["ubar"] == pytest.approx(1.5, rel=1e-12)


def test_bed_surface_is_where_phi_falls_through_half_phi_b():
    z = (np.arange(40) + 0.5) * 0.25
    phi = np.clip(0.6 * (5.0 - z) / 2.0, 0.0, 0.6)  # 0.6 below z = 3, 0 above z = 5, linear between
    assert measure.surface_height(phi, z, 0.6) == pytest.approx(4.0, abs=1e-12)
