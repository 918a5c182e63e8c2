"""The Simulation wrapper: zero-copy state, validated keywords, free fall, determinism."""
import math

import numpy as np
import pytest

import pysed

BOX = {"length_x": 10.0, "width_y": 10.0, "height_z": 50.0, "bottom": "flat"}


def one_grain(z=20.0):
    return pysed.Grains.from_arrays(x=[5.0], y=[5.0], z=[z], diameter=[1.0])


def test_grain_arrays_are_zero_copy_views():
    sim = pysed.Simulation(one_grain(), domain=BOX, gravity=(0, 0, 0))
    x = sim.grains.x
    assert np.shares_memory(x, sim.grains.x)
    sim.grains.vx[0] = 2.0  # writes reach the simulation
    sim.run_until(1.0)
    assert x[0] == pytest.approx(5.0 + 2.0 * sim.time, rel=1e-12) or x[0] == pytest.approx(
        (5.0 + 2.0 * sim.time) % 10.0, rel=1e-12)


@pytest.mark.parametrize("density_ratio, g_eff", [(math.inf, 1.0), (2.0, 0.5), (2650 / 1.2, 1 - 1.2 / 2650)])
def test_free_fall_with_buoyancy_is_exact(density_ratio, g_eff):
    """Velocity Verlet integrates a constant acceleration exactly: z = z0 - g (1 - 1/s) t^2 / 2."""
    sim = pysed.Simulation(one_grain(), domain=BOX, density_ratio=density_ratio)
    sim.step(1000)
    t = sim.time
    assert sim.grains.z[0] == pytest.approx(20.0 - 0.5 * g_eff * t * t, rel=1e-12)
    assert sim.grains.vz[0] == pytest.approx(-g_eff * t, rel=1e-10)


def test_a_grain_comes_to_rest_on_the_floor_at_its_static_overlap():
    sim = pysed.Simulation(one_grain(z=1.0), domain=BOX, contact={"normal_damping": 10.0})
    sim.run_until(20.0)
    # k_n delta = m g  ->  z = r - m g / k_n
    assert sim.grains.z[0] == pytest.approx(0.5 - 1.0 / 5000.0, abs=1e-9)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"time_step": 0.5}, r"time_step = 0.5 exceeds the stability bound"),
    ({"skin": -1.0}, r"skin = -1 is invalid"),
    ({"threads": 0}, r"threads = 0 is invalid"),
    ({"gravity": (0, -1)}, r"gravity = \(0, -1\) is invalid: must be 3 numbers"),
    ({"gravity": 5}, r"gravity = 5 is invalid: must be 3 numbers"),
    ({"time_step": math.nan}, r"time_step = nan is invalid: must be a finite number > 0"),
    ({"threads": 1.9}, r"threads = 1.9 has the wrong type: expected an integer"),
    ({"skin": "x"}, r"skin = 'x' has the wrong type"),
    ({"neighbour_rebuild": "some"}, r"neighbour_rebuild = 'some' is unknown; valid choices: 'all', 'moved'"),
    ({"density_ratio": 0.5}, r"density_ratio = 0.5 is invalid"),
    ({"domain": {"length": 3}}, r"domain: unknown option 'length'; valid options: bottom, height_z, length_x"),
    ({"domain": {**BOX, "top": "roof"}}, r"domain.top = 'roof' is unknown; valid choices: 'open', 'lid'"),
])
def test_bad_simulation_keywords(kwargs, fragment):
    kwargs.setdefault("domain", BOX)
    with pytest.raises(pysed.ParameterError, match=fragment):
        pysed.Simulation(one_grain(), **kwargs)


