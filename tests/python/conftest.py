import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def small_bed():
    import pysed

    return pysed.prepare_bed(domain={"length_x": 30.0, "width_y": 1.0, "height_z": 100.0},
                             thickness=6.0, seed=2)


@pytest.fixture
def repo_root():
    return ROOT
