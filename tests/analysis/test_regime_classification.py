"""Regime classification of synthetic θ(t) series: robust to noise and transients, honest when short."""

import math

import numpy as np
import pytest
from synthetic_runs import keller_skalak_tumbling, make_run_dataset, tank_treading_series

from analysis.inclination import wrap_angle
from analysis.regimes import ClassifierSettings, classify, classify_series
from analysis.timeseries import find_settled_window, fit_oscillation, half_turn_period

T = np.arange(0.0, 30.0, 0.01)
DEG = math.pi / 180


def test_constant_with_transient_and_noise_is_tank_treading():
    theta = tank_treading_series(T, theta_inf=25 * DEG, theta0=-10 * DEG, relax=2.0,
                                 noise=0.5 * DEG, seed=1)
    result = classify_series(T, wrap_angle(theta), capillary_number=1.0)
    assert result.regime == "tank_treading", result.reason
    assert math.degrees(result.inclination_angle) == pytest.approx(25.0, abs=0.1)
    assert math.degrees(result.inclination_angle_std) == pytest.approx(0.5, rel=0.15)
    assert result.settled_start_time >= 15.0  # never on the transient
    assert math.isnan(result.tumbling_period) and math.isnan(result.oscillation_amplitude)


def test_noise_alone_is_not_mistaken_for_swinging():
    for seed in range(5):
        theta = tank_treading_series(T, theta_inf=10 * DEG, theta0=10 * DEG, noise=1.5 * DEG,
                                     seed=seed)
        result = classify_series(T, theta, capillary_number=2.0)
        assert result.regime == "tank_treading", result.reason


def test_tank_treading_near_plus_half_pi_does_not_jump_branches():
    rng = np.random.default_rng(0)
    theta = wrap_angle(89.7 * DEG + rng.normal(0, 0.4 * DEG, T.size))  # wraps to ≈ −90°
    result = classify_series(T, theta, capillary_number=1.0)
    assert result.regime == "tank_treading", result.reason
    assert abs(math.degrees(wrap_angle(result.inclination_angle - 89.7 * DEG))) < 0.1


@pytest.mark.parametrize("b", [0.3, 0.8])
def test_keller_skalak_tumbling_and_its_period(b):
    gamma = 1.5
    theta = keller_skalak_tumbling(T, b=b, gamma=gamma)
    expected = 2 * math.pi / (gamma * math.sqrt(1 - b * b))
    rng = np.random.default_rng(2)
    noisy = wrap_angle(theta + rng.normal(0, 0.3 * DEG, T.size))
    result = classify_series(T, noisy, capillary_number=gamma)
    assert result.regime == "tumbling", result.reason
    assert result.tumbling_period == pytest.approx(expected, rel=0.02)
    assert math.isnan(result.inclination_angle)


def test_half_turn_period_is_exact_for_nonuniform_rotation():
    t = np.linspace(0, 40, 8001)
    theta = keller_skalak_tumbling(t, b=0.9, gamma=1.0)
    period, turns = half_turn_period(t, theta)
    assert turns >= 2
    assert period == pytest.approx(2 * math.pi / math.sqrt(1 - 0.81), rel=1e-3)


def test_swinging_amplitude_and_period():
    rng = np.random.default_rng(5)
    period, amplitude, mean = 3.7, 7.0 * DEG, 4.0 * DEG
    envelope = 1 - np.exp(-T / 2.0)  # grows from a start at θ = mean
    theta = mean + amplitude * envelope * np.sin(2 * np.pi * T / period + 0.4)
    theta += rng.normal(0, 0.5 * DEG, T.size)
    a1 = 1.5 + 0.05 * envelope * np.sin(2 * np.pi * T / period)
    axes = np.column_stack([a1, 0.9 - 0.02 * np.sin(2 * np.pi * T / period),
                            np.full(T.size, 0.8)])
    result = classify_series(T, theta, capillary_number=3.0, semi_axes=axes)
    assert result.regime == "vacillating_breathing", result.reason
    assert result.oscillation_amplitude == pytest.approx(amplitude, rel=0.02)
    assert result.oscillation_period == pytest.approx(period, rel=0.05)  # the fundamental's fit
    assert result.shape_oscillation_amplitude == pytest.approx(0.05, rel=0.05)
    assert result.shape_oscillation_period == pytest.approx(period, rel=0.02)
    assert math.degrees(result.mean_angle) == pytest.approx(4.0, abs=0.3)
    assert math.isnan(result.inclination_angle)  # not tank-treading


def test_large_swinging_about_zero_is_not_tumbling():
    # vacillating-breathing: θ oscillates about 0 with a large amplitude but never turns over
    theta = 60 * DEG * np.sin(2 * np.pi * T / 5.0)
    result = classify_series(T, wrap_angle(theta), capillary_number=1.0)
    assert result.regime == "vacillating_breathing", result.reason
    assert result.oscillation_amplitude == pytest.approx(60 * DEG, rel=0.02)


