"""Initial shapes: spheroid axes, discocyte and stomatocyte profiles for a target reduced volume,
true signed distance."""

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.grid import Grid
from vesiclecore.initial_state import (
    _signed_distance_kernel,
    ellipsoid_phase_field,
    initial_phase_field,
    signed_distance_to_ellipsoid,
)
from vesiclecore.shape_measures import (
    gyration_tensor,
    inclination_angle,
    membrane_mesh,
    mesh_area_volume,
    reduced_volume,
    values_on_membrane,
)
from vesiclecore.shapes import (
    DiscocyteProfile,
    StomatocyteProfile,
    discocyte_profile_for,
    discocyte_reduced_volume_limit,
    ellipsoid_reduced_volume,
    semi_axes_for,
    stomatocyte_profile_for,
    stomatocyte_reduced_volume_limit,
)

# docs/references.md, section 3: τ → (prolate a, c), (oblate a, c)
TABLE = {
    0.95: ((0.8583, 1.3575), (1.1532, 0.7520)),
    0.90: ((0.7988, 1.5673), (1.2252, 0.6662)),
    0.80: ((0.7102, 1.9825), (1.3430, 0.5544)),
    0.60: ((0.5667, 3.1134), (1.5703, 0.4055)),
}


@pytest.mark.parametrize("tau", sorted(TABLE))
def test_spheroid_axes_match_the_table(tau):
    (pa, pc), (oa, oc) = TABLE[tau]
    prolate = semi_axes_for("prolate", tau)
    oblate = semi_axes_for("oblate", tau)
    np.testing.assert_allclose(prolate, [pc, pa, pa], atol=2e-4)
    np.testing.assert_allclose(oblate, [oa, oc, oa], atol=2e-4)
    for axes in (prolate, oblate):
        assert np.prod(axes) == pytest.approx(1.0, rel=1e-12)
        assert ellipsoid_reduced_volume(*axes) == pytest.approx(tau, abs=1e-10)


def test_triaxial_family_hits_the_target():
    axes = semi_axes_for("ellipsoid", 0.85, (0.7, 0.5))
    assert ellipsoid_reduced_volume(*axes) == pytest.approx(0.85, abs=1e-10)
    assert axes[0] > axes[1] > axes[2]


def test_signed_distance_is_euclidean():
    """d equals the brute-force distance to a dense sampling of the surface, inside and out."""
    axes = semi_axes_for("prolate", 0.8)
    c = np.linspace(-2.5, 2.5, 11)
    d = signed_distance_to_ellipsoid(c, axes)
    u, v = np.meshgrid(np.linspace(0, np.pi, 721), np.linspace(0, 2 * np.pi, 1441), indexing="ij")
    surface = np.stack([axes[0] * np.cos(u), axes[1] * np.sin(u) * np.cos(v),
                        axes[2] * np.sin(u) * np.sin(v)], axis=-1).reshape(-1, 3)
    for iz, iy, ix in [(5, 5, 5), (5, 5, 9), (5, 7, 6), (3, 6, 8), (5, 5, 7), (2, 2, 2), (8, 1, 4)]:
        point = np.array([c[ix], c[iy], c[iz]])
        brute = np.sqrt(((surface - point) ** 2).sum(axis=1)).min()
        assert abs(d[iz, iy, ix]) == pytest.approx(brute, abs=5e-3), (iz, iy, ix)
        inside = ((point / axes) ** 2).sum() < 1
        assert (d[iz, iy, ix] < 0) == inside
    assert d[5, 5, 5] == pytest.approx(-axes[1], abs=1e-9)  # the centre: nearest is the equator
    assert d[5, 5, 10] == pytest.approx(2.5 - axes[0], abs=1e-9)


def test_phase_field_surface_carries_target_volume_and_angle():
    grid = Grid(64, 5.0)
    axes = semi_axes_for("prolate", 0.9)
    phi = ellipsoid_phase_field(grid.coordinates, axes, 0.1, inclination=0.4)
    area, volume = mesh_area_volume(*membrane_mesh(phi, grid.spacing))
    assert volume == pytest.approx(4 * np.pi / 3, rel=0.005)
    assert reduced_volume(volume, area) == pytest.approx(0.9, abs=0.005)
    assert inclination_angle(gyration_tensor(phi, grid.spacing)) == pytest.approx(0.4, abs=2e-3)


