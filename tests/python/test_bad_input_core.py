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
    ({"sleep": {"pair_scan": "some"}}, r"simulation\.sleep\.pair_scan = 'some' is unknown; valid choices: 'all', 'awake'"),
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


OPTION_STRUCTS = ["ContactOptions", "DomainOptions", "GrainSizeOptions", "SleepOptions", "SimulationOptions",
                  "BedOptions", "DragOptions", "ClosureOptions", "FluidOptions", "Scene"]


def fields_of(obj):
    return [n for n in dir(obj) if not n.startswith("_") and not callable(getattr(obj, n))]


def wrong_value_for(current):
    """A value of another type than the field's: a string for a number, a flag or a struct, a float
    for an integer, 1 for a flag, a number for a string or a function."""
    if isinstance(current, bool):
        return 1, "true or false"
    if isinstance(current, int):
        return 2.5, "integer"
    if isinstance(current, float):
        return "0.1", "a number"
    if isinstance(current, str):
        return 3, "a string"
    if current is None or callable(current):  # a user function (none set)
        return 3, "a function"
    return "x", f"a {type(current).__name__}"


@pytest.mark.parametrize("struct", OPTION_STRUCTS)
def test_every_option_field_refuses_a_value_of_another_type_by_name(struct):
    """Setting a field of a core struct directly (``scene.fluid.shields = "0.1"``) is the same
    ParameterError as through a scene's dict: the struct, the field, the value, what it takes. Never
    pybind11's TypeError with its signature listing, and the field keeps its value."""
    obj = getattr(pysed._core, struct)()
    names = fields_of(obj)
    assert len(names) >= 4
    for name in names:
        before = getattr(obj, name)
        value, expected = wrong_value_for(before)
        with pytest.raises(pysed.ParameterError,
                           match=rf"^{struct}\.{name} = .* has the wrong type: expected .*{expected}") as err:
            setattr(obj, name, value)
        assert repr(value) in str(err.value)
        after = getattr(obj, name)
        assert after is before or after == before or (after != after and before != before), name


def test_option_fields_take_their_own_type_including_numpy_scalars_and_nest_in_place():
    import numpy as np
    scene = small()
    scene.fluid.shields = np.float64(0.25)
    scene.fluid.update_interval = np.int64(7)
    scene.simulation.rotation = np.False_
    scene.fluid.drag.c_inf = 0.7  # a nested struct is the scene's own, not a copy
    assert (scene.fluid.shields, scene.fluid.update_interval, scene.simulation.rotation) == (0.25, 7, False)
    assert scene.fluid.drag.c_inf == 0.7
    for value in (True, np.True_, np.array(True), np.array([0.25]), None, "0.25"):
        with pytest.raises(pysed.ParameterError, match=r"FluidOptions\.shields = .* expected a number"):
            scene.fluid.shields = value
    assert scene.fluid.shields == 0.25
    scene.fluid.shields = np.array(0.5)  # a 0-d array is one number, as numpy's scalars are
    scene.simulation.rotation = np.array(True)
    assert scene.fluid.shields == 0.5 and scene.simulation.rotation is True
    for value in (np.array([True]), np.array(1.0)):
        with pytest.raises(pysed.ParameterError, match=r"SimulationOptions\.rotation = .* expected true or false"):
            scene.simulation.rotation = value
    # a 1-element array is not an integer (numpy's own TypeError before)
    with pytest.raises(pysed.ParameterError, match=r"FluidOptions\.update_interval = array\(\[3\]\) has the wrong type"):
        scene.fluid.update_interval = np.array([3])
    # an integer field takes no other number, truncated: not a numpy float, a Fraction or a Decimal
    import decimal
    import fractions
    for value in (np.float32(2.5), np.float32(2.0), fractions.Fraction(5, 2), decimal.Decimal("2")):
        with pytest.raises(pysed.ParameterError, match=r"FluidOptions\.update_interval = .* expected a non-negative"):
            scene.fluid.update_interval = value
    assert scene.fluid.update_interval == 7
    # an integer out of the field's range says so
    with pytest.raises(pysed.ParameterError, match=r"BedOptions\.seed = -1 is invalid: must be in \[0, 18446744073709551615\]"):
        scene.bed.seed = -1
    with pytest.raises(pysed.ParameterError, match=r"SimulationOptions\.threads = 2147483648 is invalid: must be in \["):
        scene.simulation.threads = 2**31
    # a struct takes only its own class, None included (also through a helper's keywords)
    with pytest.raises(pysed.ParameterError, match=r"FluidOptions\.drag = None has the wrong type: expected a DragOptions"):
        scene.fluid.drag = None
    with pytest.raises(pysed.ParameterError, match=r"drag = None has the wrong type: expected a DragOptions"):
        pysed.fluid.from_si(pysed.UnitSystem(), shear_velocity=0.05, drag=None)


