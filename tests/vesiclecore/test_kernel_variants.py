"""The serial and threaded machine code of the grid kernels compute the same rates
(vesiclecore._runtime.jit_parallel), and the variant switch refuses what it does not know."""

import numpy as np
import pytest

from vesiclecore._runtime import KERNEL_VARIANTS, kernel_variant
from vesiclecore.config import SimulationParameters
from vesiclecore.initial_state import initial_phase_field_of
from vesiclecore.model import VesicleModel


def _rates(model, phi, sigma):
    dphi, dsigma = np.zeros_like(phi), np.zeros_like(phi)
    model.rates(phi, sigma, dphi, dsigma)
    return dphi, dsigma


def test_both_variants_give_the_same_rates():
    """A tilted prolate vesicle in shear with a non-uniform σ (24³): ∂φ/∂t and ∂σ/∂t of a rate
    evaluation with every kernel serial and with every kernel threaded agree to 1e-9 of their
    largest value (the variants differ only in the order of floating-point operations)."""
    params = SimulationParameters(reduced_volume=0.9, capillary_number=0.5, interface_width=0.25,
                                  grid_points=24, width_to_spacing=1.0, fftw_planning="estimate")
    model = VesicleModel(params, params.grid())
    phi = initial_phase_field_of(params, model.grid.coordinates, inclination=0.4)
    sigma = 0.3 * np.sin(np.arange(phi.size).reshape(phi.shape) * 0.01)
    with kernel_variant("serial"):
        serial = _rates(model, phi, sigma)
    with kernel_variant("threaded"):
        threaded = _rates(model, phi, sigma)
    default = _rates(model, phi, sigma)
    for a, b, c in zip(serial, threaded, default, strict=True):
        scale = np.abs(a).max()
        assert scale > 0
        assert np.abs(a - b).max() <= 1e-9 * scale
        assert np.abs(a - c).max() <= 1e-9 * scale


def test_unknown_variants_are_refused_by_name():
    with pytest.raises(ValueError, match=r"kernel variant = 'vector': must be one of serial, threaded"):
        with kernel_variant("vector"):
            pass
    assert KERNEL_VARIANTS == ("serial", "threaded")


def test_a_division_by_zero_gives_nan_not_an_exception_in_both_variants():
    """The serial variant is compiled with NumPy's error model, as the threaded one: a kernel
    fed a state with no gradient and no cutoff (ε_n = 0) divides 0 by 0 and writes NaN, which
    the run's blow-up check then sees, instead of raising ZeroDivisionError mid-step."""
    from vesiclecore import geometry

    n = 8
    phi = np.zeros((n, n, n))
    plus, minus = geometry.neighbour_tables(n)
    for variant in KERNEL_VARIANTS:
        grad, normal = np.zeros((3, n, n, n)), np.zeros((3, n, n, n))
        absgrad, gate, delta = (np.zeros((n, n, n)) for _ in range(3))
        with kernel_variant(variant):
            geometry._normal_field_kernel(phi, 0.1, 0.0, plus, minus, grad, absgrad, normal,
                                          gate, delta)
        assert np.isnan(normal).all(), variant
        assert (absgrad == 0.0).all()