# ------------------------------------------------------------------ discocyte


def test_discocyte_without_dimple_limit_is_the_oblate_spheroid():
    """c → ∞ at fixed s·c is the spheroid Y = R s c √(1 − ρ²): its volume, τ (Carlson's area) and
    signed distance (the ellipsoid kernel) must be reproduced."""
    c = 1e7
    profile = DiscocyteProfile(1.3, 0.5 / c, c)
    axes = (1.3, 1.3 * 0.5, 1.3)  # (x, y, z): symmetry axis along y
    assert profile.volume == pytest.approx(4 * np.pi / 3 * np.prod(axes), rel=1e-6)
    assert profile.reduced_volume == pytest.approx(ellipsoid_reduced_volume(*axes), abs=1e-6)
    rr, yy = np.meshgrid(np.linspace(0.0, 2.5, 9), np.linspace(-1.2, 1.2, 9))
    expected = np.empty(rr.size)
    _signed_distance_kernel(rr.ravel(), yy.ravel(), np.zeros(rr.size), *axes, expected)
    np.testing.assert_allclose(profile.signed_distance(rr, yy).ravel(), expected, atol=2e-6)


@pytest.mark.parametrize("tau", [0.85, 0.8, 0.7, 0.6])
def test_discocyte_hits_volume_reduced_volume_and_dimple(tau):
    profile = discocyte_profile_for(tau, 0.25)
    assert profile.volume == pytest.approx(4 * np.pi / 3, rel=1e-12)
    assert profile.reduced_volume == pytest.approx(tau, abs=1e-10)
    rho = np.linspace(0.0, 1.0, 100001)
    thickness = (profile.thickness_scale * np.sqrt(1 - rho**2)
                 * (profile.centre_coefficient + rho**2))
    assert thickness[0] / thickness.max() == pytest.approx(0.75, abs=1e-6)
    assert profile.radius * thickness.max() == pytest.approx(profile.half_thickness, rel=1e-8)


def test_discocyte_area_by_brute_force_surface_of_revolution():
    """The quadrature area equals a fine polygonal meridian swept around the axis."""
    profile = discocyte_profile_for(0.7)
    u = np.linspace(0.0, np.pi / 2, 200001)
    r = profile.radius * np.sin(u)
    y = profile.radius * profile.thickness_scale * np.cos(u) * (profile.centre_coefficient
                                                                 + np.sin(u) ** 2)
    segment = np.hypot(np.diff(r), np.diff(y))
    area = 2 * np.sum(2 * np.pi * 0.5 * (r[1:] + r[:-1]) * segment)
    assert profile.area == pytest.approx(area, rel=1e-8)


def test_discocyte_signed_distance_against_brute_force():
    profile = discocyte_profile_for(0.65, 0.4)
    u = np.linspace(0.0, np.pi, 400001)
    curve_r = profile.radius * np.sin(u)
    curve_y = (profile.radius * profile.thickness_scale * np.cos(u)
               * (profile.centre_coefficient + np.sin(u) ** 2))
    rng = np.random.default_rng(3)
    points = rng.uniform([0.0, -1.0], [2.0, 1.0], size=(60, 2))
    points[0] = (0.0, 0.0)  # the centre of the dimple, inside
    points[1] = (0.0, 0.5)  # above the dimple, outside
    d = profile.signed_distance(points[:, 0], points[:, 1])
    for (r, y), value in zip(points, d, strict=True):
        brute = np.hypot(curve_r - r, curve_y - y).min()
        assert abs(value) == pytest.approx(brute, abs=1e-5)
    assert d[0] < 0 < d[1]
    centre = profile.radius * profile.thickness_scale * profile.centre_coefficient
    assert d[0] == pytest.approx(-centre, abs=1e-6)  # nearest point: the dimple's bottom


