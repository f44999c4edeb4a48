"""Sharp-interface limit ε → 0 by low-order polynomial fits (Sec. V of Biben, Kassner & Misbah 2005).

The phase-field model reproduces the sharp-interface equations up to corrections of order ε to ε²
(docs/references.md, section 2), so a measured quantity q(ε) is fitted by a polynomial of low degree in ε
and the intercept q(0) is reported.

Degree selection (``degree=None``): linear when there are 3 or 4 distinct ε (a straight line with at
least one degree of freedom left to judge the fit); with 5 or more, quadratic only when an F-test of
the quadratic against the linear fit is significant at the 5 % level; with 2 points, the line through
them (no error estimate). A degree given explicitly is used as is.

Error estimate: the standard error of the intercept from the least-squares covariance,
σ_0 = s √((XᵀX)⁻¹)₀₀ with s² = RSS/(n − p) (n points, p = degree + 1 coefficients); NaN when n = p.
``model_spread`` is |q(0)| of this fit minus that of the next higher degree, where that one is
determined: a measure of how much the answer depends on the fit law.

Conditioning: the extrapolated value is a linear combination of the data, q(0) = Σ w_i q_i; the
*noise amplification* √(Σ w_i²) (= √((XᵀX)⁻¹)₀₀ for unit weights) says how much noise in the data is
magnified at ε = 0. A fit is flagged ill-conditioned when the amplification exceeds
``max_amplification`` (default 10), when the condition number of the scaled design matrix exceeds
1e8, or when there are fewer distinct ε than coefficients.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from itertools import product

import numpy as np
import xarray as xr
from scipy import stats

from analysis.sweep import gridded

__all__ = [
    "ExtrapolationResult",
    "fit_sharp_interface_limit",
    "extrapolate_sweep",
    "plot_extrapolation",
    "EXTRAPOLATION_AXIS",
]

log = logging.getLogger(__name__)

#: The sweep axis along which the sharp-interface limit is taken.
EXTRAPOLATION_AXIS = "interface_width"

_MAX_CONDITION = 1e8


@dataclass(frozen=True)
class ExtrapolationResult:
    """Outcome of one ε → 0 fit.

    Attributes
    ----------
    value : q(0), units of the data.
    error : standard error of q(0) (NaN with no degree of freedom left).
    residual : root-mean-square residual of the fit, units of the data.
    degree : polynomial degree used (−1 when no fit was possible).
    ill_conditioned : whether the fit is flagged (see module docstring); ``reason`` says why.
    amplification : noise amplification √((XᵀX)⁻¹)₀₀ of the intercept.
    condition_number : 2-norm condition number of the design matrix in ε/ε_max.
    n_points : number of finite data points used.
    coefficients : polynomial coefficients, lowest order first (q = Σ c_k ε^k).
    model_spread : |q(0) − q(0) of the next higher degree| (NaN if undetermined).
    reason : empty when the fit is sound, otherwise a sentence.
    """

    value: float
    error: float
    residual: float
    degree: int
    ill_conditioned: bool
    amplification: float
    condition_number: float
    n_points: int
    coefficients: tuple[float, ...] = field(default_factory=tuple)
    model_spread: float = math.nan
    reason: str = ""

    def evaluate(self, eps) -> np.ndarray:
        """Return the fitted polynomial at ε (array-like, R)."""
        if self.degree < 0:
            return np.full(np.shape(eps), np.nan)
        return np.polynomial.polynomial.polyval(np.asarray(eps, dtype=float), self.coefficients)


def _failed(n_points: int, reason: str) -> ExtrapolationResult:
    return ExtrapolationResult(
        value=math.nan,
        error=math.nan,
        residual=math.nan,
        degree=-1,
        ill_conditioned=True,
        amplification=math.nan,
        condition_number=math.nan,
        n_points=n_points,
        reason=reason,
    )


def _least_squares(eps, values, sigma, degree):
    """Weighted polynomial least squares in the scaled variable ε/ε_max.

    Returns (coefficients in ε, covariance factor (XᵀWX)⁻¹₀₀, residuals, condition number).
    """
    scale = float(np.max(np.abs(eps)))
    x = eps / scale
    design = np.vander(x, degree + 1, increasing=True)
    weights = 1.0 / sigma
    a = design * weights[:, None]
    b = values * weights
    coef_scaled, *_ = np.linalg.lstsq(a, b, rcond=None)
    condition = float(np.linalg.cond(a))
    inverse = np.linalg.pinv(a.T @ a)
    coefficients = coef_scaled / scale ** np.arange(degree + 1)
    residuals = values - design @ coef_scaled
    return coefficients, float(inverse[0, 0]), residuals, condition


def _choose_degree(eps, values, sigma) -> int:
    n_distinct = np.unique(eps).size
    if n_distinct <= 4:
        return 1
    _, _, res1, _ = _least_squares(eps, values, sigma, 1)
    _, _, res2, _ = _least_squares(eps, values, sigma, 2)
    rss1 = float(np.sum((res1 / sigma) ** 2))
    rss2 = float(np.sum((res2 / sigma) ** 2))
    scale = float(np.sum((values / sigma) ** 2)) + 1e-300
    if rss1 <= 1e-24 * scale:
        return 1  # exactly linear to rounding
    if rss2 <= 1e-24 * scale:
        return 2
    dof = eps.size - 3
    f_stat = (rss1 - rss2) / (rss2 / dof)
    return 2 if stats.f.sf(f_stat, 1, dof) < 0.05 else 1


def fit_sharp_interface_limit(
    eps,
    values,
    degree: int | None = None,
    errors=None,
    max_amplification: float = 10.0,
) -> ExtrapolationResult:
    """Fit q(ε) by a polynomial of low degree and return the extrapolation to ε = 0.

    Parameters
    ----------
    eps : interface widths ε (R), > 0.
    values : the measured quantity at each ε (any units); NaN entries are ignored.
    degree : polynomial degree; None chooses it (module docstring).
    errors : optional 1-σ uncertainties of ``values`` (same units); used as weights and as the
        absolute noise level (then the error of q(0) is σ-propagated, not residual-based).
    max_amplification : flag the fit when the noise amplification at ε = 0 exceeds this.

    Returns
    -------
    ExtrapolationResult; never raises for too few points (value NaN, ``reason`` says why).
    """
    eps = np.asarray(eps, dtype=float).ravel()
    values = np.asarray(values, dtype=float).ravel()
    if eps.shape != values.shape:
        raise ValueError(f"eps and values: shapes differ ({eps.shape} vs {values.shape})")
    sigma = np.ones_like(values) if errors is None else np.asarray(errors, dtype=float).ravel()
    if sigma.shape != values.shape:
        raise ValueError(f"errors: shape {sigma.shape} differs from values {values.shape}")
    if np.any(eps[np.isfinite(eps)] <= 0.0):
        raise ValueError(f"eps = {eps.tolist()}: interface widths must be > 0")
    ok = np.isfinite(eps) & np.isfinite(values) & np.isfinite(sigma) & (sigma > 0)
    eps, values, sigma = eps[ok], values[ok], sigma[ok]
    n = eps.size
    n_distinct = np.unique(eps).size
    if n_distinct < 2:
        return _failed(n, f"need at least 2 distinct interface widths with data, have {n_distinct}")
    if degree is None:
        degree = _choose_degree(eps, values, sigma)
    degree = int(degree)
    if degree < 0:
        raise ValueError(f"degree = {degree}: must be >= 0")
    if n_distinct < degree + 1:
        return _failed(
            n, f"degree {degree} needs {degree + 1} distinct interface widths, have {n_distinct}"
        )

    coefficients, inv00, residuals, condition = _least_squares(eps, values, sigma, degree)
    dof = n - (degree + 1)
    # Noise amplification for unit weights: how much a unit error per point grows at ε = 0.
    _, inv00_unit, _, _ = _least_squares(eps, values, np.ones_like(values), degree)
    amplification = math.sqrt(inv00_unit)
    if errors is not None:
        error = math.sqrt(inv00)
    elif dof > 0:
        s2 = float(np.sum(residuals**2)) / dof
        error = math.sqrt(s2 * inv00)
    else:
        error = math.nan
    rms = float(np.sqrt(np.mean(residuals**2)))

    spread = math.nan
    if n_distinct >= degree + 2:
        higher, *_ = _least_squares(eps, values, sigma, degree + 1)
        spread = abs(float(higher[0]) - float(coefficients[0]))

    reasons = []
    if amplification > max_amplification:
        reasons.append(
            f"noise amplification at eps = 0 is {amplification:.3g} (> {max_amplification:g}): "
            f"the interface widths {np.unique(eps).tolist()} are too close together or too far "
            "from 0"
        )
    if condition > _MAX_CONDITION:
        reasons.append(f"design-matrix condition number {condition:.3g} > {_MAX_CONDITION:.0e}")
    if dof == 0:
        reasons.append("no degree of freedom left: no error estimate")
    ill = amplification > max_amplification or condition > _MAX_CONDITION
    return ExtrapolationResult(
        value=float(coefficients[0]),
        error=error,
        residual=rms,
        degree=degree,
        ill_conditioned=bool(ill),
        amplification=amplification,
        condition_number=condition,
        n_points=n,
        coefficients=tuple(float(c) for c in coefficients),
        model_spread=spread,
        reason="; ".join(reasons),
    )


# --------------------------------------------------------------------------- sweeps


def _other_dims(da: xr.DataArray) -> list[str]:
    return [d for d in da.dims if d != EXTRAPOLATION_AXIS]


def extrapolate_sweep(
    sweep_ds: xr.Dataset,
    variables=("inclination_angle", "final_bending_energy"),
    degree: int | None = None,
) -> xr.Dataset:
    """Extrapolate each variable to ε = 0 at every point of the other sweep axes.

    Parameters
    ----------
    sweep_ds : the sweep dataset along ``run`` (analysis.sweep; fitted on its grid,
        :func:`analysis.sweep.gridded`), or a grid, with ≥ 2 values of ``interface_width``.
    variables : names of the variables to extrapolate. Points where a variable is NaN (e.g. the
        inclination angle of a tumbling run) are left out of that fit.
    degree : polynomial degree, None for the automatic choice of :func:`fit_sharp_interface_limit`.

    Returns
    -------
    Dataset over the remaining sweep axes with, per variable ``v``: ``v`` (the ε = 0 value),
    ``v_error``, ``v_residual``, ``v_degree``, ``v_points``, ``v_ill_conditioned`` (bool) and
    ``v_fit_reason`` (string).
    """
    sweep_ds = gridded(sweep_ds)
    if EXTRAPOLATION_AXIS not in sweep_ds.dims:
        raise ValueError(f"sweep dataset: no '{EXTRAPOLATION_AXIS}' dimension to extrapolate along")
    n_eps = sweep_ds.sizes[EXTRAPOLATION_AXIS]
    if n_eps < 2:
        raise ValueError(
            f"{EXTRAPOLATION_AXIS}: only {n_eps} value(s) in the sweep; ε → 0 needs at least 2"
        )
    eps = np.asarray(sweep_ds[EXTRAPOLATION_AXIS].values, dtype=float)
    out = {}
    for name in variables:
        if name not in sweep_ds:
            raise ValueError(f"variables: {name!r} is not in the sweep dataset")
        da = sweep_ds[name].load()
        dims = _other_dims(da)
        da = da.transpose(*dims, EXTRAPOLATION_AXIS)
        shape = tuple(da.sizes[d] for d in dims)
        fields = {
            "": np.full(shape, np.nan),
            "_error": np.full(shape, np.nan),
            "_residual": np.full(shape, np.nan),
            "_degree": np.full(shape, -1, dtype=np.int8),
            "_points": np.zeros(shape, dtype=np.int16),
            "_ill_conditioned": np.zeros(shape, dtype=bool),
            "_fit_reason": np.full(shape, "", dtype=object),
        }
        values = np.asarray(da.values, dtype=float)
        for index in product(*(range(s) for s in shape)):
            fit = fit_sharp_interface_limit(eps, values[index], degree=degree)
            fields[""][index] = fit.value
            fields["_error"][index] = fit.error
            fields["_residual"][index] = fit.residual
            fields["_degree"][index] = fit.degree
            fields["_points"][index] = fit.n_points
            fields["_ill_conditioned"][index] = fit.ill_conditioned
            fields["_fit_reason"][index] = fit.reason
        units = da.attrs.get("units", "1")
        long_name = da.attrs.get("long_name", name.replace("_", " "))
        descriptions = {
            "": (f"{long_name}, extrapolated to interface_width = 0", units),
            "_error": (f"standard error of the extrapolated {long_name}", units),
            "_residual": (f"rms residual of the interface_width fit of {long_name}", units),
            "_degree": ("degree of the polynomial fit in interface_width", "1"),
            "_points": ("number of interface widths with data", "1"),
            "_ill_conditioned": ("extrapolation flagged ill-conditioned", "1"),
            "_fit_reason": ("why the extrapolation is flagged (empty if sound)", ""),
        }
        for suffix, array in fields.items():
            text, unit = descriptions[suffix]
            attrs = {"long_name": text}
            if unit:
                attrs["units"] = unit
            if suffix == "" and "symbol" in da.attrs:
                attrs["symbol"] = da.attrs["symbol"]
            out[name + suffix] = xr.DataArray(
                array, dims=dims, coords={d: da[d] for d in dims}, attrs=attrs
            )
    result = xr.Dataset(out)
    result.attrs["extrapolated_along"] = EXTRAPOLATION_AXIS
    result.attrs["interface_widths"] = eps.tolist()
    return result


def plot_extrapolation(
    sweep_ds: xr.Dataset,
    path_stem,
    variables=("inclination_angle", "final_bending_energy"),
    max_curves: int = 12,
) -> list:
    """Plot each variable against ε with its polynomial fit and the ε = 0 value (± error).

    One panel per variable, one curve per point of the other sweep axes that has ≥ 2 finite values
    (at most ``max_curves``, the rest are noted in the log). Angles are shown in degrees.
    Writes ``path_stem.png`` and ``path_stem.svg``; returns their paths. ``sweep_ds``: the sweep
    dataset along ``run`` (drawn on its grid) or a grid.
    """
    from analysis import plotting

    sweep_ds = gridded(sweep_ds)
    present = [v for v in variables if v in sweep_ds]
    if not present:
        raise ValueError(f"variables: none of {list(variables)} is in the sweep dataset")
    if EXTRAPOLATION_AXIS not in sweep_ds.dims or sweep_ds.sizes[EXTRAPOLATION_AXIS] < 2:
        raise ValueError(f"{EXTRAPOLATION_AXIS}: the sweep needs at least 2 values to extrapolate")
    eps = np.asarray(sweep_ds[EXTRAPOLATION_AXIS].values, dtype=float)
    fig, axes = plotting.new_figure(ncols=len(present), width_per_panel=4.6)
    eps_line = np.linspace(0.0, float(eps.max()) * 1.05, 100)
    for ax, name in zip(axes, present, strict=True):
        da = sweep_ds[name].load()
        dims = _other_dims(da)
        da = da.transpose(*dims, EXTRAPOLATION_AXIS)
        factor = plotting.display_factor(da)
        drawn = 0
        skipped = 0
        for index in product(*(range(da.sizes[d]) for d in dims)):
            y = np.asarray(da.values[index], dtype=float)
            if np.isfinite(y).sum() < 2:
                continue
            if drawn >= max_curves:
                skipped += 1
                continue
            fit = fit_sharp_interface_limit(eps, y)
            label = ", ".join(
                f"{plotting.symbol(sweep_ds[d])}={float(da[d].values[i]):g}"
                for d, i in zip(dims, index, strict=True)
            )
            line = ax.plot(eps, y * factor, "o", label=label)[0]
            ax.plot(eps_line, fit.evaluate(eps_line) * factor, "-", color=line.get_color(), lw=1)
            err = fit.error * factor if np.isfinite(fit.error) else 0.0
            ax.errorbar(
                [0.0],
                [fit.value * factor],
                yerr=[err],
                fmt="s" if not fit.ill_conditioned else "x",
                color=line.get_color(),
                capsize=3,
            )
            drawn += 1
        if skipped:
            log.info("plot_extrapolation: %s: %d more curves not drawn", name, skipped)
        if drawn == 0:
            ax.text(0.5, 0.5, "no point with 2 or more\nfinite values", ha="center",
                    va="center", transform=ax.transAxes)
        ax.set_xlabel(plotting.axis_label(sweep_ds[EXTRAPOLATION_AXIS]))
        ax.set_ylabel(plotting.axis_label(da))
        ax.set_xlim(left=-0.02 * float(eps.max()))
        if drawn:
            ax.legend(fontsize="x-small", title="ε = 0: squares (x: ill-conditioned)",
                      title_fontsize="x-small")
    fig.suptitle("Sharp-interface limit ε → 0")
    return plotting.save_figure(fig, path_stem)
