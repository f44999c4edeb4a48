"""Time-series tools: settled windows, drift, oscillation fits, half-turn periods.

The settled window
------------------
A quantity is judged only on its *settled window*, never on the transient:

1. The candidate window is the last ``fraction`` (default one half) of the run's duration.
2. An initial transient left inside the candidate is cut by the MSER-5 rule (White, Simulation 69,
   323 (1997); Hoad, Robinson & Davies, J. Oper. Res. Soc. 61, 1389 (2010)): batch means of 5
   samples Y_j, truncation d* = argmin_d Σ_{j>d} (Y_j − Ȳ_d)² / (n_b − d)², searched over the first
   half of the candidate. If d* lands at the end of that search range the series is still relaxing
   and there is no settled window. A candidate whose whole range (max − min) is within
   ``drift_tolerance`` has no transient left to cut and is kept whole: MSER was made for noisy
   output, and on the smooth, noise-free approach of a simulation (θ∞ − A e^(−t/T)) it puts d* at
   the end of its search range however small A has become. When that truncation reaches its
   limit, the last half of the candidate (by default the last quarter of the run) is tried the
   same way, whole or not at all: a run that its solver stopped once θ had settled (an
   exponential approach whose tail is flat, but whose last half still holds the end of the
   approach) is settled there if that window moves by no more than ``drift_tolerance``.
3. The remaining window is checked for drift: the least-squares line through it changes by
   |slope| × duration, which must not exceed ``drift_tolerance`` plus three standard errors of that
   change (so that noise alone does not reject a settled series).

Oscillations
------------
:func:`fit_oscillation` fits q(t) = c0 + c1 (t − t̄) + a cos ωt + b sin ωt by linear least squares
at each trial ω (variable projection), starting from the peak of the zero-padded, Hann-windowed
periodogram and refining ω by a bounded 1-D minimisation of the residual. The amplitude
√(a² + b²) is that of the fundamental harmonic; R² is the variance fraction it explains beyond the
linear trend, and separates a coherent oscillation (R² near 1) from noise (R² ~ 2 ln n / n).
``harmonic_r_squared`` is the same fraction for the fundamental with its overtones up to
:data:`OSCILLATION_HARMONICS` at the fitted ω: a periodic series far from a sinusoid (a slow
swing with a quick return, whose fundamental explains about 0.4) is as coherent to it as a
sinusoid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

__all__ = [
    "SettledWindow",
    "OscillationFit",
    "mser_truncation",
    "find_settled_window",
    "linear_drift",
    "fit_oscillation",
    "fixed_frequency_amplitude",
    "half_turn_period",
    "unwrap_angle",
]


@dataclass(frozen=True)
class SettledWindow:
    """A settled window [start_index, end) of a time series, or why there is none.

    ``settled`` is False when the series is still relaxing or drifting; ``start_index`` and
    ``start_time`` then describe the best candidate and ``reason`` says what failed.
    ``drift`` is the change of the fitted line across the window (units of the data).
    """

    start_index: int
    start_time: float
    settled: bool
    drift: float
    drift_error: float
    reason: str = ""


@dataclass(frozen=True)
class OscillationFit:
    """Least-squares fit of a sinusoid plus linear trend (see module docstring).

    amplitude: units of the data; period: units of time; n_periods: window duration / period.
    """

    amplitude: float
    period: float
    phase: float
    mean: float
    slope: float
    r_squared: float
    n_periods: float
    residual_std: float
    harmonic_r_squared: float = math.nan


def unwrap_angle(theta, period: float = math.pi) -> np.ndarray:
    """Return an angle series made continuous by removing jumps of ``period`` (π for θ).

    θ of a director (a head-tail symmetric long axis) is defined modulo π; a jump larger than π/2
    between consecutive samples is read as a wrap. Samples must follow the rotation closely enough
    that the true change per sample stays below π/2.
    """
    theta = np.asarray(theta, dtype=float)
    out = np.array(theta, copy=True)
    ok = np.isfinite(theta)
    if ok.sum() > 1:
        out[ok] = np.unwrap(theta[ok], period=period)
    return out


def mser_truncation(values, batch: int = 5, max_fraction: float = 0.5) -> tuple[int, bool]:
    """Return (truncation index, hit_limit) by the MSER-``batch`` rule (module docstring).

    ``hit_limit`` is True when the optimum lies at the end of the searched range (the first
    ``max_fraction`` of the batches): the transient has not ended.
    """
    x = np.asarray(values, dtype=float)
    n_batches = x.size // batch
    if n_batches < 4:
        return 0, False
    y = x[: n_batches * batch].reshape(n_batches, batch).mean(axis=1)
    d_max = max(1, int(max_fraction * n_batches))
    # suffix sums give every truncated mean and variance in O(n)
    rev = y[::-1]
    count = np.arange(1, n_batches + 1)
    s1 = np.cumsum(rev)[::-1]
    s2 = np.cumsum(rev**2)[::-1]
    m = count[::-1]
    stat = (s2 - s1**2 / m) / m**2
    d_best = int(np.argmin(stat[: d_max + 1]))
    hit = d_best >= d_max - 1 and d_max >= 3
    return d_best * batch, hit


def linear_drift(time, values) -> tuple[float, float, float]:
    """Return (change across the window, its standard error, slope) of the least-squares line."""
    t = np.asarray(time, dtype=float)
    y = np.asarray(values, dtype=float)
    if t.size < 3:
        return math.nan, math.nan, math.nan
    tc = t - t.mean()
    sxx = float(tc @ tc)
    if sxx <= 0.0:
        return math.nan, math.nan, math.nan
    slope = float(tc @ (y - y.mean())) / sxx
    resid = y - y.mean() - slope * tc
    s2 = float(resid @ resid) / (t.size - 2)
    duration = float(t[-1] - t[0])
    return slope * duration, math.sqrt(s2 / sxx) * duration, slope


def find_settled_window(
    time,
    values,
    drift_tolerance: float,
    fraction: float = 0.5,
    min_samples: int = 10,
) -> SettledWindow:
    """Return the settled window of a series (module docstring: candidate, MSER-5, drift check).

    Parameters
    ----------
    time : sample times (τ_κ), increasing.
    values : the series (any units), e.g. the unwrapped inclination angle in rad.
    drift_tolerance : largest acceptable change of the trend across the window (units of values).
    fraction : candidate window = this last fraction of the duration.
    min_samples : fewer samples than this in the final window: not settled.
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(values, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    index_map = np.flatnonzero(ok)
    if t.size < min_samples:
        return SettledWindow(0, math.nan, False, math.nan, math.nan,
                             f"only {t.size} finite samples (need {min_samples})")
    t_candidate = t[-1] - fraction * (t[-1] - t[0])
    start = int(np.searchsorted(t, t_candidate, side="left"))
    if np.ptp(y[start:]) <= drift_tolerance:
        cut, hit_limit = 0, False  # nothing left to truncate (module docstring, step 2)
    else:
        cut, hit_limit = mser_truncation(y[start:])
    start += cut
    start_time = float(t[start])
    n_window = t.size - start
    if hit_limit:
        tail = int(np.searchsorted(t, t[-1] - 0.5 * fraction * (t[-1] - t[0]), side="left"))
        if t.size - tail >= min_samples and np.ptp(y[tail:]) <= drift_tolerance:
            start, hit_limit = tail, False  # the flat tail of a finished approach (step 2)
            start_time = float(t[start])
            n_window = t.size - start
    if hit_limit:
        return SettledWindow(int(index_map[start]), start_time, False, math.nan, math.nan,
                             "still relaxing: the MSER-5 truncation reaches the middle of the "
                             f"candidate window (t >= {t_candidate:.4g})")
    if n_window < min_samples:
        return SettledWindow(int(index_map[start]), start_time, False, math.nan, math.nan,
                             f"settled window holds only {n_window} samples (need {min_samples})")
    drift, drift_error, _ = linear_drift(t[start:], y[start:])
    settled = abs(drift) <= drift_tolerance + 3.0 * drift_error
    reason = "" if settled else (
        f"drifts by {drift:.3g} (± {drift_error:.2g}) across the window t in "
        f"[{start_time:.4g}, {t[-1]:.4g}] (tolerance {drift_tolerance:.3g})"
    )
    return SettledWindow(int(index_map[start]), start_time, bool(settled), drift, drift_error,
                         reason)


def _uniform(time, values):
    """Resample onto a uniform grid (linear interpolation) when the sampling is irregular."""
    t = np.asarray(time, dtype=float)
    y = np.asarray(values, dtype=float)
    dt = np.diff(t)
    if dt.size and np.ptp(dt) <= 1e-6 * np.mean(dt):
        return t, y
    tu = np.linspace(t[0], t[-1], t.size)
    return tu, np.interp(tu, t, y)


#: harmonics of the fundamental (itself included) in ``OscillationFit.harmonic_r_squared``
OSCILLATION_HARMONICS = 3


def _projection(t, y, omega, harmonics: int = 1):
    waves = [f(k * omega * t) for k in range(1, harmonics + 1) for f in (np.cos, np.sin)]
    design = np.column_stack([np.ones_like(t), t] + waves)
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    return coef, float(resid @ resid)


def fit_oscillation(time, values, min_periods: float = 0.5) -> OscillationFit | None:
    """Fit the dominant oscillation of a series (module docstring); None if there are < 8 samples.

    Frequencies below ``min_periods`` cycles per window are not searched (they are trends).
    """
    t, y = _uniform(time, values)
    n = t.size
    if n < 8:
        return None
    duration = float(t[-1] - t[0])
    if duration <= 0.0:
        return None
    tc = t - t.mean()
    # remove the linear trend before looking for the spectral peak
    trend = np.polyfit(tc, y, 1)
    detrended = y - np.polyval(trend, tc)
    tss = float(detrended @ detrended)
    dt = duration / (n - 1)
    if tss <= 0.0:
        return OscillationFit(0.0, math.inf, 0.0, float(y.mean()), float(trend[0]), 0.0, 0.0, 0.0)
    pad = 16 * n
    spectrum = np.abs(np.fft.rfft(detrended * np.hanning(n), n=pad)) ** 2
    freqs = np.fft.rfftfreq(pad, d=dt)
    allowed = freqs >= min_periods / duration
    if not allowed.any():
        return None
    peak = int(np.flatnonzero(allowed)[np.argmax(spectrum[allowed])])
    f0 = float(freqs[peak])
    half_width = 1.0 / duration  # one Fourier bin of the unpadded window
    lo = max(min_periods / duration, f0 - half_width)
    hi = min(0.5 / dt, f0 + half_width)
    best = minimize_scalar(
        lambda f: _projection(tc, y, 2.0 * math.pi * f)[1],
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-6 * half_width},
    )
    freq = float(best.x)
    coef, rss = _projection(tc, y, 2.0 * math.pi * freq)
    amplitude = float(math.hypot(coef[2], coef[3]))
    r_squared = max(0.0, 1.0 - rss / tss)
    _coef, rss_harmonics = _projection(tc, y, 2.0 * math.pi * freq, OSCILLATION_HARMONICS)
    return OscillationFit(
        amplitude=amplitude,
        period=1.0 / freq,
        phase=float(math.atan2(-coef[3], coef[2])),
        mean=float(coef[0]),
        slope=float(coef[1]),
        r_squared=float(r_squared),
        n_periods=duration * freq,
        residual_std=math.sqrt(rss / max(1, n - 5)),
        harmonic_r_squared=float(max(0.0, 1.0 - rss_harmonics / tss)),
    )


