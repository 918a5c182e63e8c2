"""Getting started: the flux against the Shields number, a sweep run on all cores (Dask)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import pysed

if __name__ == "__main__":  # the sweep starts worker processes: keep the script importable
    spec = {
        "scene": {"preset": "paper-water", "size": "small", "domain": {"length_x": 20.0}, "bed": {"thickness": 4.0}},
        "grid": {"shields": [0.2, 0.4, 0.6]},
        "run": {"until": 8.0, "sample_interval": 0.5},
    }
    ds = pysed.sweep(spec, output="flux-sweep", workers=2, progress=False)  # rerun: finished points are skipped
    fig, ax = plt.subplots()
    ax.errorbar(ds["shields"], ds["q_sat"], yerr=ds["q_sat_stderr"], marker="o")
    ax.set(xlabel="Shields number", ylabel="Q = q_sat / sqrt((s-1) g d^3)")
    fig.savefig("flux-curve.png")
    print(ds[["q_sat", "q_sat_stderr", "n", "ubar"]].to_dataframe())
