"""Phase diagrams and angle curves of a sweep, with the closed-form theories overlaid.

Figures (each as PNG and SVG, headless):

* :func:`plot_regime_map` — regimes over two sweep axes (e.g. λ vs C_κ at fixed τ, λ vs τ at
  fixed C_κ), with the Keller–Skalak and small-deformation tumbling thresholds λ_c where λ is an
  axis (docs/references.md, section 4; analysis.theory).
* :func:`plot_angle` — the steady inclination angle (or another per-point quantity, e.g. the
  tumbling period) against one axis, one curve per value of the other axes, with the theory
  curves θ(λ) / θ(τ) of the prolate spheroid of the same reduced volume.
* :func:`make_all_figures` — every figure the swept axes allow, plus an overview that is always
  written.

Every function takes the sweep dataset along ``run`` (analysis.sweep) and draws on its grid
(:func:`analysis.sweep.gridded`); a dataset already on a grid (an extrapolated one) is used as is.

Selection rule: axes that are not plotted must have one value after applying ``fixed``
(``name=value``, nearest grid value within 1e-6 relative); ``interface_width`` defaults to its
finest (smallest) value, any other multi-valued axis left unfixed is an error naming the axis and
its values. A cell of the grid without a run is left empty: the figures draw and count runs only.
"""

from __future__ import annotations

import logging
import math
from itertools import combinations, product
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.ticker import MaxNLocator

from analysis import plotting, theory
from analysis.extrapolation import EXTRAPOLATION_AXIS, extrapolate_sweep, plot_extrapolation
from analysis.sweep import gridded, regime_names, sweep_axes
from analysis.variables import REGIMES, SWEEP_AXES

__all__ = ["plot_regime_map", "plot_angle", "plot_overview", "make_all_figures", "select_slice"]

log = logging.getLogger(__name__)

_Y_PREFERENCE = ("viscosity_ratio", "reduced_volume", "capillary_number", "interface_width")
_MAX_MAPS = 24
_MAX_SERIES = 12


def _axes_of(ds: xr.Dataset) -> list[str]:
    return [name for name in SWEEP_AXES if name in ds.dims]


def _nearest(ds: xr.Dataset, name: str, value) -> float:
    values = np.asarray(ds[name].values, dtype=float)
    if values.size == 0:
        raise ValueError(f"{name}: the sweep has no values")
    i = int(np.argmin(np.abs(values - float(value))))
    if not math.isclose(values[i], float(value), rel_tol=1e-6, abs_tol=1e-12):
        raise ValueError(
            f"{name} = {value}: not a value of the sweep (values: "
            f"{', '.join(f'{v:g}' for v in values)})"
        )
    return float(values[i])


def select_slice(ds: xr.Dataset, keep, fixed: dict, series_ok: bool = False):
    """Return (dataset over ``keep`` (+ series axes), {axis: value} of the fixed axes, series axes).

    See the module docstring for the rule. With ``series_ok`` the multi-valued axes that are
    neither kept nor fixed become series axes instead of an error.
    """
    keep = list(keep)
    ds = gridded(ds)
    axes = _axes_of(ds)
    for name in keep:
        if name not in axes:
            raise ValueError(f"{name}: not a sweep axis of the dataset (axes: {', '.join(axes)})")
    for name in fixed:
        if name not in axes:
            raise ValueError(f"{name}: not a sweep axis of the dataset (axes: {', '.join(axes)})")
        if name in keep:
            raise ValueError(f"{name}: cannot be both plotted and fixed")
    chosen = {name: _nearest(ds, name, value) for name, value in fixed.items()}
    series = []
    for name in axes:
        if name in keep or name in chosen:
            continue
        values = np.asarray(ds[name].values, dtype=float)
        if values.size == 1:
            chosen[name] = float(values[0])
        elif name == EXTRAPOLATION_AXIS:
            chosen[name] = float(values.min())
            log.info("%s not fixed: using the finest value %g", name, chosen[name])
        elif series_ok:
            series.append(name)
        else:
            raise ValueError(
                f"{name}: has {values.size} values ({', '.join(f'{v:g}' for v in values)}); "
                f"fix one, e.g. {name}={values[0]:g}"
            )
    sub = ds.sel({name: value for name, value in chosen.items()})
    return sub, chosen, series