@pytest.mark.parametrize("call, fragment", [
    (lambda: pysed.UnitSystem(diameter_m="1"), r"UnitSystem\.diameter_m = '1' has the wrong type: expected a number"),
    (lambda: pysed.UnitSystem(gravity=None), r"UnitSystem\.gravity = None has the wrong type"),
    (lambda: pysed.UnitSystem(grain_density=True), r"UnitSystem\.grain_density = True has the wrong type"),
    (lambda: pysed.UnitSystem().shields_number("a"), r"shear_velocity = 'a' has the wrong type: expected a number"),
    (lambda: pysed.Grains.from_arrays(x=["a"], y=[0], z=[0], diameter=[1]),
     r"x = \['a'\] has the wrong type: expected a 1-D array of numbers"),
    (lambda: pysed.Grains.from_arrays(x=[0.0], y=[0], z=[0], diameter=[1], fixed=["yes"]),
     r"fixed = \['yes'\] has the wrong type"),
    (lambda: pysed.Grains.from_arrays(x=[[0.0]], y=[0], z=[0], diameter=[1]), r"x: expected a 1-D array"),
    # numpy would convert these to floats; a position or a diameter is never a string or a flag
    (lambda: pysed.Grains.from_arrays(x=["1.5"], y=[0], z=[0], diameter=[1]),
     r"x = \['1.5'\] has the wrong type: expected a 1-D array of numbers$"),
    (lambda: pysed.Grains.from_arrays(x=[0.0], y=[0], z=[0], diameter=[True]),
     r"diameter = \[True\] has the wrong type: expected a 1-D array of numbers$"),
    (lambda: pysed.Grains.from_arrays(x=[0.0], y=[0], z=[0], diameter=[1], fixed=["1"]),
     r"fixed = \['1'\] has the wrong type: expected a 1-D array of numbers or bools"),
])
def test_core_constructors_name_an_argument_of_the_wrong_type(call, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        call()


def test_core_constructors_still_take_numbers_and_numpy_scalars():
    import numpy as np
    units = pysed.UnitSystem(diameter_m=np.float32(2.5e-4), grain_density=2650, fluid_density=1.2)
    assert units.diameter_m == pytest.approx(2.5e-4) and units.grain_density == 2650.0
    # Shields number of u* = 0.3 m/s on 250 um sand in air: rho_f u*^2 / ((rho_p - rho_f) g d)
    assert units.shields_number(0.3) == pytest.approx(1.2 * 0.09 / (2648.8 * 9.81 * 2.5e-4), rel=1e-6)
    g = pysed.Grains.from_arrays(x=np.zeros(2), y=[0, 1], z=(0.5, 0.5), diameter=[1, 1], fixed=[True, False])
    assert len(g) == 2 and list(g.fixed) == [1, 0]
    g = pysed.Grains.from_arrays(x=np.zeros(2, np.float32), y=np.arange(2), z=[0.5, 0.5], diameter=[1, 1], fixed=[0, 1])
    assert list(g.fixed) == [0, 1] and list(g.y) == [0.0, 1.0]
