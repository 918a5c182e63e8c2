"""Extending: a mixing-length closure prototyped in Python (van Driest's), against the built-in one."""
import math

import numpy as np

import pysed
from pysed import scenes


def van_driest(z, ustar, nu):
    """l = kappa z (1 - exp(-z u* / (nu A+))), A+ = 26: the clear-water reference of the paper's Eq. 11."""
    return 0.4 * z * -math.expm1(-z * ustar / (nu * 26.0))


base = dict(size="small", bed={"thickness": 2.0}, domain={"length_x": 8.0})
bed = pysed.Simulation(scenes.paper_water(0.5, **base)).bed
built_in = pysed.Simulation(scenes.paper_water(0.5, fluid={"closure": {"closure": "van-driest"}}, **base), bed=bed)
python = pysed.Simulation(scenes.paper_water(0.5, fluid={"closure": pysed.closure.user(van_driest)}, **base), bed=bed)
for sim in (built_in, python):
    sim.run_until(0.3)
assert np.asarray(python.fluid.u).tobytes() == np.asarray(built_in.fluid.u).tobytes()

# And the analytic limit of any closure: the clear-water law of the wall, u+ = ln(z+)/kappa + B.
z_plus = np.geomspace(200, 2000, 20)  # well above the buffer layer
u_plus = pysed.closure.clear_water_profile(z_plus, "van-driest")
slope = np.polyfit(np.log(z_plus), u_plus, 1)[0]
assert abs(slope - 1 / 0.4) < 0.05
print(f"log-law slope 1/kappa = {slope:.3f}")