def _title(chosen: dict, ds: xr.Dataset) -> str:
    return ", ".join(f"{plotting.symbol(ds[name])} = {value:g}" for name, value in chosen.items())


def _use_log(values) -> bool:
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return values.size > 1 and values.min() > 0 and values.max() / values.min() >= 10.0


def _value(ds: xr.Dataset, chosen: dict, name: str, index: dict):
    if name in index:
        return index[name]
    if name in chosen:
        return chosen[name]
    return None


def _critical_lines(ax, reduced_volume: float, orientation: str):
    """Draw λ_c (Keller–Skalak, small deformation) as lines across the axes."""
    draw = ax.axhline if orientation == "horizontal" else ax.axvline
    ks = theory.keller_skalak_prolate_critical_viscosity_ratio(reduced_volume)
    if np.isfinite(ks):
        draw(ks, color="k", ls="--", lw=1, label=r"$\lambda_c$ Keller–Skalak")
    sd = theory.small_deformation_critical_viscosity_ratio(reduced_volume)
    if np.isfinite(sd):
        draw(sd, color="k", ls=":", lw=1, label=r"$\lambda_c$ small deformation")


def plot_regime_map(sweep_ds: xr.Dataset, x: str, y: str, path_stem, **fixed) -> list:
    """Plot the regime of every run over two sweep axes (its grid cell); return the written paths.

    Parameters
    ----------
    sweep_ds : the sweep dataset (analysis.sweep), or its grid.
    x, y : the two sweep axes to plot (e.g. ``x="capillary_number", y="viscosity_ratio"``).
    path_stem : output path without extension (``.png`` and ``.svg`` are written).
    **fixed : values of the other multi-valued sweep axes, e.g. ``reduced_volume=0.9``.
    """
    if x == y:
        raise ValueError(f"x = y = {x!r}: need two different axes")
    sub, chosen, _ = select_slice(sweep_ds, [x, y], fixed)
    names = regime_names(sub).transpose(y, x).values
    xv = np.asarray(sub[x].values, dtype=float)
    yv = np.asarray(sub[y].values, dtype=float)
    xx, yy = np.meshgrid(xv, yv)
    fig, (ax,) = plotting.new_figure(width_per_panel=6.6, height_per_panel=4.2)
    for regime in REGIMES:
        mask = names == regime
        if mask.any():
            color, marker = plotting.REGIME_STYLE[regime]
            ax.scatter(xx[mask], yy[mask], c=color, marker=marker, s=90,
                       label=regime.replace("_", "-"), zorder=3)
    if names.size <= 100:
        _annotate(ax, sub.transpose(y, x), names, xx, yy)
    ax.margins(0.12)
    if _use_log(xv):
        ax.set_xscale("log")
    if _use_log(yv):
        ax.set_yscale("log")
    # theory: the tumbling threshold where λ is an axis
    axes_pair = {x, y}
    if "viscosity_ratio" in axes_pair:
        other = x if y == "viscosity_ratio" else y
        if other == "reduced_volume":
            _critical_curves(ax, xv if x == "reduced_volume" else yv,
                             lambda_on_y=(y == "viscosity_ratio"))
        elif "reduced_volume" in chosen:
            _critical_lines(ax, chosen["reduced_volume"],
                            "horizontal" if y == "viscosity_ratio" else "vertical")
    ax.set_xlabel(plotting.axis_label(sweep_ds[x]))
    ax.set_ylabel(plotting.axis_label(sweep_ds[y]))
    title = _title(chosen, sweep_ds)
    ax.set_title(f"Regimes{': ' + title if title else ''}", fontsize="medium")
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return plotting.save_figure(fig, path_stem)


def _annotate(ax, sub: xr.Dataset, names, xx, yy):
    """Write θ (deg) at tank-treading points and γT at tumbling points."""
    angle = sub["inclination_angle"].values if "inclination_angle" in sub else None
    period = sub["tumbling_period"].values if "tumbling_period" in sub else None
    for (i, j), name in np.ndenumerate(names):
        text = ""
        if name == "tank_treading" and angle is not None and np.isfinite(angle[i, j]):
            text = f"{math.degrees(angle[i, j]):.1f}°"
        elif name == "tumbling" and period is not None and np.isfinite(period[i, j]):
            text = f"T={period[i, j]:.3g}"
        if text:
            ax.annotate(text, (xx[i, j], yy[i, j]), textcoords="offset points", xytext=(0, 9),
                        ha="center", fontsize="xx-small")


