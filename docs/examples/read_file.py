"""The run file: the layout through h5py, the estimates through pysed, snapshots for ParaView."""
import json

import h5py

import pysed

scene = pysed.scenes.paper_water(shields=0.4, size="small", domain={"length_x": 12.0}, bed={"thickness": 3.0})
pysed.Simulation(scene).run(3.0, output="run.h5", sample_interval=0.5, snapshot_interval=1.0)

with h5py.File("run.h5", "r") as h5:
    print(sorted(h5))                    # bed, checkpoint, h5md, particles, profiles, timeseries
    print(h5.attrs["status"], h5.attrs["created"])
    saved = json.loads(h5.attrs["scene"])  # the full scene, every field
    assert saved["fluid"]["shields"] == 0.4
    positions = h5["particles/all/position/value"]  # (snapshots, grains, 3) [d]
    print(positions.shape, h5["particles/all/position/time"][()])
    z, u = h5["profiles/z"][()], h5["profiles/u"][-1]  # the last profile of u / u*

result = pysed.open("run.h5")
print(result.summary()["q_sat"], result.estimate("n"))
ds = result.to_xarray()
print(ds)
