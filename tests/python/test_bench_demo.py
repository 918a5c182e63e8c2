"""The benchmark script's interface and the demo's measurements."""
import json
import os
import subprocess
import sys

import numpy as np

from pysed import demo


def test_throughput_script_prints_the_documented_json(repo_root):
    out = subprocess.run(
        [sys.executable, os.path.join(repo_root, "bench", "throughput.py"), "--json", "--grains", "400",
         "--steps", "40", "--warmup", "10", "--threads", "1", "2"],
        check=True, capture_output=True, text=True, cwd="/").stdout
    rows = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    assert [r["threads"] for r in rows] == [1, 2]
    for r in rows:
        for key in ("grains", "threads", "steps", "particle_steps_per_second", "phases"):
            assert key in r
        assert r["steps"] == 40 and r["grains"] > 300
        assert set(r["phases"]) >= {"neighbours", "contacts", "integration"}
        assert r["particle_steps_per_second"] == r["grains"] * r["steps"] / r["wall_seconds"]


def test_demo_shears_the_top_layers_downstream():
    r = demo.run(length_x=30.0, thickness=5.0, duration=3.0, threads=1, quiet=True)
    assert r["settled"]
    assert r["flux"] > 0
    # Driven from above, resisted by the fixed bottom: the mean velocity grows with height through
    # the bed (bins holding at least 10 grains) and the top moves several times faster than the base.
    u = [p[2] for p in r["profile"] if p[3] >= 10]
    assert len(u) >= 3
    assert all(b > a for a, b in zip(u, u[1:]))
    assert u[-1] > 5 * abs(u[0])
