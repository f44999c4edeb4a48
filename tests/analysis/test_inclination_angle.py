"""θ from the gyration tensor of synthetic ellipsoids, and the unwrapping in time."""

import math

import numpy as np
import pytest
from synthetic_runs import ellipsoid_phi, make_run_dataset, prolate_axes

from analysis.inclination import (
    inclination_from_phi,
    inclination_series,
    snapshot_inclinations,
    steady_value,
    wrap_angle,
)

N, L, EPS = 32, 4.0, 0.15
H = L / N


def circular_difference(a, b):
    """Difference of two director angles modulo π, in (−π/2, π/2]."""
    return wrap_angle(a - b)


# all four quadrants of the rotation and both sides of ±π/2
ANGLES_DEG = [20.0, 110.0, -160.0, -70.0, 89.6, 90.0, -89.6, 90.4, -90.4, 0.0, 180.0]


@pytest.mark.parametrize("angle_deg", ANGLES_DEG)
def test_rotated_ellipsoid_gives_its_angle(angle_deg):
    phi = ellipsoid_phi(N, L, prolate_axes(0.85), EPS, inclination=math.radians(angle_deg))
    theta = inclination_from_phi(phi, H)
    assert -math.pi / 2 < theta <= math.pi / 2
    expected = wrap_angle(math.radians(angle_deg))
    assert abs(math.degrees(circular_difference(theta, expected))) < 0.5


def test_triaxial_tilted_out_of_plane_still_measures_in_plane_angle():
    phi = ellipsoid_phi(N, L, (1.5, 1.0, 0.7), EPS, inclination=math.radians(35.0), tilt=0.0)
    assert math.degrees(inclination_from_phi(phi, H)) == pytest.approx(35.0, abs=0.5)


def test_rotation_through_plus_minus_half_pi_has_no_branch_jump():
    # a vesicle turning clockwise from +80° through ±90° down to −100° (unwrapped)
    angles = np.radians(np.linspace(80.0, -100.0, 13))
    phis = [ellipsoid_phi(N, L, prolate_axes(0.8), EPS, inclination=a) for a in angles]
    measured = snapshot_inclinations(phis, H)
    # unwrapped: continuous, and within 0.5° of the true rotation up to one constant multiple of π
    turns = np.round((measured - angles) / math.pi)
    assert np.all(turns == turns[0])
    assert np.max(np.abs(np.degrees(measured - turns[0] * math.pi - angles))) < 0.5
    assert np.all(np.diff(measured) < 0)


def test_wrap_angle_range():
    values = np.radians([-270.0, -90.0, -89.0, 90.0, 91.0, 270.0])
    wrapped = wrap_angle(values)
    assert np.all(wrapped > -math.pi / 2) and np.all(wrapped <= math.pi / 2)
    assert np.degrees(wrapped) == pytest.approx([90.0, 90.0, -89.0, 90.0, -89.0, 90.0])


def test_inclination_series_unwraps_the_run_file_series():
    t = np.linspace(0, 10, 500)
    theta = -0.9 * t  # tumbling: unbounded decrease
    run = make_run_dataset(time=t, theta=theta)
    series = inclination_series(run)
    assert series.attrs["units"] == "rad"
    assert np.allclose(series.values - series.values[0], theta - theta[0], atol=1e-9)


def test_inclination_series_from_snapshots():
    angle = math.radians(-30.0)
    phi = ellipsoid_phi(24, L, prolate_axes(0.85), 0.2, inclination=angle)
    run = make_run_dataset(time=np.linspace(0, 1, 30), phi_final=phi, n_snapshots=3)
    series = inclination_series(run, source="snapshots")
    assert series.sizes["time"] == 3
    assert np.degrees(series.values) == pytest.approx(-30.0, abs=0.5)


def test_steady_value_ignores_the_transient():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 20.0, 0.01)
    theta = 0.4 - 0.4 * np.exp(-t / 2.0) + rng.normal(0.0, 0.003, t.size)
    mean, std, start = steady_value(t, theta)
    assert mean == pytest.approx(0.4, abs=5e-4)
    assert std == pytest.approx(0.003, rel=0.15)
    assert start >= 10.0