def test_discocyte_phase_field_carries_target_volume_and_orientation():
    grid = Grid(64, 5.0)
    phi = initial_phase_field("discocyte", 0.7, grid.coordinates, 0.1, inclination=0.3)
    area, volume = mesh_area_volume(*membrane_mesh(phi, grid.spacing))
    assert volume == pytest.approx(4 * np.pi / 3, rel=0.01)
    assert reduced_volume(volume, area) == pytest.approx(0.7, abs=0.005)
    assert inclination_angle(gyration_tensor(phi, grid.spacing)) == pytest.approx(0.3, abs=2e-3)
    # the dimple: along the symmetry axis (rotated y) the interior is thinner at the centre
    centre = grid.shape[0] // 2
    assert phi[centre, centre, centre] < 0


def test_discocyte_limits_and_errors():
    assert discocyte_reduced_volume_limit(0.25) == pytest.approx(0.8756, abs=2e-4)
    assert discocyte_reduced_volume_limit(0.1) > discocyte_reduced_volume_limit(0.25)
    with pytest.raises(ValueError, match=r"reduced_volume = 0.9: a discocyte with "
                                         r"initial_dimple_depth = 0.25 has reduced volume in"):
        discocyte_profile_for(0.9, 0.25)
    with pytest.raises(ValueError, match=r"initial_dimple_depth = 1.5: must be in \(0, 1\)"):
        SimulationParameters(initial_shape="discocyte", reduced_volume=0.7,
                             initial_dimple_depth=1.5)
    with pytest.raises(ValueError, match=r"reduced_volume = 0.95: a discocyte"):
        SimulationParameters(initial_shape="discocyte", reduced_volume=0.95, interface_width=0.15)
    params = SimulationParameters(initial_shape="discocyte", reduced_volume=0.7,
                                  interface_width=0.15)
    extents = params.initial_semi_axes()
    assert extents[0] == extents[2] > extents[1]


# ------------------------------------------------------------------ stomatocyte


def _cup_meridian(profile, samples=200001):
    """The cup's meridian (r ≥ 0) as a fine polyline: outer arc, rim semicircle, inner arc."""
    rc, t, a = profile.cap_radius, profile.half_thickness, profile.opening_angle
    polar = np.linspace(np.pi, a, samples)
    outer = np.column_stack([(rc + t) * np.sin(polar), (rc + t) * np.cos(polar)])
    rim_angle = np.linspace(0.0, np.pi, samples)  # about the rim point, from outward to inward
    centre = rc * np.array([np.sin(a), np.cos(a)])
    radial, towards_axis = np.array([np.sin(a), np.cos(a)]), np.array([-np.cos(a), np.sin(a)])
    rim = centre + t * (np.cos(rim_angle)[:, None] * radial
                        + np.sin(rim_angle)[:, None] * towards_axis)
    inner = np.column_stack([(rc - t) * np.sin(polar[::-1]), (rc - t) * np.cos(polar[::-1])])
    return np.vstack([outer, rim, inner])


@pytest.mark.parametrize("tau", [0.5, 0.55, 0.6, 0.65])
def test_stomatocyte_hits_volume_and_reduced_volume(tau):
    profile = stomatocyte_profile_for(tau)
    assert profile.volume == pytest.approx(4 * np.pi / 3, rel=1e-12)
    assert profile.reduced_volume == pytest.approx(tau, abs=1e-10)
    assert profile.opening_radius > 0.25  # open, by several interface widths


def test_stomatocyte_closed_forms_against_the_swept_meridian():
    """Area and volume of the closed forms equal a fine polygonal meridian swept around the axis
    (Pappus: A = 2π ∫ r ds, V = π ∫ r² dy around the closed meridian)."""
    profile = stomatocyte_profile_for(0.58)
    curve = _cup_meridian(profile)
    r, y = curve[:, 0], curve[:, 1]
    segment = np.hypot(np.diff(r), np.diff(y))
    area = np.sum(2 * np.pi * 0.5 * (r[1:] + r[:-1]) * segment)
    volume = abs(np.sum(np.pi * 0.25 * (r[1:] + r[:-1]) ** 2 * np.diff(y)))
    assert profile.area == pytest.approx(area, rel=1e-7)
    assert profile.volume == pytest.approx(volume, rel=1e-7)