def test_too_few_samples_is_undetermined_with_reason():
    result = classify_series(T[:12], np.zeros(12), capillary_number=1.0)
    assert result.regime == "undetermined"
    assert "12 time samples" in result.reason


def test_still_relaxing_is_undetermined():
    t = T[T < 4.0]
    theta = tank_treading_series(t, theta_inf=25 * DEG, theta0=0.0, relax=3.0)
    result = classify_series(t, theta, capillary_number=1.0)
    assert result.regime == "undetermined"
    assert "not settled" in result.reason


def test_fewer_than_two_periods_is_undetermined():
    t = np.arange(0.0, 6.0, 0.01)
    theta = 10 * DEG * np.sin(2 * np.pi * t / 2.5)  # window t >= 3 holds 1.2 periods
    result = classify_series(t, theta, capillary_number=1.0)
    assert result.regime == "undetermined"
    assert "periods" in result.reason and "run longer" in result.reason


def test_decaying_oscillation_is_undetermined():
    theta = 20 * DEG + 10 * DEG * np.exp(-T / 8.0) * np.sin(2 * np.pi * T / 2.0)
    result = classify_series(T, theta, capillary_number=1.0)
    assert result.regime == "undetermined"
    assert "amplitude changes" in result.reason


def test_a_swing_whose_extremes_grow_is_undetermined_even_if_its_fundamental_does_not():
    # a sharpening swing: the fundamental keeps its amplitude while a growing third harmonic
    # deepens the extremes (as at λ = 11, C_κ = 5 in docs/physics.md)
    phase = 2 * np.pi * T / 2.0
    growth = np.clip((T - 15.0) / 15.0, 0.0, 1.0)  # over the settled window, the last half
    theta = 10 * DEG * np.sin(phase) - 12 * DEG * growth * np.sin(3 * phase)  # extremes 10° → 22°
    result = classify_series(T, theta, capillary_number=1.0)
    assert result.regime == "undetermined", result.reason
    assert "half its range" in result.reason
    steady = 10 * DEG * np.sin(phase) - 6 * DEG * np.sin(3 * phase)  # sharp but stationary
    assert classify_series(T, steady, capillary_number=1.0).regime == "vacillating_breathing"


def test_an_irregular_swing_without_a_trend_is_not_a_steady_angle():
    """θ that swings by degrees without one dominant period (three incommensurate ones here; the
    λ = 10, ε = 0.2 run of docs/physics.md, a slow fall and a quick return with 0.92 periods in
    its window, is another such series) is no oscillation to the sinusoid fit and has no trend,
    but its slow spread is no steady angle's: undetermined, never tank-treading."""
    t = np.arange(0.0, 60.0, 0.02)
    theta = 10 * DEG + 3 * DEG * (np.sin(2 * np.pi * t / 7.3) + np.sin(2 * np.pi * t / 11.1 + 1.0)
                                  + np.sin(2 * np.pi * t / 4.7 + 2.0))
    result = classify_series(t, theta, capillary_number=0.5)
    assert result.regime == "undetermined", result.reason
    assert "steady angle's wobble" in result.reason
    # a settled run's small wobble and its sample noise on the same window stay tank-treading
    rng = np.random.default_rng(3)
    wobble = (10 * DEG + 0.2 * DEG * np.sin(2 * np.pi * t / 3.0)
              + 1.0 * DEG * rng.normal(size=t.size))
    assert classify_series(t, wobble, capillary_number=0.5).regime == "tank_treading"


def test_a_periodic_swing_far_from_a_sinusoid_is_swinging():
    """The λ = 10, ε = 0.2, C_κ = 0.5 run of docs/physics.md, every 47 τ_κ: θ returns to +23°
    within 3 τ_κ, relaxes to ≈ +10° within a few τ_κ, then falls ever faster to −27°. Its
    fundamental explains about a third of the variance (the run's: 0.36), the fundamental with
    its overtones most of it (0.70), so four periods make it swinging."""
    t = np.arange(0.0, 200.0, 0.05)
    period, swing = 47.0, 3.0
    phase = np.mod(t, period)
    fall = phase / (period - swing)
    theta = np.where(phase < period - swing,
                     10 * DEG - 37 * DEG * fall**8 + 13 * DEG * np.exp(-phase / 2.0),
                     -27 * DEG + 50 * DEG * (phase - period + swing) / swing)
    fit = fit_oscillation(t[t >= 100.0], theta[t >= 100.0])
    assert fit.r_squared < 0.5 < fit.harmonic_r_squared, fit
    result = classify_series(t, theta, capillary_number=0.5)
    assert result.regime == "vacillating_breathing", result.reason
    assert result.oscillation_period == pytest.approx(period, rel=0.05)  # the fundamental's fit


def test_less_than_a_half_turn_is_not_called_tumbling():
    t = np.arange(0.0, 10.0, 0.01)
    theta = -0.25 * t  # only 1.25 rad in the last half
    result = classify_series(t, theta, capillary_number=1.0)
    assert result.regime == "undetermined"
    assert "tumbling" in result.reason


