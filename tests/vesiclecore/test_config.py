"""Parameters: every bad input is refused with a message naming the parameter and the range."""

import math

import pytest

from vesiclecore.config import SimulationParameters

BAD_INPUTS = [
    ({"reduced_volume": 1.2}, r"reduced_volume = 1\.2: must be in \(0, 1\]"),
    ({"reduced_volume": 0.0}, r"reduced_volume = 0\.0: must be in \(0, 1\]"),
    ({"reduced_volume": "0.9"}, r"reduced_volume = '0\.9': must be a finite number"),
    ({"reduced_volume": math.nan}, r"reduced_volume = nan: must be a finite number"),
    ({"capillary_number": -0.5}, r"capillary_number = -0\.5: must be >= 0"),
    ({"viscosity_ratio": -1.0}, r"viscosity_ratio = -1\.0: must be > 0"),
    ({"viscosity_ratio": 0.0}, r"viscosity_ratio = 0\.0: must be > 0"),
    ({"interface_width": -0.1}, r"interface_width = -0\.1: must be in \(0, 0\.5\]"),
    ({"interface_width": 0.8}, r"interface_width = 0\.8: must be in \(0, 0\.5\] \(wider interfaces"),
    ({"interface_width": 0.05, "grid_points": 48, "box_length": 4.8},
     r"interface_width = 0\.05: under-resolved by grid spacing h = 0\.1 \(eps/h = 0\.5"),
    ({"box_length": 2.0}, r"box_length = 2: too small for the initial prolate"),
    ({"grid_points": 33}, r"grid_points = 33: must be an even integer in \[8, 512\]"),
    ({"grid_points": 4}, r"grid_points = 4: must be an even integer"),
    ({"time_step": 0.5, "time_integrator": "rk4"},
     r"time_step = 0\.5: beyond the stable range of RK4 on this grid \(must be <= "),
    ({"time_step": 0.5}, r"time_step = 0\.5: beyond the advection limit of RKC2"),
    ({"time_integrator": "euler"}, r"time_integrator = 'euler': must be one of rk4, rkc2"),
    ({"time_step": -1e-3}, r"time_step = -0\.001: must be > 0"),
    ({"end_time": 0.0}, r"end_time = 0\.0: must be > 0"),
    ({"tension_stiffness": -5.0}, r"tension_stiffness = -5\.0: must be > 0"),
    ({"initial_shape": "banana"}, r"initial_shape = 'banana': must be one of prolate, oblate"),
    ({"initial_shape": "ellipsoid"}, r"initial_axis_ratios = None: initial_shape = 'ellipsoid'"),
    ({"initial_shape": "ellipsoid", "initial_axis_ratios": (0.5, 0.8)},
     r"initial_axis_ratios = \[0\.5, 0\.8\]: need 0 < c/a <= b/a <= 1"),
    ({"stokes_solver": "direct", "viscosity_ratio": 5.0},
     r"stokes_solver = 'direct' with viscosity_ratio = 5\.0"),
    ({"bending_force": "willmore"}, r"bending_force = 'willmore': must be one of helfrich"),
    ({"threads": 0}, r"threads = 0: must be an integer >= 1"),
    ({"check_time_step": "yes"}, r"check_time_step = 'yes': must be true or false"),
    ({"fftw_planning": "fast"}, r"fftw_planning = 'fast': must be one of"),
    ({"constraint_surface": "sharp"},
     r"constraint_surface = 'sharp': must be one of diffuse, level_set"),
    ({"constraint_surface": "level_set"},
     r"constraint_surface = 'level_set' with area_relaxation_time = None: .*set "
     r"area_relaxation_time"),
]


@pytest.mark.parametrize(("changes", "message"), BAD_INPUTS)
def test_bad_input_is_refused_with_a_clear_message(changes, message):
    with pytest.raises(ValueError, match=message):
        SimulationParameters(**changes)