def fixed_frequency_amplitude(time, values, period: float) -> float:
    """Return the amplitude of the sinusoid of the given period (plus trend) fitted to a series."""
    t = np.asarray(time, dtype=float)
    y = np.asarray(values, dtype=float)
    if t.size < 6:
        return math.nan
    coef, _ = _projection(t - t.mean(), y, 2.0 * math.pi / period)
    return float(math.hypot(coef[2], coef[3]))


def half_turn_period(time, theta_unwrapped) -> tuple[float, int]:
    """Return (mean time per half-turn Δθ = π, number of complete half-turns) of a rotating angle.

    The levels θ(t_0) − kπ (k = 1, 2, ...; in the direction of the net rotation) are located where
    the unwrapped angle first reaches them (linear interpolation between samples); the period is
    (t_K − t_0)/K over the K complete half-turns, which is exact for any non-uniform but periodic
    rotation such as Keller–Skalak tumbling. NaN and 0 when not even one half-turn is complete.
    """
    t = np.asarray(time, dtype=float)
    u = np.asarray(theta_unwrapped, dtype=float)
    if t.size < 2:
        return math.nan, 0
    direction = -1.0 if u[-1] < u[0] else 1.0
    progress = direction * (u - u[0])  # increasing overall, starts at 0
    n_turns = int(np.floor(np.max(progress) / math.pi))
    if n_turns < 1:
        return math.nan, 0
    crossing = t[0]
    for k in range(1, n_turns + 1):
        level = k * math.pi
        j = int(np.argmax(progress >= level))
        p0, p1 = progress[j - 1], progress[j]
        crossing = t[j - 1] + (level - p0) / (p1 - p0) * (t[j] - t[j - 1])
    return float((crossing - t[0]) / n_turns), n_turns