def test_equilibrium_needs_a_settled_energy():
    t = np.arange(0.0, 10.0, 0.01)
    settled = 8 * np.pi * (1.19 + 0.2 * np.exp(-t / 0.5))
    result = classify_series(t, np.full(t.size, np.nan), 0.0, bending_energy=settled)
    assert result.regime == "equilibrium", result.reason
    relaxing = 8 * np.pi * (1.19 + 0.2 * np.exp(-t / 5.0))
    result = classify_series(t, np.full(t.size, np.nan), 0.0, bending_energy=relaxing)
    assert result.regime == "undetermined"
    assert "still relaxing" in result.reason


def test_failed_and_running_status():
    result = classify_series(T, np.zeros(T.size), 1.0, status="failed",
                             failure_reason="blow-up at t = 3.2")
    assert result.regime == "failed" and "blow-up" in result.reason
    result = classify_series(T, np.zeros(T.size), 1.0, status="running")
    assert result.regime == "undetermined" and "running" in result.reason


def test_classify_reads_a_run_dataset():
    t = np.arange(0.0, 20.0, 0.02)
    ds = make_run_dataset(time=t, theta=keller_skalak_tumbling(t, b=0.5, gamma=2.0),
                          capillary_number=2.0, viscosity_ratio=10.0)
    result = classify(ds)
    assert result.regime == "tumbling"
    assert result.code == 3
    assert result.tumbling_period == pytest.approx(2 * math.pi / (2.0 * math.sqrt(0.75)),
                                                   rel=0.02)


def test_settings_are_honoured():
    theta = 20 * DEG + 0.8 * DEG * np.sin(2 * np.pi * T / 2.0)
    assert classify_series(T, theta, 1.0).regime == "vacillating_breathing"
    lenient = ClassifierSettings(amplitude_tolerance=1.0 * DEG)
    assert classify_series(T, theta, 1.0, settings=lenient).regime == "tank_treading"


def test_settled_window_and_oscillation_fit_primitives():
    window = find_settled_window(T, tank_treading_series(T, relax=1.0), drift_tolerance=1e-3)
    assert window.settled and window.start_time >= 15.0
    fit = fit_oscillation(T, 0.3 * np.cos(2 * np.pi * T / 1.3) + 0.01 * T)
    assert fit.period == pytest.approx(1.3, rel=1e-4)
    assert fit.amplitude == pytest.approx(0.3, rel=1e-3)
    assert fit.slope == pytest.approx(0.01, rel=1e-2)


def test_a_smooth_approach_within_the_tolerance_is_settled_over_the_whole_window():
    """θ∞ − A e^(−t/τ) without noise, as a simulation gives it: once the candidate window varies
    by less than the drift tolerance it is settled over all of it (MSER alone calls it still
    relaxing); a window that still varies by more stays unsettled."""
    t = np.linspace(0.0, 6.0, 301)
    settled = 26.2 * DEG - 26.0 * DEG * np.exp(-t / 0.6)  # varies by 0.17° over t >= 3
    window = find_settled_window(t, settled, drift_tolerance=0.5 * DEG)
    assert window.settled and window.start_time == pytest.approx(3.0, abs=0.02)
    result = classify_series(t, settled, 0.5)
    assert result.regime == "tank_treading"
    assert result.inclination_angle == pytest.approx(26.2 * DEG, abs=0.2 * DEG)
    relaxing = 26.2 * DEG - 26.0 * DEG * np.exp(-t / 2.0)  # varies by 3.6° over t >= 3
    assert not find_settled_window(t, relaxing, drift_tolerance=0.5 * DEG).settled
    assert classify_series(t, relaxing, 0.5).regime == "undetermined"


def test_the_flat_tail_of_a_run_stopped_once_settled_is_its_window():
    """A run its solver stopped once θ had settled: the last half of the run still holds the end
    of the approach (0.6°, more than the tolerance) and MSER-5 calls it relaxing, but the last
    quarter moves by 0.1°, so that quarter is the settled window. A steady drift of 1° over the
    last quarter stays unsettled."""
    t = np.linspace(0.0, 19.5, 391)
    stopped = 11.76 * DEG - 22.0 * DEG * np.exp(-t / 2.7)
    assert np.ptp(stopped[t >= 9.75]) > 0.5 * DEG
    window = find_settled_window(t, stopped, drift_tolerance=0.5 * DEG)
    assert window.settled and window.start_time == pytest.approx(14.625, abs=0.05)
    result = classify_series(t, stopped, 0.5)
    assert result.regime == "tank_treading"
    assert result.inclination_angle == pytest.approx(11.76 * DEG, abs=0.1 * DEG)
    drifting = stopped + 0.2 * DEG * t  # 1° per 4.9 τ_κ
    assert not find_settled_window(t, drifting, drift_tolerance=0.5 * DEG).settled
    assert classify_series(t, drifting, 0.5).regime == "undetermined"
