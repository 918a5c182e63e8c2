"""Drag laws and closures written in Python drive the run exactly as the same models built in."""
import math

import numpy as np
import pytest

import pysed
from pysed import scenes


def ferguson_church(re):
    a = math.sqrt(0.5 * re) + math.sqrt(24.0)
    return a * a


def test_python_law_reproduces_the_built_in_run_bit_for_bit():
    base = dict(bed={"thickness": 2.0}, domain={"length_x": 8.0})
    bed = pysed.Simulation(scenes.paper_water(0.5, **base)).bed
    built_in = pysed.Simulation(scenes.paper_water(0.5, **base), bed=bed)
    python = pysed.Simulation(scenes.paper_water(0.5, fluid={"drag": pysed.drag.user(ferguson_church)}, **base), bed=bed)
    for sim in (built_in, python):
        sim.run_until(0.5)
    assert np.asarray(python.grains.vx).tobytes() == np.asarray(built_in.grains.vx).tobytes()


def test_bad_python_laws_are_refused():
    with pytest.raises(pysed.ParameterError, match="expected a function"):
        pysed.drag.user(3.0)
    bad = scenes.paper_water(0.5, bed={"thickness": 2.0}, domain={"length_x": 8.0},
                             fluid={"drag": pysed.drag.user(lambda re: float("nan"))})
    with pytest.raises(pysed.ParameterError, match=r"user_re_times_cd\(Re = 0\) = nan is invalid"):
        pysed.Simulation(bad)  # the first force evaluation already calls it


def test_python_closure_reproduces_the_built_in_van_driest_run():
    def van_driest(z, ustar, nu):  # l = kappa z (1 - exp(-z u* / (nu A+)))
        return 0.4 * z * -math.expm1(-z * ustar / (nu * 26.0))

    base = dict(bed={"thickness": 2.0}, domain={"length_x": 8.0})
    bed = pysed.Simulation(scenes.paper_water(0.5, **base)).bed
    built_in = pysed.Simulation(scenes.paper_water(0.5, fluid={"closure": {"closure": "van-driest"}}, **base), bed=bed)
    python = pysed.Simulation(scenes.paper_water(0.5, fluid={"closure": pysed.closure.user(van_driest)}, **base),
                              bed=bed)
    for sim in (built_in, python):
        sim.run_until(0.3)
    assert np.asarray(python.fluid.u).tobytes() == np.asarray(built_in.fluid.u).tobytes()
    assert np.asarray(python.grains.vx).tobytes() == np.asarray(built_in.grains.vx).tobytes()
    with pytest.raises(pysed.ParameterError, match=r"user_mixing_length\(z = 0\) = -1 is invalid"):
        pysed.Simulation(scenes.paper_water(0.5, fluid={"closure": pysed.closure.user(lambda z, u, n: -1.0)},
                                            **base), bed=bed)
