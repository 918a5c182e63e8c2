"""Bad input gets a clear error naming the parameter, its value and what is allowed, before anything
runs; never a NaN result, a silent default or a hang (the Python layer: run arguments, scenes,
option fields, sweeps, statistics)."""
import math

import pytest

import pysed
from pysed import contact, measure, scenes, statistics, sweeps
from pysed.simulation import check_run_arguments


def small(**fields):
    fields.setdefault("bed", {"thickness": 2.0})
    return scenes.preset("paper-water", shields=0.3, size="small", **fields)


@pytest.mark.parametrize("until, message", [
    (math.nan, "until = nan is invalid: must be a finite time after the current t = 0"),
    (math.inf, "until = inf is invalid"),
    (-1.0, "until = -1.0 is invalid"),
    (0.0, "until = 0.0 is invalid"),
    ("forever", "until = 'forever' is invalid: a time"),
])
def test_a_run_refuses_an_end_that_is_not_ahead(until, message):
    sim = pysed.Simulation(small())
    with pytest.raises(pysed.ParameterError, match=message):
        sim.run(until)
    assert sim.steps == 0


def test_a_run_refuses_a_time_before_the_current_one():
    sim = pysed.Simulation(small())
    sim.run(0.5, sample_interval=0.25)
    with pytest.raises(pysed.ParameterError, match=r"until = 0.2 is invalid: .* after the current t = 0.5"):
        sim.run(0.2)


@pytest.mark.parametrize("kwargs, message", [
    ({"rtol": math.inf}, r"rtol = inf is invalid: must be in \(0, 1\)"),
    ({"rtol": 0.0}, r"rtol = 0.0 is invalid"),
    ({"min_time": math.inf}, "min_time = inf is invalid: must be a finite time > 0"),
    ({"max_time": math.nan}, "max_time = nan is invalid"),
    ({"sample_interval": math.inf}, "sample_interval = inf is invalid"),
    ({"checkpoint_interval": -1.0}, "checkpoint_interval = -1.0 is invalid"),
    ({"snapshot_interval": math.inf}, "snapshot_interval = inf is invalid"),
    ({"min_time": 5.0, "max_time": 1.0}, "min_time = 5.0 exceeds max_time = 1.0"),
    ({"quantity": "flux"}, "quantity = 'flux' is unknown; valid: 'n', 'q_sat', 'ubar'"),
    ({"stop": 3}, "stop = 3 is invalid: must be a function"),
    ({"rtol": True}, "rtol = True has the wrong type"),
])
def test_the_run_arguments_are_checked_with_their_ranges(kwargs, message):
    with pytest.raises(pysed.ParameterError, match=message):
        check_run_arguments("converged", **kwargs)


def test_the_cli_checks_its_run_arguments_before_it_prepares_the_bed(tmp_path, capsys):
    from pysed.cli import main
    for until, message in (("abc", "--until 'abc' is invalid"), ("nan", "until = nan is invalid")):
        assert main(["run", "--preset", "paper-water", "--shields", "0.3", "--until", until,
                     "-o", str(tmp_path / "x.h5")]) == 2
        assert message in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists()


def test_a_scene_s_own_settings_are_not_silently_replaced():
    scene = small()
    for kwargs, message in (({"skin": -5.0}, "skin = -5.0 is not used with a scene"),
                            ({"time_step": math.nan}, "time_step = nan is not used with a scene"),
                            ({"gravity": "x"}, "gravity = 'x' is not used with a scene"),
                            ({"domain": {"length_x": math.nan}}, r"domain = .* give it when the scene is made \(domain="),
                            ({"sleep": {"speed": 1e-3}}, r"sleep = .*simulation=\{'sleep'"),
                            ({"density_ratio": 3.0}, r"density_ratio = 3.0 .*fluid=\{'density_ratio'")):
        with pytest.raises(pysed.ParameterError, match=message):
            pysed.Simulation(scene, **kwargs)
    with pytest.raises(pysed.ParameterError, match="simulation.density_ratio = 3.0 is not used by a scene with a fluid"):
        small(simulation={"density_ratio": 3.0})
    with pytest.raises(pysed.ParameterError, match="simulation.gravity_x is not used by an open channel"):
        scenes.open_channel(slope=0.01, water_depth=10.0, simulation={"gravity_x": 0.5})
    # without a fluid the simulation's density ratio is the buoyancy: kept
    dry = pysed.Scene(preset="paper-water", shields=0.3, with_fluid=False, simulation={"density_ratio": 2.0})
    assert dry.simulation.density_ratio == 2.0


@pytest.mark.parametrize("fields, message", [
    ({"fluid": {"archimedes_shear": math.nan}}, "scene.fluid.archimedes_shear = nan has the wrong type: expected true or false"),
    ({"simulation": {"rotation": 2}}, "scene.simulation.rotation = 2 has the wrong type: expected true or false"),
    ({"simulation": {"sleep": {"enabled": "yes"}}}, "sleep.enabled = 'yes' has the wrong type"),
    ({"bed": {"thickness": True}}, "scene.bed.thickness = True has the wrong type: expected a number"),
    ({"bed": {"grains": True}}, "scene.bed.grains = True has the wrong type: expected a non-negative integer"),
    ({"contact": {"normal_stiffness": True}}, "normal_stiffness = True has the wrong type: expected a number"),
    ({"domain": "x"}, "domain = 'x' is invalid: expected a dict"),
    ({"bed": [1, 2]}, r"bed = \[1, 2\] is invalid: expected a dict"),
])
def test_option_fields_take_only_their_own_type(fields, message):
    fields.setdefault("bed", {"thickness": 2.0})
    with pytest.raises(pysed.ParameterError, match=message):
        scenes.preset("paper-water", shields=0.3, size="small", **fields)


