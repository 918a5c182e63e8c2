"""Getting started: one run of the paper's water scene, its HDF5 run file read back."""
import h5py
import numpy as np

import pysed

# The paper's water-like scene (s = 2, R = 10) at Shields 0.4, in a small box for a quick look.
scene = pysed.scenes.paper_water(shields=0.4, size="small", domain={"length_x": 20.0}, bed={"thickness": 4.0})
sim = pysed.Simulation(scene, threads=2)
summary = sim.run(10.0, output="first-run.h5", sample_interval=0.5)
print(f"q_sat = {summary['q_sat']:.3g} +- {summary['q_sat_stderr']:.2g} (in sqrt((s-1) g d^3))")

# The run file is plain HDF5: time series, profiles, particle snapshots, a checkpoint, provenance.
with h5py.File("first-run.h5", "r") as h5:
    time = h5["timeseries/time"][()]
    flux = h5["timeseries/q_sat"][()]
    print("written by pysed", h5.attrs["pysed_version"], "at commit", h5.attrs["git_commit"][:10])
    print("profiles:", sorted(h5["profiles"]))

# The same through pysed: the steady-state estimate and an xarray Dataset.
result = pysed.open("first-run.h5")
ds = result.to_xarray()
assert np.allclose(ds["q_sat"].values, flux) and len(time) == 20
print(result.summary()["q_sat"], ds["u"].dims)