def test_only_the_moved_grains_are_searched_again_with_the_same_collisions():
    """A grain rolling over a row of resting ones: with neighbour_rebuild="moved" only it is searched
    again (the row is not); the collisions are those of whole rebuilds, to rounding."""
    n = 20
    x = [0.5 + 1.02 * k for k in range(n)] + [0.7]
    box = {"length_x": 1.02 * n, "width_y": 1.0, "height_z": 10.0, "bottom": "flat"}
    runs = {}
    for mode in ("moved", "all"):
        grains = pysed.Grains.from_arrays(x=x, y=[0.5] * (n + 1), z=[0.5] * n + [1.45], diameter=[1.0] * (n + 1),
                                          fixed=[1] * n + [0])
        sim = pysed.Simulation(grains, domain=box, neighbour_rebuild=mode)
        sim.grains.vx[-1] = 3.0
        sim.run_until(20.0)
        runs[mode] = sim
    moved, full = runs["moved"], runs["all"]
    assert moved.options.neighbour_rebuild == "moved" and full.options.neighbour_rebuild == "all"
    assert moved.neighbour_refreshes > 10 and moved.neighbour_builds == 1
    assert full.neighbour_refreshes == 0 and full.neighbour_builds > 10
    assert 0.1 < moved.grains.vx[-1] < 2.9  # slowed by its collisions with the row, still moving
    assert moved.grains.x[-1] == pytest.approx(full.grains.x[-1], abs=1e-9)
    assert moved.grains.vz[-1] == pytest.approx(full.grains.vz[-1], abs=1e-9)
    assert moved.pair_count == full.pair_count


def test_grains_must_be_a_bed_or_grains():
    with pytest.raises(pysed.ParameterError, match="expected a pysed.Scene, pysed.Bed or pysed.Grains"):
        pysed.Simulation([1, 2, 3], domain=BOX)


def test_nan_input_is_refused():
    g = one_grain()
    g.vz[0] = math.nan
    with pytest.raises(pysed.ParameterError, match="grain 0 vz = nan is invalid: must be a finite number"):
        pysed.Simulation(g, domain=BOX)
    with pytest.raises(pysed.ParameterError, match=r"grain diameter = nan is invalid"):
        pysed.Grains.from_arrays(x=[1.0], y=[1.0], z=[1.0], diameter=[math.nan])
    with pytest.raises(pysed.ParameterError, match=r"fixed\[0\] = 0.7 is invalid: must be 0 or 1"):
        pysed.Grains.from_arrays(x=[1.0], y=[1.0], z=[1.0], diameter=[1.0], fixed=[0.7])


def test_consistency_critical_properties_are_read_only():
    sim = pysed.Simulation(one_grain(), domain=BOX)
    for name in ("diameter", "mass", "inv_mass", "inv_inertia", "fixed"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(sim.grains, name)[0] = 2.0
    opts = sim.options  # a copy: changing it cannot bypass validation
    opts.threads = 0
    assert sim.options.threads == 1


@pytest.mark.parametrize("call, fragment", [
    (lambda s: s.step(1.5), r"n = 1.5 has the wrong type: expected an integer"),
    (lambda s: s.step("3"), r"n = '3' has the wrong type"),
    (lambda s: s.run_until(math.nan), r"t = nan is invalid"),
    (lambda s: s.add_body_force(z_min="top", acceleration_x=1.0), r"z_min = 'top' has the wrong type"),
])
def test_bad_call_arguments(call, fragment):
    sim = pysed.Simulation(one_grain(), domain=BOX)
    with pytest.raises(pysed.ParameterError, match=fragment):
        call(sim)


def test_same_seed_same_bytes_any_thread_count(small_bed):
    def run(threads):
        sim = pysed.Simulation(small_bed, threads=threads)
        sim.add_body_force(z_min=small_bed.surface_height - 1.5, acceleration_x=0.6)
        sim.step(500)
        return sim.grains.x.copy(), sim.grains.vx.copy(), sim.grains.wy.copy()

    a, b, c = run(1), run(1), run(2)
    for u, v, w in zip(a, b, c):
        assert u.tobytes() == v.tobytes() == w.tobytes()
