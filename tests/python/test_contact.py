"""The contact-law registry from Python, and a binary collision against the analytic solution."""
import math

import numpy as np
import pytest

import pysed


def test_registry_names():
    assert set(pysed.contact.names()) == {"linear", "hertz-mindlin"}


def test_unknown_law_lists_the_valid_names():
    with pytest.raises(pysed.ParameterError, match=r"contact.law = 'hooke'.*'hertz-mindlin', 'linear'"):
        pysed.contact.options(law="hooke")


def test_unknown_option_lists_the_valid_options():
    with pytest.raises(pysed.ParameterError, match=r"unknown option 'stiffness'.*normal_stiffness"):
        pysed.contact.options(stiffness=1.0)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"normal_stiffness": -1.0}, r"contact.normal_stiffness = -1 is invalid: must be > 0"),
    ({"friction": -0.5}, r"contact.friction = -0.5 is invalid: must be >= 0"),
    ({"restitution": 1.2}, r"contact.restitution = 1.2 is invalid: must be in \(0, 1\]"),
    ({"normal_stiffness": math.nan}, r"contact.normal_stiffness = nan is invalid: must be a finite number"),
    ({"friction": "a lot"}, r"contact.friction = 'a lot' has the wrong type: expected a number"),
])
def test_bad_contact_values(kwargs, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        pysed.contact.options(**kwargs)


def test_restitution_none_means_the_damping_coefficient():
    assert pysed.contact.contact_time(restitution=None) == pysed.contact.contact_time()


@pytest.mark.parametrize("d_min", [math.nan, -1.0, 0.0])
def test_stable_time_step_checks_the_diameter(d_min):
    with pytest.raises(pysed.ParameterError, match="d_min"):
        pysed.contact.stable_time_step(d_min=d_min)


def test_contact_time_is_the_analytic_one():
    k, gamma, m_eff = 5000.0, 4.7, 0.5
    w0, eta = math.sqrt(k / m_eff), gamma / (2 * m_eff)
    assert pysed.contact.contact_time() == pytest.approx(math.pi / math.sqrt(w0 ** 2 - eta ** 2), rel=1e-12)


def test_binary_collision_restitution_from_python():
    g = pysed.Grains.from_arrays(x=[9.49, 10.5], y=[5.0, 5.0], z=[5.0, 5.0], diameter=[1.0, 1.0])
    sim = pysed.Simulation(g, domain={"length_x": 20.0, "width_y": 10.0, "height_z": 10.0, "bottom": "flat"},
                           gravity=(0.0, 0.0, 0.0), time_step_fraction=1 / 500)
    sim.grains.vx[:] = [0.5, -0.5]
    sim.run_until(0.2)
    e = (sim.grains.vx[1] - sim.grains.vx[0]) / 1.0
    w0, eta = math.sqrt(5000.0 / 0.5), 4.7
    expected = math.exp(-eta * math.pi / math.sqrt(w0 ** 2 - eta ** 2))
    assert e == pytest.approx(expected, rel=1e-3)
    assert expected == pytest.approx(0.8626, abs=1e-3)


def test_drag_registry_and_stokes_settling():
    assert set(pysed.drag.names()) == {"ferguson-church", "stokes", "schiller-naumann", "dallavalle", "user"}
    # Stokes: w_s = (s - 1) g d^2 / (18 nu s) in SI; in reduced units w_s = R sqrt(s - 1) / 18.
    s, R = 2.65, 0.2
    assert pysed.drag.terminal_velocity("stokes", density_ratio=s, galileo_number=R) == pytest.approx(
        R * math.sqrt(s - 1) / 18, rel=1e-9)
    with pytest.raises(pysed.ParameterError, match=r"drag.law = 'newton' is unknown; valid choices: 'dallavalle'"):
        pysed.drag.terminal_velocity("newton", density_ratio=s, galileo_number=R)


def test_settling_with_the_drag_options_constants():
    """The paper's law with other constants, given as drag options: C_d = (sqrt(C_inf) +
    sqrt(R_c / R_u))^2 balancing the buoyant weight, (3 / 4s) C_d u^2 = 1 - 1/s in reduced units,
    is a quadratic in sqrt(u): sqrt(C_inf) w^2 + sqrt(R_c nu) w = sqrt(4 (s - 1) / 3)."""
    s, R, c_inf, r_c = 2.0, 10.0, 1.0, 10.0
    nu = math.sqrt(s - 1) / R
    a, b, c = math.sqrt(c_inf), math.sqrt(r_c * nu), math.sqrt(4 * (s - 1) / 3)
    expected = ((-b + math.sqrt(b * b + 4 * a * c)) / (2 * a)) ** 2
    options = pysed._core.DragOptions()
    options.c_inf, options.r_c = c_inf, r_c
    for law in (options, {"law": "ferguson-church", "c_inf": c_inf, "r_c": r_c}):
        assert pysed.drag.terminal_velocity(law, density_ratio=s, galileo_number=R) == pytest.approx(expected, rel=1e-9)
    default = pysed.drag.terminal_velocity(density_ratio=s, galileo_number=R)
    assert abs(default / expected - 1) > 0.2  # the constants matter
    with pytest.raises(pysed.ParameterError, match="unknown option 'cinf'"):
        pysed.drag.terminal_velocity({"cinf": 1.0}, density_ratio=s, galileo_number=R)
    with pytest.raises(pysed.ParameterError, match="law = 3 is invalid"):
        pysed.drag.terminal_velocity(3, density_ratio=s, galileo_number=R)


def test_a_lone_grain_settles_as_if_unhindered():
    """Hindered drag multiplies the conductance by (1 - phi)^-n; a lone grain in fluid at rest has
    phi = 0, so its settling velocity is the unhindered law's (the run loop asks for it to tell
    moving grains from resting ones, and used to be refused for any exponent)."""
    s, R = 2.0, 10.0
    plain = pysed.drag.terminal_velocity("ferguson-church", density_ratio=s, galileo_number=R)
    hindered = pysed.drag.terminal_velocity({"law": "ferguson-church", "hindrance_exponent": 3.0}, density_ratio=s,
                                            galileo_number=R)
    assert hindered == plain
    with pytest.raises(pysed.ParameterError, match="drag.hindrance_exponent = -1"):
        pysed.drag.terminal_velocity({"hindrance_exponent": -1.0}, density_ratio=s, galileo_number=R)


def test_a_run_with_hindered_drag_writes_its_file(tmp_path):
    scene = pysed.scenes.paper_water(0.5, bed={"thickness": 2.0}, domain={"length_x": 8.0},
                                     fluid={"drag": {"hindrance_exponent": 3.0}})
    sim = pysed.Simulation(scene)
    sim.run(1.0, output=str(tmp_path / "run.h5"), sample_interval=0.25)
    res = pysed.open(tmp_path / "run.h5")
    assert res.scene.fluid.drag.hindrance_exponent == 3.0
    assert len(res.timeseries["q_sat"]) >= 4 and np.all(np.isfinite(res.timeseries["q_sat"]))


def test_prototype_collision_hertz_against_theory_and_the_cpp_law():
    # Undamped Hertz (Johnson 1985): delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), t_c = 2.9432 delta_max / v.
    e_eff, v, m_eff, r_eff = 1e5 / (2 * (1 - 0.25 ** 2)), 2.0, 0.5, 0.25
    proto = pysed.contact.binary_collision(lambda d, rate, r: 4 / 3 * e_eff * math.sqrt(r) * d ** 1.5, speed=v)
    dmax = (15 * m_eff * v ** 2 / (16 * e_eff * math.sqrt(r_eff))) ** 0.4
    assert proto.restitution == pytest.approx(1.0, abs=1e-6)
    assert proto.max_overlap == pytest.approx(dmax, rel=1e-4)
    assert proto.contact_time == pytest.approx(2.9432 * dmax / v, rel=1e-4)
    sim = pysed.contact.simulated_collision(v, law="hertz-mindlin", young_modulus=1e5, poisson_ratio=0.25,
                                            normal_damping=0.0, reference_velocity=v)
    assert sim.contact_time == pytest.approx(proto.contact_time, rel=2e-3)
    assert sim.max_overlap == pytest.approx(proto.max_overlap, rel=2e-3)
    assert sim.restitution == pytest.approx(1.0, abs=2e-3)


def test_prototype_collision_of_unequal_grains_uses_their_masses():
    # A grain of diameter 0.8 against one of 1: m* = 0.512 / 1.512; the linear law's analytic e.
    m_eff = 0.512 / 1.512
    w0, eta = math.sqrt(5000.0 / m_eff), 4.7 / (2 * m_eff)
    expected = math.exp(-eta * math.pi / math.sqrt(w0 ** 2 - eta ** 2))
    sim = pysed.contact.simulated_collision(1.0, d_i=0.8, d_j=1.0)
    proto = pysed.contact.binary_collision(lambda d, rate, r: 5000.0 * d + 4.7 * rate, speed=1.0, m_eff=m_eff)
    assert proto.restitution == pytest.approx(expected, rel=1e-5)
    assert sim.restitution == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("force, kwargs, fragment", [
    (lambda d, rate, r: 1e3 * d, {"speed": -1.0}, r"speed = -1.0 is invalid"),
    (lambda d, rate, r: 1e3 * d, {"speed": 1.0, "m_eff": 0.0}, r"m_eff = 0.0 is invalid"),
    (lambda d, rate, r: 1e3 * d, {"speed": 1.0, "steps_per_contact": 10}, r"steps_per_contact = 10"),
    (lambda d, rate, r: math.nan, {"speed": 1.0}, r"normal_force\(.*\) = nan: must be finite"),
    (lambda d, rate, r: 0.0, {"speed": 1.0}, r"never stops the grains"),
])
def test_prototype_collision_refuses_bad_input(force, kwargs, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        pysed.contact.binary_collision(force, **kwargs)
