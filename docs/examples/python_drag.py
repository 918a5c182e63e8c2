"""Extending: a drag law prototyped in Python, checked against the built-in one it re-implements."""
import math

import numpy as np

import pysed
from pysed import scenes


def ferguson_church(re):
    """G(Re) = Re C_d(Re) for Ferguson & Church 2004 with C_inf = 0.5, R_c = 24 (the paper's Eq. 5)."""
    a = math.sqrt(0.5 * re) + math.sqrt(24.0)
    return a * a


base = dict(size="small", bed={"thickness": 2.0}, domain={"length_x": 8.0})
bed = pysed.Simulation(scenes.paper_water(0.5, **base)).bed  # one bed for both runs
built_in = pysed.Simulation(scenes.paper_water(0.5, **base), bed=bed)
python = pysed.Simulation(scenes.paper_water(0.5, fluid={"drag": pysed.drag.user(ferguson_church)}, **base), bed=bed)
for sim in (built_in, python):
    sim.run_until(0.5)
# The test of a new law: it reproduces a known one exactly, then the analytic limit (here Stokes:
# G -> 24 at small Re, so the settling velocity is (s - 1) g d^2 / (18 nu)).
assert np.asarray(python.grains.vx).tobytes() == np.asarray(built_in.grains.vx).tobytes()
print("the Python law drives the run bit for bit like the built-in one")
