"""Initial shapes: spheroid axes for a target reduced volume, true signed distance."""

import numpy as np
import pytest

from vesiclecore.grid import Grid
from vesiclecore.shape_measures import (
    gyration_tensor,
    inclination_angle,
    membrane_mesh,
    mesh_area_volume,
    reduced_volume,
)
from vesiclecore.shapes import (
    ellipsoid_phase_field,
    ellipsoid_reduced_volume,
    semi_axes_for,
    signed_distance_to_ellipsoid,
)

# PHYSICS.md table: τ → (prolate a, c), (oblate a, c)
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
