"""The benchmark script's interface and the demo's measurements."""
import json
import os
import subprocess
import sys

import numpy as np

import pysed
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


def test_demo_writes_the_run_file_and_the_summary(tmp_path):
    out = tmp_path / "demo" / "out.h5"
    r = demo.run(output=str(out), until=4.0, length_x=12.0, threads=2, quiet=True)
    assert out.exists() and os.path.exists(r["summary_png"])
    assert r["q_sat"] > 0 and r["q_sat_stderr"] > 0 and r["n"] > 0 and r["ubar"] > 0
    res = pysed.open(out)
    assert res.scene.preset == "paper-water" and res.scene.fluid.shields == 0.3
