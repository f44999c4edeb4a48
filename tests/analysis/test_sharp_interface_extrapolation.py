"""ε → 0 extrapolation: known laws recovered, bad fits flagged, sweeps reduced."""

import math

import numpy as np
import pytest
from synthetic_runs import synthetic_sweep

from analysis.extrapolation import extrapolate_sweep, fit_sharp_interface_limit, plot_extrapolation


def test_linear_law_recovered_with_error_estimate():
    eps = np.array([0.05, 0.1, 0.15, 0.2])
    rng = np.random.default_rng(4)
    values = 0.5 - 0.8 * eps + rng.normal(0, 1e-3, eps.size)
    fit = fit_sharp_interface_limit(eps, values)
    assert fit.degree == 1
    assert fit.value == pytest.approx(0.5, abs=4 * fit.error)
    assert 1e-4 < fit.error < 5e-3
    assert fit.residual < 2e-3
    assert not fit.ill_conditioned, fit.reason


def test_exact_linear_law():
    eps = np.array([0.1, 0.15, 0.2])
    fit = fit_sharp_interface_limit(eps, 1.19 + 0.5 * eps)
    assert fit.value == pytest.approx(1.19, abs=1e-12)
    assert fit.coefficients[1] == pytest.approx(0.5, abs=1e-10)


def test_quadratic_law_is_detected_and_recovered():
    eps = np.linspace(0.05, 0.25, 6)
    values = 1.1 + 0.3 * eps + 4.0 * eps**2
    fit = fit_sharp_interface_limit(eps, values)
    assert fit.degree == 2
    assert fit.value == pytest.approx(1.1, abs=1e-9)
    # a straight line through the same data misses the limit badly
    linear = fit_sharp_interface_limit(eps, values, degree=1)
    assert abs(linear.value - 1.1) > 0.05
    assert linear.residual > 1e-3


def test_noisy_quadratic_with_explicit_degree():
    eps = np.linspace(0.05, 0.25, 8)
    rng = np.random.default_rng(7)
    values = 0.45 - 0.5 * eps + 2.0 * eps**2 + rng.normal(0, 5e-4, eps.size)
    fit = fit_sharp_interface_limit(eps, values, degree=2)
    assert fit.value == pytest.approx(0.45, abs=max(4 * fit.error, 1e-3))


def test_clustered_widths_are_flagged_ill_conditioned():
    eps = np.array([0.100, 0.101, 0.102])
    fit = fit_sharp_interface_limit(eps, 0.4 + eps)
    assert fit.ill_conditioned
    assert "noise amplification" in fit.reason
    assert fit.amplification > 10


def test_too_few_points_give_nan_and_reason():
    fit = fit_sharp_interface_limit([0.1, 0.2, 0.3], [0.3, np.nan, np.nan])
    assert math.isnan(fit.value)
    assert "at least 2" in fit.reason
    exact = fit_sharp_interface_limit([0.1, 0.2], [0.3, 0.35])
    assert exact.value == pytest.approx(0.25)
    assert math.isnan(exact.error) and "no degree of freedom" in exact.reason


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="eps"):
        fit_sharp_interface_limit([0.1, -0.2], [1.0, 2.0])


def test_extrapolate_sweep_recovers_the_zero_width_angle():
    from analysis import theory

    sweep = synthetic_sweep(reduced_volume=(0.9,), capillary_number=(1.0,),
                            viscosity_ratio=(1.0, 3.0, 8.0), interface_width=(0.1, 0.15, 0.2),
                            angle_slope=0.3)
    out = extrapolate_sweep(sweep)
    assert "interface_width" not in out.dims
    theta0 = out["inclination_angle"].sel(reduced_volume=0.9, capillary_number=1.0)
    assert theta0.sel(viscosity_ratio=1.0).item() == pytest.approx(
        theory.keller_skalak_prolate_angle(0.9, 1.0), abs=1e-9)
    # tumbling at λ = 8: no angle to extrapolate, said so
    assert math.isnan(theta0.sel(viscosity_ratio=8.0).item())
    assert out["inclination_angle_points"].sel(viscosity_ratio=8.0).item() == 0
    energy = out["final_bending_energy"].sel(viscosity_ratio=3.0).item()
    assert energy == pytest.approx(8 * np.pi * 1.2, rel=1e-9)
    assert out["inclination_angle"].attrs["units"] == "rad"


def test_extrapolate_sweep_needs_several_widths():
    with pytest.raises(ValueError, match="interface_width"):
        extrapolate_sweep(synthetic_sweep(interface_width=(0.2,)))


def test_extrapolation_figure(tmp_path):
    sweep = synthetic_sweep(reduced_volume=(0.9,), capillary_number=(1.0,),
                            viscosity_ratio=(1.0, 3.0), interface_width=(0.1, 0.2))
    paths = plot_extrapolation(sweep, tmp_path / "eps")
    assert [p.suffix for p in paths] == [".png", ".svg"]
    assert all(p.stat().st_size > 1000 for p in paths)