def _critical_curves(ax, tau_values, lambda_on_y: bool):
    """Draw λ_c(τ) of both theories over the τ range of the axis."""
    lo = max(float(np.nanmin(tau_values)), 0.5)
    hi = min(float(np.nanmax(tau_values)), 0.995)
    if hi <= lo:
        lo, hi = max(0.5, lo - 0.05), min(0.995, hi + 0.05)
    tau = np.linspace(lo, hi, 80)
    ks = theory.vectorize(theory.keller_skalak_prolate_critical_viscosity_ratio)(tau)
    sd = theory.vectorize(theory.small_deformation_critical_viscosity_ratio)(tau)
    for curve, style, label in ((ks, "--", "Keller–Skalak"), (sd, ":", "small deformation")):
        ok = np.isfinite(curve)
        if ok.any():
            xy = (tau[ok], curve[ok]) if lambda_on_y else (curve[ok], tau[ok])
            ax.plot(*xy, "k" + style, lw=1, label=rf"$\lambda_c$ {label}")


# --------------------------------------------------------------------------- angle curves


def _theory_curve(variable: str, against: str, grid, params: dict):
    """Return {label: values} of the theories for ``variable`` along ``against`` (or {})."""
    out = {}
    tau, lam, cap = (params.get(k) for k in ("reduced_volume", "viscosity_ratio",
                                             "capillary_number"))

    def at(name, value, given):
        return value if against == name else given

    if variable == "inclination_angle":
        if (tau is None and against != "reduced_volume") or (lam is None and
                                                             against != "viscosity_ratio"):
            return out
        ks, sd = [], []
        for g in grid:
            v, la = at("reduced_volume", g, tau), at("viscosity_ratio", g, lam)
            ks.append(theory.keller_skalak_prolate_angle(v, la) if v < 1 else math.pi / 4)
            sd.append(theory.small_deformation_angle(v, la)
                      if theory.small_deformation_valid(v) else math.nan)
        out["Keller–Skalak"] = np.degrees(ks)
        out["small deformation"] = np.degrees(sd)
    elif variable == "tumbling_period":
        if any(p is None and against != n for p, n in ((tau, "reduced_volume"),
                                                       (lam, "viscosity_ratio"),
                                                       (cap, "capillary_number"))):
            return out
        values = []
        for g in grid:
            v, la, c = (at("reduced_volume", g, tau), at("viscosity_ratio", g, lam),
                        at("capillary_number", g, cap))
            if v >= 1 or c <= 0:
                values.append(math.nan)
                continue
            a1, a2, a3 = (lambda ac: (ac[1], ac[0], ac[0]))(theory.spheroid_semi_axes(v))
            values.append(theory.keller_skalak_tumbling_period(a1, a2, a3, la) / c)
        out["Keller–Skalak"] = np.asarray(values)
    return out


def _with_thresholds(grid, sub, chosen, series):
    """Add the Keller–Skalak λ_c of every τ in the slice to a λ grid (theory curves end at 0)."""
    if "reduced_volume" in series:
        taus = np.asarray(sub["reduced_volume"].values, dtype=float)
    elif "reduced_volume" in chosen:
        taus = np.array([chosen["reduced_volume"]])
    else:
        return grid
    extra = [theory.keller_skalak_prolate_critical_viscosity_ratio(t) for t in taus if t < 1]
    extra = [x for x in extra if grid.min() <= x <= grid.max()]
    return np.unique(np.concatenate([grid, extra, np.nextafter(extra, -np.inf)]))


