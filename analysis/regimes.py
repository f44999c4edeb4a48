"""Classification of a run into a dynamical regime (``regime`` of the sweep dataset, docs/analysis.md).

Regimes and how each is decided (docs/analysis.md, "Conventions"), in this order:

``failed``
    The run's ``status`` is ``failed`` (or the file could not be read: see analysis.summary).
``undetermined``
    Not enough data to tell; ``reason`` says what is missing. Also a run whose status is still
    ``running``.
``equilibrium``
    No flow (``capillary_number`` = 0) and a settled shape: the relative rate of change of the
    bending energy over the last quarter of the run, |dE_b/dt|/E_b, is below
    ``energy_rate_tolerance`` (1/τ_κ). Otherwise ``undetermined`` (still relaxing).
``tumbling``
    The unwrapped θ turns by at least one half-turn (π) inside the candidate settled window (the
    last half of the run). The period is the time per half-turn (the shape is head–tail
    symmetric), from the level crossings of the unwrapped angle
    (:func:`analysis.timeseries.half_turn_period`).
``vacillating_breathing`` (swinging)
    θ stays bounded and oscillates coherently in the candidate window: a fitted periodic series
    (the fundamental and its overtones, :data:`analysis.timeseries.OSCILLATION_HARMONICS`)
    explains at least ``min_r_squared`` of the variance, its amplitude exceeds ``amplitude_tolerance``, the
    window holds at least ``min_periods`` periods, and the amplitude is stationary (first and second
    halves of the window within ``amplitude_stationarity``, both the fundamental's amplitude and
    half the range of θ). A fit with less than one cycle in the
    window is a trend, not an oscillation; one with 1 to ``min_periods`` cycles, or a changing
    amplitude, makes the run ``undetermined`` ("run longer"). The amplitude is that of the
    fundamental harmonic; the shape oscillation is fitted the same way on the longest semi-axis.
``tank_treading``
    θ stays bounded, shows no coherent oscillation and has a settled window
    (:func:`analysis.timeseries.find_settled_window`) over which its slow variation (the
    standard deviation beyond the sample-to-sample noise) stays within the wobble
    ``amplitude_tolerance``: the steady θ is the window mean, with the window standard
    deviation. A window without a trend whose θ varies slowly by more is ``undetermined``.

All angle tolerances are in rad, times in τ_κ. In code units the shear rate is γ = C_κ, so the
dimensionless tumbling period of docs/references.md is γT = C_κ · T.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from analysis.inclination import inclination_series, wrap_angle
from analysis.timeseries import (
    find_settled_window,
    fit_oscillation,
    fixed_frequency_amplitude,
    half_turn_period,
    linear_drift,
    unwrap_angle,
)
from analysis.variables import REGIME_CODES, REGIMES

__all__ = ["ClassifierSettings", "RegimeResult", "classify", "classify_series", "REGIMES"]


@dataclass(frozen=True)
class ClassifierSettings:
    """Thresholds of the regime classification (module docstring); angles in rad, times in τ_κ.

    min_samples : fewer time samples than this: undetermined.
    settle_fraction : the candidate settled window is this last fraction of the run.
    drift_tolerance : largest drift of θ across a tank-treading window (0.5°).
    amplitude_tolerance : smaller oscillations of θ count as tank-treading wobble (0.5°).
    min_r_squared : variance fraction a periodic fit (fundamental and overtones) must explain to be
        an oscillation.
    min_periods : oscillation periods needed inside the window to call it swinging.
    amplitude_stationarity : largest relative change of the amplitude between window halves.
    energy_rate_tolerance : largest |dE_b/dt|/E_b (1/τ_κ) of a settled equilibrium shape.
    flow_threshold : capillary numbers at or below this mean "no flow".
    """

    min_samples: int = 20
    settle_fraction: float = 0.5
    drift_tolerance: float = math.radians(0.5)
    amplitude_tolerance: float = math.radians(0.5)
    min_r_squared: float = 0.5
    min_periods: float = 2.0
    amplitude_stationarity: float = 0.2
    energy_rate_tolerance: float = 2e-3
    flow_threshold: float = 1e-12


@dataclass(frozen=True)
class RegimeResult:
    """Regime of one run and the quantities that describe it (NaN where they do not apply).

    inclination_angle, inclination_angle_std : steady θ and its scatter (rad), tank-treading only.
    mean_angle : mean θ over the settled window (rad), tank-treading and swinging.
    tumbling_period : time per half-turn (τ_κ).
    oscillation_amplitude, oscillation_period : of θ (rad, τ_κ), swinging only.
    shape_oscillation_amplitude, shape_oscillation_period : of the longest semi-axis (R, τ_κ).
    settled_start_time : start of the window the result is computed on (τ_κ).
    energy_rate : |dE_b/dt|/E_b at the end of the run (1/τ_κ), when computed.
    """

    regime: str
    reason: str
    inclination_angle: float = math.nan
    inclination_angle_std: float = math.nan
    mean_angle: float = math.nan
    tumbling_period: float = math.nan
    oscillation_amplitude: float = math.nan
    oscillation_period: float = math.nan
    shape_oscillation_amplitude: float = math.nan
    shape_oscillation_period: float = math.nan
    settled_start_time: float = math.nan
    energy_rate: float = math.nan
    extra: dict = field(default_factory=dict)

    @property
    def code(self) -> int:
        """The int8 code of the regime (position in :data:`analysis.variables.REGIMES`)."""
        return REGIME_CODES[self.regime]


def _energy_rate(time, energy) -> float:
    """Return |dE/dt|/|E| (1/τ_κ) from a line through the last quarter of the series."""
    t = np.asarray(time, dtype=float)
    e = np.asarray(energy, dtype=float)
    ok = np.isfinite(t) & np.isfinite(e)
    t, e = t[ok], e[ok]
    if t.size < 4:
        return math.nan
    start = int(np.searchsorted(t, t[-1] - 0.25 * (t[-1] - t[0])))
    start = min(start, t.size - 3)
    _, _, slope = linear_drift(t[start:], e[start:])
    return abs(slope) / max(abs(float(e[-1])), 1e-300)


def _classify_equilibrium(time, energy, settings) -> RegimeResult:
    if energy is None:
        return RegimeResult("undetermined", "no flow, but no bending-energy series to tell "
                            "whether the shape has settled")
    rate = _energy_rate(time, energy)
    if not np.isfinite(rate):
        return RegimeResult("undetermined", "no flow, but too few finite bending-energy samples "
                            "to tell whether the shape has settled")
    if rate > settings.energy_rate_tolerance:
        return RegimeResult(
            "undetermined",
            f"no flow, but the bending energy still changes at |dE/dt|/E = {rate:.2g} per tau_kappa "
            f"(> {settings.energy_rate_tolerance:g}) over the last quarter: still relaxing",
            energy_rate=rate,
        )
    return RegimeResult(
        "equilibrium",
        f"no flow; shape settled (|dE/dt|/E = {rate:.2g} per tau_kappa over the last quarter)",
        energy_rate=rate,
    )


def _shape_oscillation(t, semi_axes, guess_period):
    """Fit the oscillation of the longest semi-axis; (amplitude, period) or NaNs."""
    if semi_axes is None:
        return math.nan, math.nan
    a1 = np.asarray(semi_axes, dtype=float)[:, 0]
    ok = np.isfinite(a1)
    if ok.sum() < 8:
        return math.nan, math.nan
    fit = fit_oscillation(t[ok], a1[ok])
    if fit is None or fit.r_squared < 0.5:
        # no clear oscillation of its own: report the component at the angle's period
        return fixed_frequency_amplitude(t[ok], a1[ok], guess_period), guess_period
    return fit.amplitude, fit.period


def classify_series(
    time,
    theta,
    capillary_number: float,
    semi_axes=None,
    bending_energy=None,
    status: str = "completed",
    failure_reason: str = "",
    settings: ClassifierSettings | None = None,
) -> RegimeResult:
    """Classify a run from its time series (module docstring).

    Parameters
    ----------
    time : sample times (τ_κ), increasing.
    theta : inclination angle θ(t) in rad, wrapped or unwrapped (it is unwrapped here).
    capillary_number : C_κ; ≤ ``settings.flow_threshold`` means no flow.
    semi_axes : optional (time, 3) principal semi-axes (R), descending.
    bending_energy : optional E_b(t) (κ), needed to call a no-flow run settled.
    status : the run file's ``status`` attribute.
    failure_reason : the run file's ``failure_reason``, used when status is ``failed``.
    """
    settings = settings or ClassifierSettings()
    if status == "failed":
        return RegimeResult("failed", failure_reason or "run status is 'failed' (no reason given)")
    if status not in {"completed", "running"}:
        return RegimeResult("failed", f"unknown run status {status!r}")
    t = np.asarray(time, dtype=float)
    if status == "running":
        return RegimeResult("undetermined", "run did not finish (status 'running'): the file "
                            f"holds {t.size} samples up to t = {t[-1] if t.size else 0:.4g}")
    if t.size < settings.min_samples:
        return RegimeResult("undetermined", f"too short: {t.size} time samples "
                            f"(need {settings.min_samples})")
    if capillary_number <= settings.flow_threshold:
        return _classify_equilibrium(t, bending_energy, settings)

    u = unwrap_angle(np.asarray(theta, dtype=float))
    ok = np.isfinite(t) & np.isfinite(u)
    if ok.sum() < settings.min_samples:
        return RegimeResult("undetermined", f"too short: {int(ok.sum())} finite inclination-angle "
                            f"samples (need {settings.min_samples})")
    t, u = t[ok], u[ok]
    axes = None if semi_axes is None else np.asarray(semi_axes, dtype=float)[ok]

    # candidate window: the last settle_fraction of the run
    t_start = t[-1] - settings.settle_fraction * (t[-1] - t[0])
    w = t >= t_start
    tw, uw = t[w], u[w]
    if tw.size < settings.min_samples:
        return RegimeResult("undetermined", f"too short: the settled window t >= {t_start:.4g} "
                            f"holds {tw.size} samples (need {settings.min_samples})")

    # tumbling: at least one half-turn after the transient
    period, turns = half_turn_period(tw, uw)
    if turns >= 1:
        direction = "decreasing" if uw[-1] < uw[0] else "increasing (against the shear!)"
        return RegimeResult(
            "tumbling",
            f"unwrapped theta {direction} through {turns} half-turn(s) in t >= {tw[0]:.4g}; "
            f"period {period:.4g} tau_kappa (gamma T = {capillary_number * period:.4g})",
            tumbling_period=period,
            settled_start_time=float(tw[0]),
        )

    # bounded: a coherent oscillation (swinging) or a steady angle (tank-treading)
    fit = fit_oscillation(tw, uw)
    oscillating = (
        fit is not None
        and fit.n_periods >= 1.0  # less than one cycle is a trend, not evidence of oscillation
        and fit.harmonic_r_squared >= settings.min_r_squared
        and fit.amplitude > settings.amplitude_tolerance
    )
    if oscillating:
        if fit.n_periods < settings.min_periods:
            return RegimeResult(
                "undetermined",
                f"theta oscillates (amplitude {math.degrees(fit.amplitude):.3g} deg, period "
                f"{fit.period:.4g}) but the settled window t >= {tw[0]:.4g} covers only "
                f"{fit.n_periods:.2g} periods (need {settings.min_periods:g}): run longer",
                settled_start_time=float(tw[0]),
            )
        half = tw.size // 2
        a_first = fixed_frequency_amplitude(tw[:half], uw[:half], fit.period)
        a_second = fixed_frequency_amplitude(tw[half:], uw[half:], fit.period)
        # the swing's extent too: a swing whose extremes grow while it sharpens can keep its
        # fundamental harmonic (the tip of a vesicle about to tumble)
        r_first = 0.5 * float(np.ptp(uw[:half]))
        r_second = 0.5 * float(np.ptp(uw[half:]))
        change = max(abs(a_second - a_first) / fit.amplitude,
                     abs(r_second - r_first) / (0.5 * (r_first + r_second)))
        if change > settings.amplitude_stationarity:
            return RegimeResult(
                "undetermined",
                f"theta oscillates with period {fit.period:.4g} but the amplitude changes from "
                f"{math.degrees(a_first):.3g} to {math.degrees(a_second):.3g} deg (half its range "
                f"from {math.degrees(r_first):.3g} to {math.degrees(r_second):.3g} deg) across "
                f"the settled window: not yet stationary, run longer",
                settled_start_time=float(tw[0]),
            )
        shape_amp, shape_period = _shape_oscillation(tw, None if axes is None else axes[w],
                                                     fit.period)
        return RegimeResult(
            "vacillating_breathing",
            f"theta oscillates about {math.degrees(wrap_angle(fit.mean)):.3g} deg with amplitude "
            f"{math.degrees(fit.amplitude):.3g} deg and period {fit.period:.4g} tau_kappa "
            f"({fit.n_periods:.3g} periods, R^2 = {fit.harmonic_r_squared:.2f} with its "
            f"overtones), no full turn",
            mean_angle=float(wrap_angle(fit.mean)),
            oscillation_amplitude=fit.amplitude,
            oscillation_period=fit.period,
            shape_oscillation_amplitude=shape_amp,
            shape_oscillation_period=shape_period,
            settled_start_time=float(tw[0]),
        )

    window = find_settled_window(t, u, drift_tolerance=settings.drift_tolerance,
                                 fraction=settings.settle_fraction,
                                 min_samples=settings.min_samples)
    if not window.settled:
        hint = ""
        change = float(uw[-1] - uw[0])
        if change < -math.pi / 4:
            hint = (f" (theta fell by {math.degrees(-change):.3g} deg over t >= {tw[0]:.4g} "
                    "without a full half-turn: possibly tumbling)")
        return RegimeResult(
            "undetermined",
            f"theta has not settled: {window.reason}{hint}; run longer",
            settled_start_time=window.start_time,
        )
    sample = u[window.start_index:]
    mean = float(wrap_angle(sample.mean()))
    std = float(sample.std(ddof=1))
    # the spread beyond sample-to-sample noise (white noise of variance s² adds 2s² to the
    # mean squared difference of successive samples; a slow swing adds almost nothing)
    noise_variance = 0.5 * float(np.mean(np.diff(sample) ** 2))
    systematic = math.sqrt(max(0.0, std * std - noise_variance))
    if systematic > settings.amplitude_tolerance:
        # no trend, but no steady angle either: an oscillation too irregular, or with too few
        # periods in the window, for the periodic fit above
        return RegimeResult(
            "undetermined",
            f"theta has no trend over t >= {window.start_time:.4g} but varies slowly by "
            f"{math.degrees(systematic):.2g} deg (std beyond the noise), more than a steady angle's wobble "
            f"({math.degrees(settings.amplitude_tolerance):.2g} deg) and not a coherent "
            f"oscillation; run longer",
            settled_start_time=window.start_time,
        )
    return RegimeResult(
        "tank_treading",
        f"theta settled at {math.degrees(mean):.4g} deg (std {math.degrees(std):.2g} deg) over "
        f"t >= {window.start_time:.4g}; drift {math.degrees(window.drift):.2g} deg",
        inclination_angle=mean,
        inclination_angle_std=std,
        mean_angle=mean,
        settled_start_time=window.start_time,
    )


def classify(ds: xr.Dataset, settings: ClassifierSettings | None = None) -> RegimeResult:
    """Classify one run file (opened by :func:`analysis.runfile.open_run`) into a regime."""
    status = str(ds.attrs.get("status", "completed"))
    reason = str(ds.attrs.get("failure_reason", ""))
    if status == "failed":
        return classify_series([], [], 0.0, status=status, failure_reason=reason)
    capillary = float(_parameter(ds, "capillary_number"))
    if "time" not in ds.dims or ds.sizes["time"] == 0:
        return classify_series([], [], capillary, status=status, settings=settings)
    theta = inclination_series(ds) if capillary > 0 else None
    time = np.asarray(ds["time"].values, dtype=float)
    theta_values = np.full(time.shape, np.nan) if theta is None else theta.values
    semi_axes = ds["semi_axes"].transpose("time", "axis").values if "semi_axes" in ds else None
    energy = ds["bending_energy"].values if "bending_energy" in ds else None
    return classify_series(
        time,
        theta_values,
        capillary,
        semi_axes=semi_axes,
        bending_energy=energy,
        status=status,
        failure_reason=reason,
        settings=settings,
    )


def _parameter(ds: xr.Dataset, name: str):
    """Return a sweep parameter from the scalar coordinate, else the global attribute."""
    if name in ds.coords:
        return ds[name].values.item()
    if name in ds.attrs:
        return ds.attrs[name]
    raise ValueError(f"run file: no '{name}' coordinate or attribute")
