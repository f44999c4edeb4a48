"""Geometry of the level sets: twins, sphere curvatures and energy, surface operators."""

import numpy as np
import pytest

from vesiclecore import geometry as ge
from vesiclecore.grid import Grid
from vesiclecore.shape_measures import membrane_mesh, mesh_area_volume

from .conftest import sphere_phase_field

WIDTH = 0.1


@pytest.fixture(scope="module")
def sphere():
    """Unit sphere, ε = 0.1, h = ε/1.2 (the paper's ratio) on a 48³ box of side 4."""
    grid = Grid(48, 48 * WIDTH / 1.2)
    phi = sphere_phase_field(grid, 1.0, WIDTH)
    shape, vec = grid.shape, (3,) + grid.shape
    fields = {name: np.zeros(vec) for name in ("grad", "normal")}
    fields.update({name: np.zeros(shape) for name in ("absgrad", "gate", "delta", "mean", "gauss")})
    ge.normal_field(phi, grid.spacing, WIDTH, fields["grad"], fields["absgrad"], fields["normal"],
                    fields["gate"], fields["delta"])
    ge.curvatures(fields["normal"], grid.spacing, fields["mean"], fields["gauss"])
    return grid, phi, fields


def test_kernels_equal_numpy_twins(sphere):
    grid, phi, f = sphere
    h = grid.spacing
    ref = ge.normal_field_reference(phi, h, WIDTH)
    for name, value in zip(("grad", "absgrad", "normal", "gate", "delta"), ref, strict=True):
        np.testing.assert_allclose(f[name], value, atol=1e-10, err_msg=name)
    mean, gauss = ge.curvatures_reference(f["normal"], h)
    np.testing.assert_allclose(f["mean"], mean, atol=1e-9)
    # the tangent-free invariant equals the paper's tangent construction wherever n̂ is a unit vector
    unit = f["absgrad"] > ge.normal_cutoff(WIDTH)
    np.testing.assert_allclose(f["gauss"][unit], gauss[unit], atol=1e-8)
    w = np.random.default_rng(1).standard_normal((3,) + grid.shape)
    out = np.zeros(grid.shape)
    ge.projected_divergence(w, f["normal"], h, out)
    np.testing.assert_allclose(out, ge.projected_divergence_reference(w, f["normal"], h), atol=1e-9)
    vec = np.zeros((3,) + grid.shape)
    ge.projected_gradient(phi, f["normal"], h, vec)
    np.testing.assert_allclose(vec, ge.projected_gradient_reference(phi, f["normal"], h),
                               atol=1e-10)


def _on_surface(grid, values, phi):
    """Interpolate a field linearly onto the φ = 0 mesh vertices (mean over vertices)."""
    from scipy.interpolate import RegularGridInterpolator

    vertices, _faces = membrane_mesh(phi, grid.spacing)
    c = grid.coordinates
    interp = RegularGridInterpolator((c, c, c), values)
    return interp(vertices[:, ::-1])


def test_sphere_mean_and_gaussian_curvature(sphere):
    grid, phi, f = sphere
    mean = _on_surface(grid, f["mean"], phi)
    gauss = _on_surface(grid, f["gauss"], phi)
    assert np.mean(mean) == pytest.approx(-2.0, rel=0.01)
    assert np.max(np.abs(mean + 2.0)) < 0.05
    assert np.mean(gauss) == pytest.approx(1.0, rel=0.02)


def test_sphere_energy_and_area(sphere):
    grid, phi, f = sphere
    dv = grid.cell_volume
    energy = 0.5 * np.sum(f["mean"] ** 2 * f["delta"]) * dv
    assert energy / (8 * np.pi) == pytest.approx(1.0, rel=0.02)
    area, volume = mesh_area_volume(*membrane_mesh(phi, grid.spacing))
    assert area == pytest.approx(4 * np.pi, rel=0.01)
    assert volume == pytest.approx(4 * np.pi / 3, rel=0.01)
    # the diffuse area integral is O(ε²)-biased but close
    assert np.sum(f["absgrad"]) / 2 * dv == pytest.approx(4 * np.pi, rel=0.03)


def test_gate_is_one_on_the_membrane_and_zero_far_away(sphere):
    grid, phi, f = sphere
    assert np.all(f["gate"][np.abs(phi) < 0.99] > 0.999)
    r_star = np.abs(np.arctanh(np.clip(phi, -ge.PHI_CLIP, ge.PHI_CLIP)))
    assert np.all(f["gate"][r_star > ge.GATE_CUTOFF] == 0.0)


def test_surface_divergence_of_radial_expansion_and_rotation(sphere):
    """∇_s·v = 2 for v = r on any surface; 0 for a rigid rotation."""
    grid, phi, f = sphere
    z, y, x = grid.mesh()
    shell = np.abs(phi) < 0.5
    out = np.zeros(grid.shape)
    expansion = np.stack(np.broadcast_arrays(x, y, z)).astype(float)
    # the linear field is not periodic: look away from the box faces only
    ge.projected_divergence(expansion, f["normal"], grid.spacing, out)
    assert np.allclose(out[shell], 2.0, atol=1e-9)
    rotation = np.stack(np.broadcast_arrays(-y, x, 0 * z)).astype(float)
    ge.projected_divergence(rotation, f["normal"], grid.spacing, out)
    assert np.abs(out[shell]).max() < 1e-9


def test_laplace_beltrami_of_first_harmonic(sphere):
    """Δ_s z = −2 z/R² on a sphere of radius R (the l = 1 harmonic)."""
    grid, phi, f = sphere
    z, y, x = grid.mesh()
    field = np.broadcast_to(z, grid.shape).astype(float)
    out = np.zeros(grid.shape)
    ge.laplace_beltrami(field, f["normal"], grid.spacing, np.zeros((3,) + grid.shape), out)
    on_surface = _on_surface(grid, out, phi)
    vertices, _ = membrane_mesh(phi, grid.spacing)
    expected = -2.0 * vertices[:, 2]
    assert np.abs(on_surface - expected).max() < 0.05