def plot_angle(sweep_ds: xr.Dataset, against: str, path_stem, variable: str = "inclination_angle",
               error_variable: str | None = None, **fixed) -> list:
    """Plot a per-point quantity (default the steady θ) against one sweep axis, with theory.

    Parameters
    ----------
    sweep_ds : sweep dataset, or an extrapolated one (analysis.extrapolation.extrapolate_sweep).
    against : the sweep axis on the horizontal axis (e.g. ``viscosity_ratio``).
    path_stem : output path without extension.
    variable : the quantity (``inclination_angle``, ``tumbling_period``, ...). Angles in degrees.
    error_variable : error bars; default ``<variable>_std`` or ``<variable>_error`` if present.
    **fixed : values of other axes; the remaining multi-valued axes give one curve per value
        (``interface_width`` defaults to the finest).
    """
    if variable not in sweep_ds:
        raise ValueError(f"variable: {variable!r} is not in the dataset")
    sub, chosen, series = select_slice(sweep_ds, [against], fixed, series_ok=True)
    if error_variable is None:
        for candidate in (f"{variable}_std", f"{variable}_error"):
            if candidate in sub:
                error_variable = candidate
                break
    da = sub[variable]
    factor = plotting.display_factor(sweep_ds[variable])
    xv = np.asarray(sub[against].values, dtype=float)
    grid = np.linspace(xv.min(), xv.max(), 120) if xv.size > 1 else xv
    if against == "reduced_volume":
        grid = grid[grid <= 1.0]
    if against == "viscosity_ratio":
        grid = _with_thresholds(grid, sub, chosen, series)
    fig, (ax,) = plotting.new_figure(width_per_panel=5.4, height_per_panel=4.0)
    combos = list(product(*(range(sub.sizes[s]) for s in series)))
    drawn = 0
    for combo in combos:
        index = {s: float(sub[s].values[i]) for s, i in zip(series, combo, strict=True)}
        selection = da.sel(index) if index else da
        y = np.asarray(selection.values, dtype=float) * factor
        ok = np.isfinite(y)
        if not ok.any():
            continue
        if drawn >= _MAX_SERIES:
            log.info("plot_angle: more than %d curves, the rest not drawn", _MAX_SERIES)
            break
        err = None
        if error_variable and error_variable in sub:
            e = sub[error_variable].sel(index) if index else sub[error_variable]
            err = np.asarray(e.values, dtype=float)[ok] * factor
            err = np.where(np.isfinite(err), err, 0.0)
        label = ", ".join(f"{plotting.symbol(sweep_ds[s])}={v:g}" for s, v in index.items())
        line = ax.errorbar(xv[ok], y[ok], yerr=err, fmt="o-", capsize=3, ms=5,
                           label=label or "simulation")
        color = line[0].get_color()
        params = {**chosen, **index}
        for (name, curve), style in zip(_theory_curve(variable, against, grid, params).items(),
                                        ("--", ":"), strict=False):
            if np.isfinite(curve).any():
                ax.plot(grid, curve, style, color=color, lw=1,
                        label=f"{name}" + (f" ({label})" if label else ""))
        drawn += 1
    if drawn == 0:
        ax.text(0.5, 0.5, f"no finite {variable} in this slice", ha="center", va="center",
                transform=ax.transAxes)
    if _use_log(xv):
        ax.set_xscale("log")
    ax.set_xlabel(plotting.axis_label(sweep_ds[against]))
    ax.set_ylabel(plotting.axis_label(sweep_ds[variable]))
    title = _title(chosen, sweep_ds)
    if title:
        ax.set_title(title, fontsize="medium")
    if drawn:
        ax.legend(fontsize="x-small")
    return plotting.save_figure(fig, path_stem)


def plot_overview(sweep_ds: xr.Dataset, path_stem) -> list:
    """Bar chart of the number of runs per regime, with the values of the sweep axes listed.

    Counts the runs of the sweep (cells of a grid without a run are not counted).
    """
    names = regime_names(sweep_ds).values.ravel()
    names = names[names != ""]
    counts = [int(np.sum(names == r)) for r in REGIMES]
    labels = [r.replace("_", "-") for r in REGIMES]
    colors = [plotting.REGIME_STYLE[r][0] for r in REGIMES]
    fig, (ax,) = plotting.new_figure(width_per_panel=6.4, height_per_panel=3.6)
    bars = ax.bar(labels, counts, color=colors)
    ax.bar_label(bars, fontsize="small")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts of runs
    ax.set_ylim(0, 1.15 * max(max(counts), 1))  # room for the labels above the bars
    ax.set_ylabel("number of runs")
    ax.tick_params(axis="x", labelrotation=30, labelsize="small")
    lines = []
    for name in sweep_axes(sweep_ds):
        values = np.unique(np.asarray(sweep_ds[name].values, dtype=float))
        lines.append(f"{plotting.symbol(sweep_ds[name])}: {', '.join(f'{v:g}' for v in values)}")
    ax.set_title(f"Sweep of {names.size} runs: " + "; ".join(lines), fontsize="x-small", wrap=True)
    return plotting.save_figure(fig, path_stem)


