"""The coupled fluid from Python: presets, validation, a water-like bed that transports."""
import math

import numpy as np
import pytest

import pysed


def test_presets_and_errors():
    assert set(pysed.fluid.preset_names()) == {"paper-water", "paper-air", "paper-viscous"}
    o = pysed.fluid.options("paper-air", shields=0.01)
    assert (o.density_ratio, o.galileo_number) == (2000.0, 10.0)
    assert o.ustar() == pytest.approx(math.sqrt(0.01 * 1999))
    with pytest.raises(pysed.ParameterError, match=r"preset = 'paper-lava' is unknown"):
        pysed.fluid.options("paper-lava")
    with pytest.raises(pysed.ParameterError, match=r"fluid.shields = -1 is invalid"):
        pysed.fluid.options(shields=-1.0)
    with pytest.raises(pysed.ParameterError, match=r"fluid: unknown option 'shield'"):
        pysed.fluid.options(shield=0.3)


def test_water_like_bed_transports(small_bed):
    sim = pysed.Simulation(small_bed, density_ratio=2.0)
    fluid = sim.add_fluid(preset="paper-water", shields=0.3, height=40.0)
    sim.run_until(10.0)
    g = sim.grains
    mobile = g.fixed == 0
    q = np.sum(np.pi / 6 * g.diameter[mobile] ** 3 * g.vx[mobile]) / (small_bed.domain.length_x * small_bed.volume_fraction)
    assert q > 0.05  # downstream transport
    assert fluid.updates > 1
    u = np.asarray(fluid.u)
    assert np.all(np.diff(u[len(u) // 2:]) > 0)  # the flow speeds up with height above the bed


def test_fluid_density_ratio_must_match(small_bed):
    sim = pysed.Simulation(small_bed)  # no buoyancy
    with pytest.raises(pysed.ParameterError, match="density_ratio"):
        sim.add_fluid(preset="paper-water")


def test_fluid_from_si():
    u = pysed.UnitSystem(diameter_m=2e-4, grain_density=2650.0, fluid_density=1.2, kinematic_viscosity=1.5e-5)
    f = pysed.fluid.from_si(u, shear_velocity=0.3, height=300.0)
    assert f.density_ratio == pytest.approx(2650 / 1.2)
    assert f.shields == pytest.approx(1.2 * 0.09 / ((2650 - 1.2) * 9.81 * 2e-4))
    assert f.height == 300.0
    with pytest.raises(pysed.ParameterError, match="shear_velocity = -1 is invalid"):
        pysed.fluid.from_si(u, shear_velocity=-1.0)