def test_stomatocyte_signed_distance_against_brute_force():
    profile = stomatocyte_profile_for(0.55)
    curve = _cup_meridian(profile, samples=100001)
    rng = np.random.default_rng(5)
    points = rng.uniform([0.0, -1.3], [1.4, 1.3], size=(80, 2))
    points[0] = (0.0, 0.0)  # the centre of the invagination: outside fluid
    points[1] = (0.0, -profile.cap_radius)  # the bottom of the wall: inside
    d = profile.signed_distance(points[:, 0], points[:, 1])
    for (r, y), value in zip(points, d, strict=True):
        brute = np.hypot(curve[:, 0] - r, curve[:, 1] - y).min()
        assert abs(value) == pytest.approx(brute, abs=1e-5)
    assert d[1] < 0 < d[0]
    assert d[0] == pytest.approx(profile.cap_radius - profile.half_thickness, rel=1e-12)


def test_stomatocyte_phase_field_is_a_cup_at_its_reduced_volume():
    from analysis.shape_classes import describe_shape

    grid = Grid(48, 2.4 * 1.15)
    phi = initial_phase_field("stomatocyte", 0.58, grid.coordinates, 0.08, inclination=0.4)
    area, volume = mesh_area_volume(*membrane_mesh(phi, grid.spacing))
    assert volume == pytest.approx(4 * np.pi / 3, rel=0.01)
    assert reduced_volume(volume, area) == pytest.approx(0.58, abs=0.006)
    shape = describe_shape(phi, grid.spacing)
    assert (shape.shape_class, shape.variant) == ("stomatocyte", "cup"), shape
    centre = grid.shape[0] // 2
    assert phi[centre, centre, centre] > 0  # the invagination holds outside fluid


def test_stomatocyte_limits_and_errors():
    assert 0.85 < stomatocyte_reduced_volume_limit() < 0.95
    with pytest.raises(ValueError, match=r"reduced_volume = 0.95: a stomatocyte initial shape "
                                         r"has reduced volume in \(0, 0\.9"):
        SimulationParameters(initial_shape="stomatocyte", reduced_volume=0.95)
    with pytest.raises(ValueError, match=r"half_thickness = 0.8: a cup needs"):
        StomatocyteProfile(1.0, 0.8)
    params = SimulationParameters(initial_shape="stomatocyte", reduced_volume=0.55,
                                  interface_width=0.1)
    extents = params.initial_semi_axes()
    assert extents[0] == extents[1] == extents[2] == pytest.approx(1.0964, abs=1e-4)


def test_values_on_the_membrane_are_the_field_on_the_phi_zero_surface():
    """A field linear in the coordinates is reproduced exactly at the vertices of the φ = 0
    mesh (they lie on grid edges), and a field that is large only off the membrane in the shell
    is not seen there: the value on the membrane, not the shell's."""
    grid = Grid(32, 4.0)
    x = grid.coordinates
    zz, yy, xx = np.meshgrid(x, x, x, indexing="ij")
    radius = np.sqrt(xx**2 + yy**2 + zz**2)
    phi = np.tanh((radius - 1.0) / (np.sqrt(2.0) * 0.15))
    vertices, _faces = membrane_mesh(phi, grid.spacing)
    linear = 2.0 * xx - 0.5 * yy + 3.0 * zz
    expected = vertices @ np.array([2.0, -0.5, 3.0])
    np.testing.assert_allclose(values_on_membrane(linear, vertices, grid.spacing), expected,
                               atol=1e-12)
    # a field of the shell, zero on r = 1: (r − 1)², at most (h/2)² at a crossing between two
    # grid points, (0.78 ε)² where |φ| < 0.5
    shell = (radius - 1.0) ** 2
    on_membrane = np.abs(values_on_membrane(shell, vertices, grid.spacing)).max()
    assert on_membrane <= 0.25 * grid.spacing**2 + 1e-12
    assert shell[np.abs(phi) < 0.5].max() > 3.0 * on_membrane