def _has_runs(grid: xr.Dataset, keep, fixed: dict) -> bool:
    """Whether the slice of a regime map (:func:`select_slice`) holds any run."""
    sub, _, _ = select_slice(grid, keep, fixed)
    return bool((regime_names(sub) != "").any())


def _slug(chosen: dict) -> str:
    short = {"reduced_volume": "tau", "capillary_number": "Ca", "viscosity_ratio": "lambda",
             "interface_width": "eps"}
    return "_".join(f"{short[k]}{v:g}" for k, v in chosen.items())


def _values_with_data(ds: xr.Dataset, axis: str, variable: str) -> int:
    """How many values of ``axis`` hold a finite ``variable`` at some point of the other axes."""
    if variable not in ds:
        return 0
    finite = np.isfinite(ds[variable])
    others = [d for d in finite.dims if d != axis]
    return int(finite.any(dim=others).sum()) if others else int(finite.sum())


def make_all_figures(sweep_ds: xr.Dataset, out_dir) -> list:
    """Write every figure the sweep's axes allow into ``out_dir``; return the paths.

    Always: ``sweep_overview`` (the runs by regime). Regime maps for every pair of multi-valued axes
    (other than ``interface_width``) at each combination of the remaining ones that holds a run
    (finest ε); θ against λ, τ and C_κ when at least two values of that axis hold a steady
    angle; the tumbling period against λ when any run tumbles; with several ε, the extrapolation
    figure and θ(ε = 0) against λ / τ. A figure that cannot be made is skipped with the reason logged.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = sweep_ds.load()
    paths = list(plot_overview(runs, out / "sweep_overview"))
    ds = gridded(runs)
    axes = _axes_of(ds)
    multi = [a for a in axes if ds.sizes[a] > 1 and a != EXTRAPOLATION_AXIS]
    single = [a for a in axes if ds.sizes[a] == 1]
    if single:
        log.info("axes with one value (no figure over them): %s", ", ".join(single))

    # regime maps
    made = 0
    for pair in combinations(multi, 2):
        y, x = sorted(pair, key=_Y_PREFERENCE.index)
        rest = [a for a in multi if a not in pair]
        for combo in product(*(ds[a].values for a in rest)):
            if made >= _MAX_MAPS:
                log.info("more than %d regime maps: the rest skipped", _MAX_MAPS)
                break
            fixed = {a: float(v) for a, v in zip(rest, combo, strict=True)}
            if not _has_runs(ds, pair, fixed):
                log.info("no regime map at %s: no run there", fixed)
                continue
            stem = out / "_".join(filter(None, ["regime_map", y, "vs", x, _slug(fixed)]))
            paths += plot_regime_map(ds, x, y, stem, **fixed)
            made += 1
    if made == 0:
        log.info("no regime map: fewer than two sweep axes with several values (%s)",
                 ", ".join(multi) or "none")

    # angle and period curves
    for against in ("viscosity_ratio", "reduced_volume", "capillary_number"):
        if against not in multi:
            log.info("no inclination_angle vs %s figure: the axis has one value", against)
            continue
        filled = _values_with_data(ds, against, "inclination_angle")
        if filled < 2:
            log.info("no inclination_angle vs %s figure: %d value(s) of the axis hold a steady "
                     "angle (a curve needs two)", against, filled)
            continue
        paths += plot_angle(ds, against, out / f"inclination_angle_vs_{against}")
    if "tumbling_period" in ds and np.isfinite(ds["tumbling_period"].values).any():
        if "viscosity_ratio" in multi:
            paths += plot_angle(ds, "viscosity_ratio", out / "tumbling_period_vs_viscosity_ratio",
                                variable="tumbling_period")
    else:
        log.info("no tumbling-period figure: no point tumbles")

    # sharp-interface limit
    if EXTRAPOLATION_AXIS in axes and ds.sizes[EXTRAPOLATION_AXIS] > 1:
        paths += plot_extrapolation(ds, out / "extrapolation_interface_width")
        extrapolated = extrapolate_sweep(ds)
        for against in ("viscosity_ratio", "reduced_volume"):
            if against in multi:
                paths += plot_angle(extrapolated, against,
                                    out / f"inclination_angle_extrapolated_vs_{against}")
    else:
        log.info("no extrapolation figure: interface_width has one value")
    return paths
