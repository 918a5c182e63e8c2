"""Package-level facts: one version, type stubs that cover the extension, SI units."""
import math
import os
import re

import pytest

import pysed
from pysed import _core


def test_single_version_source(repo_root):
    cmake = open(os.path.join(repo_root, "CMakeLists.txt")).read()
    version = re.search(r"project\(libsed VERSION ([0-9.]+)", cmake).group(1)
    assert pysed.__version__ == _core.__version__ == version


def test_type_stubs_cover_the_extension():
    stub = open(os.path.join(os.path.dirname(pysed.__file__), "_core.pyi")).read()
    for name in dir(_core):
        if not name.startswith("_"):
            assert re.search(rf"\b(class|def) {name}\b|^{name}: ", stub, re.M), \
                f"_core.{name} missing from _core.pyi (make stubs)"


def test_si_conversion_matches_the_reduced_control_numbers():
    u = pysed.UnitSystem(diameter_m=2e-4, grain_density=2650.0, fluid_density=1.2, kinematic_viscosity=1.5e-5)
    s, R = u.density_ratio(), u.galileo_number()
    assert u.reduced_viscosity() == pytest.approx(math.sqrt(s - 1) / R, rel=1e-12)
    theta = 0.01
    assert u.shields_number(math.sqrt(theta * (s - 1)) * u.velocity()) == pytest.approx(theta, rel=1e-12)


def test_bad_si_input_names_the_parameter():
    with pytest.raises(pysed.ParameterError, match=r"units.kinematic_viscosity = -1 is invalid: must be > 0"):
        pysed.UnitSystem(kinematic_viscosity=-1.0)
