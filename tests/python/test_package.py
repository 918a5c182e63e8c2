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


def test_cpp_test_names_do_not_hang_catch2_s_console_reporter(repo_root):
    # Catch2 v2 (2.13, the Debian package) indents a wrapped test name at its first ": "; where the
    # name is longer than a line (79 columns) and that colon sits near its end, the indent leaves
    # no width and the reporter loops forever printing the failure's header, ignoring SIGTERM and
    # filling the disk (seen: 51 GB in 12 minutes). A failing test must fail, not hang the suite.
    import glob
    bad = []
    for path in glob.glob(os.path.join(repo_root, "tests", "cpp", "**", "*.cpp"), recursive=True):
        for name in re.findall(r'TEST_CASE\(\s*"((?:[^"\\]|\\.)*)"', open(path).read()):
            colon = name.find(": ")
            if len(name) > 79 and colon >= 0 and colon + 2 > 60:
                bad.append(f"{os.path.basename(path)}: {name!r} (': ' at column {colon})")
    assert not bad, "rename these (move the ': ' before column 60, or shorten the name): " + "; ".join(bad)