def test_unknown_key_is_refused_with_a_suggestion():
    with pytest.raises(ValueError, match=r"reduced_volum: unknown parameter; did you mean "
                                         r"'reduced_volume'\?"):
        SimulationParameters.from_mapping({"reduced_volum": 0.9})


def test_mapping_accepts_yaml_numbers_and_lists():
    p = SimulationParameters.from_mapping(
        {"viscosity_ratio": 1, "initial_shape": "ellipsoid", "initial_axis_ratios": [0.8, 0.6],
         "grid_points": 64.0, "interface_width": 0.1})
    assert p.viscosity_ratio == 1.0 and isinstance(p.viscosity_ratio, float)
    assert p.initial_axis_ratios == (0.8, 0.6)
    assert p.grid_points == 64
    # YAML 1.1 reads 1e-5 (no dot) as a string
    assert SimulationParameters.from_mapping({"stokes_tolerance": "1e-5"}).stokes_tolerance == 1e-5
    with pytest.raises(ValueError, match=r"end_time = 'long': must be a finite number"):
        SimulationParameters.from_mapping({"end_time": "long"})


def test_derived_grid_follows_the_interface_width():
    p = SimulationParameters(reduced_volume=0.9, interface_width=0.1)
    assert p.interface_width / p.grid_spacing == pytest.approx(1.2)
    assert p.resolved_box_length >= p.minimum_box_length()
    assert p.resolved_grid_points % 2 == 0


def test_automatic_time_step_is_stable_and_fits_the_output_interval():
    p = SimulationParameters(reduced_volume=0.9, interface_width=0.1, time_integrator="rk4")
    dt = p.resolved_time_step()
    assert dt <= 0.5 * p.time_step_limits().tightest + 1e-15
    steps = p.output_interval / dt
    assert steps == pytest.approx(round(steps), abs=1e-9)
    # the tension limit scales like h, so halving ε halves dt
    finer = SimulationParameters(reduced_volume=0.9, interface_width=0.05, time_integrator="rk4")
    assert finer.time_step_limits().tension == pytest.approx(0.5 * p.time_step_limits().tension)


def test_tension_stiffness_follows_the_tension_capillary_number_under_shear():
    assert SimulationParameters(capillary_number=0.0).resolved_tension_stiffness == 500.0
    assert SimulationParameters(capillary_number=5.0).resolved_tension_stiffness == 5000.0
    assert SimulationParameters(capillary_number=5.0,
                                tension_stiffness=800.0).resolved_tension_stiffness == 800.0


def test_rkc2_time_step_follows_advection_not_stiffness():
    p = SimulationParameters(reduced_volume=0.9, interface_width=0.1, capillary_number=0.5,
                             output_interval=0.05)
    rk4 = p.replace(time_integrator="rk4")
    dt = p.resolved_time_step()
    assert dt > 10 * rk4.resolved_time_step()
    h, a, half_box = p.grid_spacing, p.membrane_extent, p.resolved_box_length / 2
    # advection numbers: 0.5 at the membrane (|v| ≤ 2 γ a + 1) and at the box edge
    assert dt <= 0.5 * h / (2 * 0.5 * a + 1) + 1e-15
    assert dt <= 0.5 * h / (0.5 * half_box + 1) + 1e-15
    # the bound that limits is reached up to the rounding to whole steps per sample
    assert dt > 0.5 * min(0.5 * h / (2 * 0.5 * a + 1), 0.5 * h / (0.5 * half_box + 1))
    # the stiffness changes the stage count, not dt
    stiffer = p.replace(tension_stiffness=5000.0)
    assert stiffer.resolved_time_step() == dt
    # at rest the accuracy bound limits dt
    rest = SimulationParameters(reduced_volume=0.9, interface_width=0.2, output_interval=0.04)
    assert rest.resolved_time_step() == pytest.approx(rest.rkc_max_time_step)
    # dt never exceeds the sampling interval
    assert p.replace(output_interval=0.005).resolved_time_step() == pytest.approx(0.005)
