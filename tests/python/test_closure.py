"""Mixing-length closures from Python: the clear-water law of the wall (PHYSICS.md numbers)."""
import math

import pytest

import pysed


def test_registry():
    assert set(pysed.closure.names()) == {"duran", "van-driest", "prandtl", "laminar", "user"}


def test_duran_clear_water_numbers():
    u = pysed.closure.clear_water_profile([5.0, 30.0, 100.0, 3000.0])
    assert u[:3] == pytest.approx([4.95, 12.98, 16.48], abs=0.02)
    assert u[3] - math.log(3000.0) / 0.4 == pytest.approx(5.15, abs=0.02)


def test_calibration_and_errors():
    assert pysed.closure.calibrate_r_c(0.25) == pytest.approx(15.3, rel=0.01)
    with pytest.raises(pysed.ParameterError, match=r"closure.closure = 'k-epsilon' is unknown"):
        pysed.closure.clear_water_profile([1.0], "k-epsilon")
    with pytest.raises(pysed.ParameterError, match=r"z\[1\] = 1 is invalid"):
        pysed.closure.clear_water_profile([2.0, 1.0])
