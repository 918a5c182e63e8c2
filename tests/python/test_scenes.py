"""The paper's scenes as presets (pysed.scenes) and a whole run built from a scene."""
import math

import numpy as np
import pytest

import pysed
from pysed import scenes


def test_names_sizes_and_the_paper_box():
    assert scenes.names() == ["paper-air", "paper-viscous", "paper-water"]
    assert scenes.sizes() == ["paper", "small"]
    s = scenes.paper_water(0.3, size="paper")
    assert (s.fluid.density_ratio, s.fluid.galileo_number, s.fluid.shields) == (2.0, 10.0, 0.3)
    assert s.bed.domain.length_x == 1000.0 and s.bed.domain.width_y == 1.0
    assert 13000 < s.bed.grain_count() < 17000  # the paper's ~15000 grains
    air = scenes.paper_air(0.01)
    assert air.fluid.density_ratio == 2000.0 and air.fluid.column == "steady" and air.launch_speed > 0
    assert scenes.paper_viscous(0.5).fluid.galileo_number == 0.1


def test_fields_are_changed_through_nested_dicts():
    s = scenes.paper_water(0.2, bed={"thickness": 3.0, "seed": 7}, domain={"length_x": 25.0},
                           fluid={"dz": 0.2, "closure": {"gamma": 0.5}}, contact={"friction": 0.4},
                           simulation={"threads": 2})
    assert (s.bed.thickness, s.bed.seed, s.bed.domain.length_x) == (3.0, 7, 25.0)
    assert s.fluid.dz == 0.2 and s.bed.contact.friction == 0.4 and s.simulation.threads == 2