def test_scene_builders_name_what_the_user_gave():
    with pytest.raises(pysed.ParameterError, match="with_fluid = 'no' is invalid"):
        pysed.Scene(preset="paper-water", shields=0.3, with_fluid="no")
    with pytest.raises(pysed.ParameterError, match="scene = 'x' is invalid: expected a table"):
        scenes.from_spec("x")
    for kwargs, message in (({"slope": math.inf}, r"slope = inf is invalid: must be in \(0, 1\)"),
                            ({"water_depth": math.inf}, "water_depth = inf is invalid"),
                            ({"density_ratio": math.inf}, "density_ratio = inf is invalid"),
                            ({"fluid": {"shields": 5.0}}, "fluid.shields is set by the channel"),
                            ({"fluid": {"density_ratio": 2.7}}, "fluid.density_ratio is set by the channel")):
        args = {"slope": 0.01, "water_depth": 10.0, **kwargs}
        with pytest.raises(pysed.ParameterError, match=message):
            scenes.open_channel(**args)


def test_statistics_refuse_what_they_cannot_average():
    with pytest.raises(pysed.ParameterError, match=r"1 of 30 samples are not finite \(the first at index 29"):
        statistics.mean_and_error([1.0] * 29 + [math.nan])
    with pytest.raises(pysed.ParameterError, match=r"start = 100 is invalid: .* index in \[0, 39\]"):
        statistics.mean_and_error([1.0] * 40, start=100)
    with pytest.raises(pysed.ParameterError, match="start = -5 is invalid"):
        statistics.mean_and_error([1.0] * 40, start=-5)
    with pytest.raises(pysed.ParameterError, match="tau = -1 is invalid"):
        statistics.drift_score([1.0, 2.0] * 20, tau=-1)
    with pytest.raises(pysed.ParameterError, match="c = nan is invalid"):
        statistics.autocorrelation_time([1.0, 2.0] * 20, c=math.nan)
    with pytest.raises(pysed.ParameterError, match="span = nan is invalid"):
        measure.ceased_since([0.0, 1.0], [0.0, 0.0], span=math.nan)
    with pytest.raises(pysed.ParameterError, match=r"phi_b = nan is invalid: the bed's volume fraction, in \(0, 1\]"):
        measure.surface_height([0.6, 0.0], [0.5, 1.5], math.nan)
    assert math.isnan(statistics.mean_and_error([]).mean)  # empty: no estimate, said by nan


def test_sweep_specifications_are_checked_before_any_worker_starts(tmp_path):
    base = {"scene": {"preset": "paper-water", "size": "small"}, "grid": {"shields": [0.3]}}
    for change, message in (({"run": {"until": math.nan}}, "until = nan is invalid"),
                            ({"run": {"threads": "x"}}, "run.threads = 'x' has the wrong type"),
                            ({"run": {"threads": 0}}, r"run.threads = 0 is invalid: must be in \[1, 256\]"),
                            ({"scene": "x"}, "scene = 'x' is invalid: expected a table"),
                            ({"points": "x"}, "points = 'x' is invalid: expected a list")):
        with pytest.raises(pysed.ParameterError, match=message):
            sweeps._check_spec({**base, **change})
    with pytest.raises(pysed.ParameterError, match="point shield-0.3: scene: unknown key.s. shield"):
        sweeps._SweepJob({**base, "grid": {"shield": [0.3]}}, output=str(tmp_path / "a"), progress=False)
    with pytest.raises(pysed.ParameterError, match="point shields-nan: .*shields"):
        sweeps._SweepJob({**base, "grid": {"shields": [math.nan]}}, output=str(tmp_path / "b"), progress=False)
    with pytest.raises(pysed.ParameterError, match=r"workers = 0 is invalid: must be in \[1, 4096\]"):
        sweeps._Connection(None, 0)


def test_helpers_refuse_flags_and_functions_of_the_wrong_kind():
    with pytest.raises(pysed.ParameterError, match="fixed_partner = 'no' is invalid: True or False"):
        contact.contact_time(fixed_partner="no")
    with pytest.raises(pysed.ParameterError, match=r"steps_per_contact = 100000000 is invalid: must be in \[100, 10000000\]"):
        contact.binary_collision(lambda d, r, re: 1e4 * d, 1.0, steps_per_contact=10 ** 8)
    with pytest.raises(pysed.ParameterError, match="normal_force = 3 is invalid"):
        contact.binary_collision(3, 1.0)


def test_saving_something_that_is_not_a_bed_is_refused(tmp_path):
    with pytest.raises(pysed.ParameterError, match="bed = None is invalid: a pysed.Bed"):
        pysed.save_bed(tmp_path / "bed.h5", None)
    assert not (tmp_path / "bed.h5").exists()


def test_grains_given_directly_refuse_a_sleep_setting_that_is_not_a_table():
    bed = pysed.prepare_bed(domain={"length_x": 8.0}, thickness=2.0)
    with pytest.raises(pysed.ParameterError, match=r"sleep = \[1, 2\] is invalid: a dict of sleep options"):
        pysed.Simulation(bed, sleep=[1, 2])


def test_grains_given_directly_name_their_gravity():
    bed = pysed.prepare_bed(domain={"length_x": 8.0}, thickness=2.0)
    for gravity in ((1e300, 0.0, -1.0), (0.0, 0.0, math.nan)):
        with pytest.raises(pysed.ParameterError, match=r"gravity = \(.*\) is invalid: each component"):
            pysed.Simulation(bed, gravity=gravity)
