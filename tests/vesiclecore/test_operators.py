"""Finite-difference operators: twins, second-order convergence, isotropy of the leading error."""

import numpy as np
import pytest

from vesiclecore import operators as op


def _mode(n, wave):
    length = 2 * np.pi
    h = length / n
    c = np.arange(n) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    kx, ky, kz = wave
    return h, np.sin(kx * x + ky * y + kz * z), np.cos(kx * x + ky * y + kz * z)


def test_numba_kernels_equal_numpy_twins(rng):
    g = rng.standard_normal((16, 16, 16))
    w = rng.standard_normal((3, 16, 16, 16))
    np.testing.assert_allclose(op.gradient(g, 0.3), op.gradient_reference(g, 0.3), atol=1e-12)
    np.testing.assert_allclose(op.laplacian(g, 0.3), op.laplacian_reference(g, 0.3), atol=1e-10)
    np.testing.assert_allclose(op.divergence(w, 0.3), op.divergence_reference(w, 0.3), atol=1e-12)


@pytest.mark.parametrize("wave", [(1, 0, 0), (1, 2, 1)])
def test_second_order_convergence_on_fourier_modes(wave):
    k2 = sum(k * k for k in wave)
    errors_lap, errors_grad = [], []
    for n in (16, 32, 64):
        h, f, df = _mode(n, wave)
        errors_lap.append(np.abs(op.laplacian(f, h) + k2 * f).max())
        errors_grad.append(np.abs(op.gradient(f, h)[1] - wave[1] * df).max()
                           if wave[1] else np.abs(op.gradient(f, h)[0] - wave[0] * df).max())
    for errors in (errors_lap, errors_grad):
        orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
        assert np.all(orders > 1.9) and np.all(orders < 2.1), orders


def _stencil_error(direction, kh):
    """Relative error (λ_h + k²)/k² of the Laplacian on cos(k·x) at an interior point."""
    n, h = 9, 0.1
    k = kh / h * np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    c = np.arange(n) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    f = np.cos(k[0] * x + k[1] * y + k[2] * z)
    centre = (4, 4, 4)  # the periodic wrap only touches the outer layer of cells
    k2 = float(k @ k)
    return (op.laplacian(f, h)[centre] + k2 * f[centre]) / (k2 * f[centre])


def test_laplacian_leading_error_is_isotropic():
    """A plane wave along x and one along (1,1,1) with equal |k| see the same O(h²) error.

    The error of the 19-point stencil is +(kh)²/12 in every direction; the plain 7-point
    Laplacian would give +(kh)²/12 along x but +(kh)²/36 along (1,1,1).
    """
    kh = 0.2
    along_x = _stencil_error((1, 0, 0), kh)
    diagonal = _stencil_error((1, 1, 1), kh)
    assert along_x == pytest.approx(kh**2 / 12, rel=0.02)
    assert diagonal == pytest.approx(along_x, rel=0.02)


def test_gradient_leading_error_is_isotropic():
    """The isotropic gradient's O(h²) error does not depend on the direction of the wave."""
    kh, n, h = 0.2, 9, 0.1
    errors = []
    for direction in ((1, 0, 0), (1, 1, 1)):
        k = kh / h * np.asarray(direction, float) / np.linalg.norm(direction)
        c = np.arange(n) * h
        z, y, x = np.meshgrid(c, c, c, indexing="ij")
        f = np.sin(k[0] * x + k[1] * y + k[2] * z)
        exact = k[:, None, None, None] * np.cos(k[0] * x + k[1] * y + k[2] * z)
        g = op.gradient(f, h)[:, 4, 4, 4]
        errors.append(np.linalg.norm(g - exact[:, 4, 4, 4]) / np.linalg.norm(exact[:, 4, 4, 4]))
    assert errors[1] == pytest.approx(errors[0], rel=0.03)
