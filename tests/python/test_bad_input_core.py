"""Bad input refused by the core (libsed) with a ParameterError naming the parameter, before anything
expensive runs: never a NaN, a hang, a MemoryError or a message about something else."""
import math

import pytest

import pysed


def small(**fields):
    bed = {"thickness": 2.0, **fields.pop("bed", {})}
    return pysed.scenes.preset("paper-water", shields=0.3, size="small", bed=bed, **fields)


@pytest.mark.parametrize("simulation, fragment", [
    ({"skin": math.nan}, r"simulation\.skin = nan is invalid: must be a finite number in \(0, 2\]"),
    ({"skin": -1.0}, r"simulation\.skin = -1 is invalid"),
    ({"time_step_fraction": math.nan}, r"simulation\.time_step_fraction = nan is invalid"),
    ({"time_step_fraction": -0.05}, r"simulation\.time_step_fraction = -0.05 is invalid"),
    ({"threads": 0}, r"threads = 0 is invalid"),
    ({"neighbour_rebuild": "some"}, r"simulation\.neighbour_rebuild = 'some' is unknown"),
    ({"max_overlap_fraction": math.nan}, r"simulation\.max_overlap_fraction = nan is invalid"),
    ({"max_overlap_fraction": 0.0}, r"simulation\.max_overlap_fraction = 0 is invalid: must be in \(0, 1\]"),
    ({"max_overlap_fraction": -1.0}, r"simulation\.max_overlap_fraction = -1 is invalid"),
    ({"sleep": {"speed": -1.0}}, r"simulation\.sleep\.speed = -1 is invalid"),
    ({"sleep": {"duration": math.nan}}, r"simulation\.sleep\.duration = nan is invalid"),
    ({"gravity_x": 1e300}, r"simulation\.gravity_x = 1e\+300 is invalid: must be in \[-10, 10\]"),
])
def test_a_scene_refuses_bad_simulation_options_when_it_is_made(simulation, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        small(simulation=simulation)


def test_build_run_names_max_overlap_fraction_not_the_contact_stiffness():
    scene = small()
    o = scene.simulation
    o.max_overlap_fraction = math.nan
    scene.simulation = o
    with pytest.raises(pysed.ParameterError) as err:
        pysed.Simulation(scene)
    assert "simulation.max_overlap_fraction = nan" in str(err.value)
    assert "normal_stiffness" not in str(err.value)


def test_a_lognormal_with_negligible_mass_between_its_bounds_is_refused():
    grain_size = {"distribution": "lognormal", "lognormal_sigma": 0.01, "lognormal_min": 2.0, "lognormal_max": 3.0}
    with pytest.raises(pysed.ParameterError, match=r"grain_size\.lognormal_min = 2, grain_size\.lognormal_max = 3 "
                                                   r"\(d\) with grain_size\.lognormal_sigma = 0\.01 keep a probability "
                                                   r"of only 0 .*at least 0.001"):
        small(bed={"grain_size": grain_size})


@pytest.mark.parametrize("t", [1e19, 1e300])
def test_run_until_refuses_a_time_too_many_steps_ahead(t):
    grains = pysed.Grains.from_arrays([0.5], [0.5], [5.0], [1.0])
    sim = pysed.Simulation(grains, domain={"length_x": 10.0, "width_y": 1.0, "height_z": 10.0})
    with pytest.raises(pysed.ParameterError, match=r"t = 1e\+\d+ is too far ahead: .* at most 1e\+15 steps"):
        sim.run_until(t)
    assert sim.time == 0.0


@pytest.mark.parametrize("domain, fragment", [
    ({"length_x": 1e12}, r"domain\.length_x = 1e\+12 x domain\.width_y = 1 d with bed\.thickness = 2 d asks for "
                         r"about 3\.61e\+12 grains .*at most 1e\+08"),
    ({"width_y": 1e300}, r"domain\.width_y = 1e\+300 d .*at most 1e\+08"),
])
def test_a_box_too_large_to_build_is_refused(domain, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        small(domain=domain)


@pytest.mark.parametrize("dz", [1e-9, 1e-300])
def test_a_fluid_grid_of_too_many_cells_is_refused(dz):
    with pytest.raises(pysed.ParameterError, match=r"fluid\.height = 60 d over fluid\.dz = 1e-\d+ d makes .* fluid "
                                                   r"cells: at most 1e\+07") as err:
        small(fluid={"dz": dz})
    assert "column.cells" not in str(err.value)


def test_a_huge_galileo_number_or_gravity_is_refused():
    with pytest.raises(pysed.ParameterError, match=r"fluid\.galileo_number = 1e\+300 is invalid: must be in \(0, 100000\]"):
        small(fluid={"galileo_number": 1e300})
    grains = pysed.Grains.from_arrays([0.5], [0.5], [5.0], [1.0])
    with pytest.raises(pysed.ParameterError, match=r"gravity = \(1e\+300, 0, -1\) is invalid: .*\[-10, 10\]"):
        pysed.Simulation(grains, domain={"length_x": 10.0, "width_y": 1.0, "height_z": 10.0}, gravity=(1e300, 0, -1))
    # the core's own check, as a scene names it
    with pytest.raises(pysed.ParameterError, match=r"simulation.gravity_x = 1e\+300 is invalid: must be in \[-10, 10\]"):
        small(simulation={"gravity_x": 1e300})


@pytest.mark.parametrize("volume_fraction, surface_height, bottom_height, fragment", [
    (0.6, math.nan, 1.0, r"surface_height = nan is invalid: must be a finite number"),
    (0.6, math.inf, 1.0, r"surface_height = inf is invalid"),
    (0.6, 3.0, math.nan, r"bottom_height = nan is invalid"),
    (-3.0, 3.0, 1.0, r"volume_fraction = -3 is invalid: must be in \(0, 1\)"),
    (0.0, 3.0, 1.0, r"volume_fraction = 0 is invalid"),
    (1.5, 3.0, 1.0, r"volume_fraction = 1.5 is invalid"),
    (math.nan, 3.0, 1.0, r"volume_fraction = nan is invalid"),
])
def test_a_bed_from_saved_values_needs_finite_heights_and_a_volume_fraction_in_0_1(
        volume_fraction, surface_height, bottom_height, fragment):
    grains = pysed.Grains.from_arrays([0.5, 1.5], [0.5, 0.5], [0.5, 0.5], [1.0, 1.0], [1, 1]).state()
    domain = pysed.scenes.preset("paper-water", shields=0.3).bed.domain
    ok = pysed.Bed.from_state(domain, grains, 0.6, 3.0, 1.0)
    assert ok.volume_fraction == 0.6 and ok.surface_height == 3.0
    with pytest.raises(pysed.ParameterError, match=fragment):
        pysed.Bed.from_state(domain, grains, volume_fraction, surface_height, bottom_height)