@pytest.mark.parametrize("call, fragment", [
    (lambda: scenes.paper_water(0.0), "shields = 0"),
    (lambda: scenes.paper_water(-0.1), "shields = -0.1"),
    (lambda: scenes.paper_water(0.3, size="huge"), "size = 'huge'"),
    (lambda: scenes.preset("paper-mud", shields=0.3), "'paper-water'"),
    (lambda: scenes.paper_water(0.3, bed={"thicknes": 3}), "unknown option 'thicknes'"),
    (lambda: scenes.paper_water(0.3, fluid={"height": 1e5}), "exceeds the box height"),
    (lambda: scenes.paper_water(0.3, fluid={"closure": {"closure": "smagorinsky"}}), "'van-driest'"),
    (lambda: scenes.paper_water(0.3, launch_speed=-1.0), "launch_speed = -1"),
    (lambda: scenes.paper_air(0.01, launch_fraction=0.0), "launch_fraction = 0"),
    (lambda: scenes.paper_air(0.01, launch_fraction=1.5), "launch_fraction = 1.5"),
    (lambda: scenes.paper_air(0.01, fluid={"averaging_time": -2.0}), "fluid.averaging_time = -2"),
    (lambda: scenes.from_spec({"preset": "paper-water", "shields": 0.3, "fluids": {}}), "unknown key.*fluids"),
    (lambda: scenes.from_spec({"shields": 0.3}), "preset is required"),
    (lambda: scenes.from_spec({"preset": "paper-water", "shields": 0.3, "bed": 3}), "bed must be a table"),
    # fields the scene sets itself when the run is built: refused rather than silently replaced
    (lambda: scenes.paper_water(0.3, simulation={"contact": {"normal_stiffness": 1e5}}),
     r"simulation.contact is not used by a scene \(the scene's contact law is bed.contact: give contact="),
    (lambda: pysed.Scene(shields=0.3, simulation={"domain": {"length_x": 10}}), r"bed.domain \(domain=\{"),
    (lambda: scenes.from_spec({"preset": "paper-air", "shields": 0.01, "simulation": {"contact": {}}}),
     "simulation.contact is not used"),
])
def test_bad_scene_input_names_the_parameter(call, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        call()


def test_air_seed_fraction_and_averaging_time_reach_the_core():
    scene = scenes.paper_air(0.02, launch_fraction=0.25, fluid={"averaging_time": 5.0},
                             domain={"length_x": 40.0}, bed={"thickness": 2.0})
    assert scene.launch_fraction == 0.25 and scene.fluid.averaging_time == 5.0
    assert scenes.paper_air(0.02).launch_fraction == 1.0 / 16.0
    sim = pysed.Simulation(scene)
    launched = int(((sim.grains.vx == scene.launch_speed) & (sim.grains.vz == 0.5 * scene.launch_speed)).sum())
    full = pysed.Simulation(scenes.paper_air(0.02, launch_fraction=1.0, domain={"length_x": 40.0},
                                             bed={"thickness": 2.0}))
    top = int((full.grains.vx == scene.launch_speed).sum())
    assert launched == (top + 3) // 4  # every 4th grain of the top layer
    assert sim.fluid.options.averaging_time == 5.0


def test_an_open_channel_scene_is_a_flume_as_run():
    scene = scenes.open_channel(slope=0.01, water_depth=40.0, density_ratio=2.65, galileo_number=100.0,
                                domain={"length_x": 20.0}, bed={"thickness": 3.0})
    assert scene.fluid.top == "free-surface" and scene.fluid.slope == 0.01 and scene.fluid.water_depth == 40.0
    assert scene.fluid.shields == pytest.approx(0.01 * 40.0 / 1.65)
    assert scene.bed.domain.height_z >= 3.0 + 40.0
    sim = pysed.Simulation(scene)
    assert sim.options.gravity_x == 0.01 and sim.fluid.options.height == pytest.approx(sim.bed.surface_height + 40.0)
    sim.run_until(2.0)
    tau = np.asarray(sim.fluid.fluid_stress)
    assert tau[-1] == 0.0  # no stress at the water surface
    # above the bed the stress is the weight of the water above it, rho_f g S (H - z)
    z = np.asarray(sim.fluid.z)
    above = z > sim.bed.surface_height + 5.0
    rho_f = 6.0 / (np.pi * 2.65)
    np.testing.assert_allclose(tau[above], rho_f * 0.01 * (z[-1] - z[above]), rtol=1e-9, atol=1e-14)
    with pytest.raises(pysed.ParameterError, match="slope"):
        scenes.open_channel(slope=0.0, water_depth=10.0)
    with pytest.raises(pysed.ParameterError, match="fluid.slope = 0.9"):
        scenes.open_channel(slope=0.9, water_depth=10.0)


def test_a_scene_file_or_sweep_point_can_be_an_open_channel():
    scene = scenes.from_spec({"preset": "open-channel", "slope": 0.02, "water_depth": 12.0, "size": "small",
                              "fluid": {"density_ratio": 2.68, "galileo_number": 1522.0, "dz": 0.2},
                              "bed": {"thickness": 3.0}})
    assert scene.fluid.top == "free-surface" and scene.fluid.galileo_number == 1522.0 and scene.fluid.dz == 0.2
    assert scene.fluid.shields == pytest.approx(0.02 * 12.0 / 1.68) and scene.bed.thickness == 3.0
    with pytest.raises(pysed.ParameterError, match="shields: not a field of the open-channel scene"):
        scenes.from_spec({"preset": "open-channel", "slope": 0.02, "water_depth": 12.0, "shields": 0.1})
    with pytest.raises(pysed.ParameterError, match="water_depth missing"):
        scenes.from_spec({"preset": "open-channel", "slope": 0.02})
    with pytest.raises(pysed.ParameterError, match="unknown key.*slope"):
        scenes.from_spec({"preset": "paper-water", "shields": 0.3, "slope": 0.02})  # only the open channel has one


def test_a_simulation_built_from_a_scene_is_driven_by_its_fluid():
    scene = scenes.paper_water(0.5, bed={"thickness": 3.0}, domain={"length_x": 20.0})
    sim = pysed.Simulation(scene, threads=2)
    assert sim.options.density_ratio == 2.0 and sim.options.threads == 2
    fluid = sim.fluid
    # the column starts steady over the bed: rho_f u*^2 at the top, u increasing upward above it
    rho_ustar2 = scene.fluid.rho_f() * scene.fluid.ustar() ** 2
    assert fluid.fluid_stress[-1] == pytest.approx(rho_ustar2, rel=1e-12)
    above = np.asarray(fluid.z) > sim.bed.surface_height
    assert np.all(np.diff(np.asarray(fluid.u)[above]) > 0)
    sim.run_until(3.0)
    g = sim.grains
    top = (np.asarray(g.fixed) == 0) & (np.asarray(g.z) > sim.bed.surface_height - 1.0)
    assert top.sum() > 5
    assert g.vx[top].mean() > 0.2  # the top layer moves downstream
    assert math.isclose(sim.time, 3.0, abs_tol=sim.time_step)


def test_scene_from_keywords():
    s = pysed.Scene(preset="paper-viscous", shields=0.4, bed={"thickness": 3.0})
    assert isinstance(s, pysed._core.Scene)
    assert s.fluid.galileo_number == 0.1 and s.bed.thickness == 3.0 and s.preset == "paper-viscous"
    custom = pysed.Scene(shields=0.2, fluid={"density_ratio": 2.65, "galileo_number": 20.0, "height": 50.0},
                         bed={"thickness": 3.0}, domain={"length_x": 20.0, "height_z": 50.0})
    assert custom.preset == "" and custom.fluid.density_ratio == 2.65 and custom.fluid.column == "steady"
    with pytest.raises(pysed.ParameterError, match="shields: required"):
        pysed.Scene(preset="paper-water")
    with pytest.raises(pysed.ParameterError, match="fluid.density_ratio = 0.5"):
        pysed.Scene(shields=0.2, fluid={"density_ratio": 0.5})


def test_numerical_settings_paper_accurate_and_fast(tmp_path):
    assert scenes.settings_names() == ["paper", "accurate", "fast"]
    paper = scenes.paper_water(0.3, size="paper")
    accurate = scenes.paper_water(0.3, size="paper", settings="accurate")
    assert paper.settings == "paper" and accurate.settings == "accurate"
    k0 = paper.bed.contact.normal_stiffness
    assert accurate.bed.contact.normal_stiffness == scenes.ACCURATE_STIFFNESS_FACTOR * k0 == 4 * k0
    assert accurate.simulation.time_step_fraction == scenes.ACCURATE_TIME_STEP_FRACTION == 0.025
    assert accurate.fluid.update_interval == scenes.ACCURATE_UPDATE_INTERVAL == 10
    # every pair keeps the paper's restitution; the contact time halves with 4 times the stiffness
    c, a = paper.bed.contact, accurate.bed.contact
    for d_j in (0.8, 1.0):
        e_paper = pysed.contact.simulated_collision(1.0, d_j=d_j, normal_stiffness=c.normal_stiffness,
                                                     normal_damping=c.normal_damping)
        e_accurate = pysed.contact.simulated_collision(1.0, d_j=d_j, normal_stiffness=a.normal_stiffness,
                                                        normal_damping=a.normal_damping)
        assert e_accurate.restitution == pytest.approx(e_paper.restitution, rel=3e-3)
        assert e_accurate.contact_time == pytest.approx(0.5 * e_paper.contact_time, rel=3e-3)
    fast = scenes.paper_water(0.3, size="paper", settings="fast")
    assert fast.fluid.update_interval == scenes.FAST_UPDATE_INTERVAL
    assert fast.bed.contact.normal_stiffness == pytest.approx(scenes.FAST_STIFFNESS_FACTOR * k0)
    assert fast.simulation.time_step_fraction == scenes.FAST_TIME_STEP_FRACTION == 0.1
    e_fast = pysed.contact.simulated_collision(1.0, normal_stiffness=fast.bed.contact.normal_stiffness,
                                               normal_damping=fast.bed.contact.normal_damping)
    e_paper = pysed.contact.simulated_collision(1.0, normal_stiffness=k0, normal_damping=c.normal_damping)
    assert e_fast.restitution == pytest.approx(e_paper.restitution, rel=3e-3)  # the paper's restitution kept
    assert fast.bed.domain.length_x == scenes.FAST_PAPER_LENGTH_X == 500.0  # at the paper's size only
    assert fast.bed.thickness == scenes.FAST_PAPER_BED_THICKNESS == 6.0
    assert fast.simulation.sleep.enabled == scenes.FAST_SLEEP is True  # at every size
    assert scenes.paper_water(0.3, settings="fast").simulation.sleep.enabled
    assert not scenes.paper_water(0.3, size="paper").simulation.sleep.enabled
    assert scenes.paper_water(0.3, settings="fast").bed.domain.length_x == scenes.paper_water(0.3).bed.domain.length_x
    assert scenes.paper_water(0.3, settings="fast").bed.thickness == scenes.paper_water(0.3).bed.thickness
    # fields given are changed after the settings; scene files, keywords and the command line take them
    mixed = scenes.paper_water(0.3, settings="accurate", fluid={"update_interval": 50})
    assert mixed.fluid.update_interval == 50 and mixed.bed.contact.normal_stiffness == 4 * k0
    spec = scenes.from_spec({"preset": "paper-water", "shields": 0.3, "settings": "accurate"})
    assert spec.settings == "accurate" and spec.simulation.time_step_fraction == 0.025
    assert pysed.Scene(preset="paper-water", shields=0.3, settings="fast").fluid.update_interval == 1000
    from pysed.cli import main, scene_from_arguments
    import argparse
    args = argparse.Namespace(scene=None, preset="paper-water", shields=0.3, size="small", settings="accurate", set=None)
    assert scene_from_arguments(args).fluid.update_interval == 10
    # the run file records them, and a result written before the label existed is the same scene
    scene = scenes.paper_water(0.4, settings="fast", domain={"length_x": 10.0}, bed={"thickness": 2.0})
    out = str(tmp_path / "fast.h5")
    pysed.Simulation(scene).run(0.2, output=out, sample_interval=0.1)
    assert pysed.open(out).summary()["settings"] == "fast"
    assert pysed.open(out).scene.settings == "fast"
    from pysed.runfile import scene_to_json
    from pysed.sweeps import same_scene
    import json
    written = json.loads(scene_to_json(paper))
    del written["settings"]
    assert same_scene(json.dumps(written), scene_to_json(paper))
    assert not same_scene(scene_to_json(paper), scene_to_json(scenes.paper_water(0.3, size="paper", settings="fast")))
    assert main(["scenes"]) == 0


@pytest.mark.parametrize("call, fragment", [
    (lambda: scenes.paper_water(0.3, settings="quick"), r"settings = 'quick'.*'paper', 'accurate', 'fast'"),
    (lambda: scenes.paper_water(0.3, settings=3), "settings = 3 is invalid"),
    (lambda: scenes.paper_air(0.01, settings="fast"), "settings = 'fast' is not measured for paper-air"),
    (lambda: scenes.paper_viscous(0.5, settings="fast"), "not measured for paper-viscous.*'accurate'"),
    (lambda: scenes.from_spec({"preset": "open-channel", "slope": 0.02, "water_depth": 12.0, "settings": "fast"}),
     "settings: not a field of the open-channel scene"),
])
def test_bad_settings_are_refused_with_the_choices(call, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        call()


def test_phase_times_split_the_fluid_into_forces_and_solve():
    import time
    sim = pysed.Simulation(scenes.paper_water(0.4, bed={"thickness": 3.0}, domain={"length_x": 10.0}))
    sim.run_until(0.5)
    sim.reset_phase_times()
    t0 = time.perf_counter()
    sim.run_until(2.0)
    wall = time.perf_counter() - t0
    p = sim.phase_times()
    assert p["fluid_solve"] > 0 and p["fluid_forces"] > 0
    assert p["fluid_solve"] + p["fluid_forces"] == pytest.approx(p["external"])
    assert p["neighbours"] + p["contacts"] + p["integration"] + p["external"] <= wall
    sim.reset_phase_times()
    assert sim.phase_times()["fluid_solve"] == 0.0
