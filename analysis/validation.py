"""Validation against the literature: measurements, verdicts, tables, figures and the report.

Library code (no Snakemake): ``workflow/scripts/validation_report.py`` calls :func:`build_report`
with the validation config, its plan (runs and bisections) and the run directory, and this module
writes ``docs/validation.md`` and its figures. The five cases (docs/validation.md):

1. sphere at rest: E_b = 8πκ, mean curvature −2/R, area and volume kept; order of convergence in h;
2. equilibrium shapes (c0 = 0): E_b/(8πκ) against ``analysis.reference`` after ε → 0
   (``analysis.extrapolation.fit_sharp_interface_limit``), shape classes (``analysis.catalog``);
3. tank-treading at λ = 1: θ(τ) against ``analysis.theory`` (Keller–Skalak, small deformation);
4. tumbling threshold: bisection steps decided by :func:`tumbling_verdict`;
5. local inextensibility: max local stretch and area drift against ε.

Units as in the run files: lengths R, times τ_κ, energies κ, angles rad (the report shows degrees).
In code units the shear rate is γ = C_κ.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from analysis import theory
from analysis.catalog import catalog_row
from analysis.extrapolation import fit_sharp_interface_limit
from analysis.inclination import grid_spacing, inclination_series
from analysis.io import atomic_path, save_figure
from analysis.plotting import new_figure
from analysis.reference import reference_branch, reference_reduced_energy
from analysis.regimes import classify
from analysis.runfile import RunFileError, open_run

__all__ = [
    "fit_keller_skalak_b",
    "fit_keller_skalak_threshold",
    "tumbling_verdict",
    "mean_curvature",
    "run_record",
    "sphere_results",
    "equilibrium_results",
    "tank_treading_results",
    "tumbling_results",
    "threshold_width_limit",
    "box_size_limit",
    "inextensibility_results",
    "steady_inextensibility",
    "build_report",
]

log = logging.getLogger(__name__)

REFERENCE_SOURCE_SPHERE = "exact (E_b = 8πκ, ĉ = −2/R)"
REFERENCE_SOURCE_SHAPES = ("axisymmetric Helfrich minimisation, c0 = 0 (analysis/data/"
                           "equilibrium_shapes_c0.csv; Seifert, Berndl & Lipowsky 1991)")
REFERENCE_SOURCE_KS = "Keller & Skalak 1982, prolate spheroid of the same τ (analysis.theory)"
REFERENCE_SOURCE_SD = "small-deformation theory, Misbah 2006 / Vlahovska & Gracia 2007"


# --------------------------------------------------------------------------- per-run measures
def fit_keller_skalak_b(time, theta, shear_rate: float) -> tuple[float, float]:
    """Fit dθ/dt = (γ/2)(−1 + B cos 2θ) to θ(t) and return (B, rms residual of dθ/dt in rad/τ_κ).

    The Keller–Skalak equation (literature notes §3.2) used as a local model of the measured angle:
    B ≥ 1 means a fixed point (tank-treading at cos 2θ = 1/B), B < 1 none (tumbling). Least
    squares on the central differences of θ; NaN when fewer than 3 finite samples.
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(theta, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    if t.size < 3 or shear_rate <= 0:
        return math.nan, math.nan
    rate = np.gradient(y, t)
    lhs = 2.0 * rate / shear_rate + 1.0
    c = np.cos(2.0 * y)
    denominator = float(np.dot(c, c))
    if denominator == 0.0:
        return math.nan, math.nan
    b = float(np.dot(c, lhs) / denominator)
    residual = rate - 0.5 * shear_rate * (-1.0 + b * c)
    return b, float(np.sqrt(np.mean(residual**2)))


def tumbling_verdict(run, decision_fraction: float = 0.5) -> dict:
    """Decide whether a shear run is below the tumbling threshold (tank-treading) or beyond it.

    Order: a failed run is ``failed``; regime ``tumbling`` or ``vacillating_breathing``
    (``analysis.regimes.classify``) or a long axis that crossed the flow direction (θ < 0) is
    ``beyond``; a settled tank-treading run with θ > 0 is ``tank_treading``. A run that has not
    settled is decided provisionally by the Keller–Skalak B fitted to the last
    ``decision_fraction`` of θ(t) (:func:`fit_keller_skalak_b`): B ≥ 1 tank-treading, else beyond.

    Returns a dict: ``side``, ``provisional`` (bool), ``reason``, ``regime``,
    ``inclination_angle`` (rad, settled mean or last value), ``fitted_b``.
    """
    result = classify(run)
    out = {"regime": result.regime, "fitted_b": math.nan, "inclination_angle": math.nan}
    if result.regime == "failed":
        return {**out, "side": "failed", "provisional": True, "reason": result.reason}
    theta = inclination_series(run)
    t = np.asarray(theta["time"].values, dtype=float)
    y = np.asarray(theta.values, dtype=float)
    shear_rate = float(_parameter(run, "capillary_number"))
    out["inclination_angle"] = float(y[-1]) if y.size else math.nan
    if result.regime in {"tumbling", "vacillating_breathing"}:
        return {**out, "side": "beyond", "provisional": False,
                "reason": f"regime {result.regime}: {result.reason}"}
    if y.size and np.nanmin(y) < 0.0:
        return {**out, "side": "beyond", "provisional": False,
                "reason": f"the long axis crossed the flow direction (θ = "
                          f"{math.degrees(np.nanmin(y)):.1f}° at its lowest)"}
    if result.regime == "tank_treading" and result.inclination_angle > 0.0:
        out["inclination_angle"] = result.inclination_angle
        return {**out, "side": "tank_treading", "provisional": False,
                "reason": f"settled tank-treading at θ = {math.degrees(result.inclination_angle):.1f}°"}
    start = int(round((1.0 - decision_fraction) * t.size))
    b, residual = fit_keller_skalak_b(t[start:], y[start:], shear_rate)
    out["fitted_b"] = b
    if not math.isfinite(b):
        return {**out, "side": "undetermined", "provisional": True,
                "reason": f"not settled ({result.reason}) and too few samples to fit B"}
    side = "tank_treading" if b >= 1.0 else "beyond"
    return {**out, "side": side, "provisional": True,
            "reason": f"not settled; Keller–Skalak B fitted to the last {decision_fraction:.0%} "
                      f"of θ(t) is {b:.3f} ({'≥' if b >= 1 else '<'} 1)"}


def fit_keller_skalak_threshold(viscosity_ratios, fitted_b) -> dict:
    """Fit the Keller–Skalak dependence B(λ) = r + (1 − r²)/(r[1 + f2(λ − 1)]) to measured B.

    ``fitted_b`` are the B of :func:`fit_keller_skalak_b` for runs at ``viscosity_ratios``; the
    two shape constants r ∈ (0, 1) and f2 > 0 (literature notes §3.2) are fitted by least squares,
    and the threshold is where B = 1: λ_c = 1 + 1/(r f2). A secondary estimate beside the
    bisection bracket: it assumes the vesicle's shape does not change with λ. Returns
    ``estimate``, ``r``, ``f2`` and ``points`` (NaN where fewer than two finite B).
    """
    lam = np.asarray(viscosity_ratios, dtype=float)
    b = np.asarray(fitted_b, dtype=float)
    good = np.isfinite(lam) & np.isfinite(b)
    out = {"estimate": math.nan, "r": math.nan, "f2": math.nan, "points": int(good.sum())}
    if good.sum() < 2:
        return out
    lam, b = lam[good], b[good]

    def residual(x):
        r, f2 = x
        return theory.keller_skalak_b_of(r, f2, lam) - b

    fit = least_squares(residual, x0=[0.5, 0.4], bounds=([1e-3, 1e-6], [0.999, 100.0]))
    r, f2 = (float(v) for v in fit.x)
    out.update(r=r, f2=f2, estimate=1.0 + 1.0 / (r * f2))
    return out


def _parameter(run, name: str):
    if name in run.coords:
        return run[name].values.item()
    return run.attrs[name]


def mean_curvature(phi, spacing: float, band: float = 0.5) -> tuple[float, float]:
    """Return (mean, std) of ĉ = −∇·(∇φ/|∇φ|) over the cells with |φ| < ``band`` (1/R).

    φ = −1 inside, +1 outside, so ∇φ/|∇φ| is the outward normal and a sphere of radius R has
    ĉ = −2/R (literature notes §1). Periodic central differences, weighted by |∇φ|.
    """
    phi = np.asarray(phi, dtype=float)

    def grad(f):
        return [(np.roll(f, -1, axis=a) - np.roll(f, 1, axis=a)) / (2.0 * spacing)
                for a in range(3)]

    g = grad(phi)
    norm = np.sqrt(g[0] ** 2 + g[1] ** 2 + g[2] ** 2) + 1e-12
    divergence = sum(grad(g[a] / norm)[a] for a in range(3))
    curvature = -divergence
    mask = np.abs(phi) < band
    if not mask.any():
        return math.nan, math.nan
    w = norm[mask]
    mean = float(np.sum(w * curvature[mask]) / np.sum(w))
    std = float(np.sqrt(np.sum(w * (curvature[mask] - mean) ** 2) / np.sum(w)))
    return mean, std


def _finite(values) -> np.ndarray:
    v = np.asarray(values, dtype=float).ravel()
    return v[np.isfinite(v)]


def run_record(path, parameters: Mapping | None = None) -> dict:
    """Return what every table reports about one run: status, grid, ε, box, wall time, drifts.

    ``parameters`` (the run's planned parameters) fill ε and the box for a missing run file.
    """
    path = Path(path)
    parameters = parameters or {}
    record = {"run_file": str(path), "run_id": path.stem, "status": "missing",
              "reason": "", "grid_points": math.nan, "box_length": math.nan,
              "grid_spacing": math.nan,
              "interface_width": float(parameters.get("interface_width", math.nan)),
              "wall_time_seconds": math.nan, "final_time": math.nan,
              "area_drift": math.nan, "volume_drift": math.nan,
              "max_local_stretch": math.nan, "mean_local_stretch": math.nan}
    try:
        run = open_run(path)
    except RunFileError as error:
        record["reason"] = str(error)
        return record
    with run:
        attrs = run.attrs
        record.update(
            status=str(attrs.get("status")), reason=str(attrs.get("failure_reason", "")),
            grid_points=int(attrs.get("grid_points", 0)) or math.nan,
            box_length=float(attrs.get("box_length", math.nan)),
            grid_spacing=float(attrs.get("grid_spacing", math.nan)),
            interface_width=float(_parameter(run, "interface_width")),
            wall_time_seconds=float(attrs.get("wall_time_seconds", math.nan)),
            final_time=float(run["time"].values[-1]) if run.sizes.get("time") else math.nan,
        )
        for name, key in (("area", "area_drift"), ("volume", "volume_drift")):
            v = _finite(run[name].values) if name in run else np.array([])
            if v.size >= 2:
                record[key] = float((v[-1] - v[0]) / v[0])
        if "max_local_stretch" in run:
            s = _finite(run["max_local_stretch"].values[1:])  # sample 0: the initial shape
            if s.size:
                record["max_local_stretch"] = float(s.max())
                record["mean_local_stretch"] = float(s.mean())
    return record


# --------------------------------------------------------------------------- the cases
def _runs_of(plan: Mapping, case: str, role: str = "main") -> list[tuple[str, dict]]:
    return [(run_id, entry["parameters"]) for run_id, entry in sorted(plan["runs"].items())
            if [case, role] in [list(u) for u in entry["uses"]]]


def _path(runs_dir, run_id) -> Path:
    return Path(runs_dir) / "runs" / f"{run_id}.nc"


def _relative(value: float, reference: float) -> float:
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0:
        return math.nan
    return (value - reference) / reference


def _extrapolate(eps, values) -> dict:
    eps = np.asarray(eps, dtype=float)
    values = np.asarray(values, dtype=float)
    ok = np.isfinite(eps) & np.isfinite(values)
    if np.unique(eps[ok]).size < 2:
        return {"value": math.nan, "error": math.nan, "note": "one width: no ε → 0 limit"}
    fit = fit_sharp_interface_limit(eps[ok], values[ok], degree=1)
    return {"value": fit.value, "error": fit.error, "note": fit.reason}


def sphere_results(plan: Mapping, runs_dir) -> dict:
    """Case 1: per width E_b/(8πκ), ĉR, area/volume drift; order of convergence of |E/8πκ − 1|."""
    rows = []
    for run_id, params in _runs_of(plan, "sphere"):
        record = run_record(_path(runs_dir, run_id), params)
        record.update(energy=math.nan, curvature_radius=math.nan, curvature_std=math.nan)
        if record["status"] == "completed":
            with open_run(_path(runs_dir, run_id)) as run:
                energy = _finite(run["bending_energy"].values)
                record["energy"] = float(energy[-1] / (8 * math.pi)) if energy.size else math.nan
                volume = _finite(run["volume"].values)
                radius = (3 * volume[-1] / (4 * math.pi)) ** (1 / 3) if volume.size else math.nan
                mean, std = mean_curvature(run["phi_final"].values, grid_spacing(run))
                record.update(curvature_radius=mean * radius, curvature_std=std * radius)
        record["energy_error"] = _relative(record["energy"], 1.0)
        record["curvature_error"] = _relative(record["curvature_radius"], -2.0)
        rows.append(record)
    rows.sort(key=lambda r: -r["interface_width"])
    h = np.array([r["grid_spacing"] for r in rows])
    err = np.abs([r["energy_error"] for r in rows])
    ok = np.isfinite(h) & np.isfinite(err) & (err > 0)
    order = math.nan
    if ok.sum() >= 2:
        order = float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0])
    extrapolated = _extrapolate([r["interface_width"] for r in rows], [r["energy"] for r in rows])
    return {"rows": rows, "order": order, "energy_limit": extrapolated}


def equilibrium_results(plan: Mapping, runs_dir, tolerance: float = 0.03) -> dict:
    """Case 2: per (branch, initial shape, τ) E_b/(8πκ) per width, the ε → 0 limit and the
    reference (a ``discocyte`` start belongs to the oblate branch, reported on its own)."""
    rows = []
    for role in ("main", "branch_scan"):
        for run_id, params in _runs_of(plan, "equilibrium", role):
            path = _path(runs_dir, run_id)
            record = run_record(path, params)
            row, _ = catalog_row(path) if path.exists() else (None, None)
            row = row or {}
            start = str(params.get("initial_shape", "prolate"))
            record.update(
                branch=reference_branch(start) or start, initial_shape=start,
                reduced_volume=float(params["reduced_volume"]),
                energy=float(row.get("reduced_bending_energy", math.nan)),
                measured_reduced_volume=float(row.get("final_reduced_volume", math.nan)),
                shape_class=str(row.get("shape_class", "")),
                shape_variant=str(row.get("shape_variant", "")),
                dimple=float(row.get("dimple", math.nan)),
                regime=str(row.get("regime", "")),
            )
            # the coarse widths lose area, so their shapes end at another τ than the nominal one:
            # the reference at the shape's own τ separates that from the energy error
            at_measured = (float(reference_reduced_energy(record["measured_reduced_volume"],
                                                          record["branch"]))
                           if math.isfinite(record["measured_reduced_volume"]) else math.nan)
            record["reference_at_measured"] = at_measured
            record["error_at_measured"] = _relative(record["energy"], at_measured)
            rows.append(record)
    groups = {}
    for r in rows:
        groups.setdefault((r["branch"], r["initial_shape"], r["reduced_volume"]), []).append(r)
    summary = []
    # by branch; on a branch the start of the branch's own name first; τ descending
    for (branch, start, tau), items in sorted(
            groups.items(), key=lambda kv: (kv[0][0], kv[0][0] != kv[0][1], kv[0][1], -kv[0][2])):
        items.sort(key=lambda r: -r["interface_width"])
        eps = [r["interface_width"] for r in items]
        energy = _extrapolate(eps, [r["energy"] for r in items])
        tau_limit = _extrapolate(eps, [r["measured_reduced_volume"] for r in items])
        measured_error = _extrapolate(eps, [r["error_at_measured"] for r in items])
        reference = float(reference_reduced_energy(tau, branch))
        done = [r for r in items if math.isfinite(r["energy"])]
        finest = done[-1] if done else items[-1]
        extrapolated = math.isfinite(energy["value"])
        value = energy["value"] if extrapolated else finest["energy"]
        expected = _expected_shape(branch, tau)
        summary.append({
            "branch": branch, "initial_shape": start, "reduced_volume": tau, "widths": eps,
            "label": branch if start == branch else f"{branch}, from {start}",
            "energies": [r["energy"] for r in items],
            "measured_reduced_volumes": [r["measured_reduced_volume"] for r in items],
            "energy_limit": energy["value"], "energy_limit_error": energy["error"],
            "reduced_volume_limit": tau_limit["value"], "reference": reference,
            "reference_at_measured": float(reference_reduced_energy(
                finest["measured_reduced_volume"], branch)) if math.isfinite(
                    finest["measured_reduced_volume"]) else math.nan,
            "relative_error": _relative(value, reference),
            "errors_at_measured": [r["error_at_measured"] for r in items],
            "error_at_measured_limit": measured_error["value"],
            "finest_relative_error": _relative(finest["energy"], reference),
            "shape_class": finest["shape_class"], "shape_variant": finest["shape_variant"],
            "dimple": finest["dimple"],
            "expected_shape": expected,
            "shape_ok": (None if not finest["shape_class"]
                         else finest["shape_class"] == expected.split(" ")[0]),
            # the discocyte expected below τ ≈ 0.88 on the oblate branch is a variant of the
            # oblate class: checked on its own, so a convex oblate shape shows as unrelaxed
            "variant_ok": (None if "discocyte" not in expected or not finest["shape_class"]
                           else finest["shape_variant"] == "discocyte"),
            "within_tolerance": (branch == "prolate" and 0.7 <= tau <= 0.95
                                 and abs(_relative(value, reference)) <= tolerance),
            "in_tolerance_range": branch == "prolate" and 0.7 - 1e-9 <= tau <= 0.95 + 1e-9,
            "value": value, "finest_energy": finest["energy"],
            "basis": "ε → 0" if extrapolated else f"ε = {finest['interface_width']:g} only",
            "wall_time_seconds": _total(r["wall_time_seconds"] for r in items),
            "grids": [r["grid_points"] for r in items], "boxes": [r["box_length"] for r in items],
            "regimes": [r["regime"] or r["status"] for r in items],
        })
    return {"rows": rows, "summary": summary, "tolerance": tolerance}


def _total(values) -> float:
    """Sum of the finite values (NaN when none)."""
    finite = [v for v in values if math.isfinite(v)]
    return float(sum(finite)) if finite else math.nan


def _expected_shape(branch: str, tau: float) -> str:
    if branch == "prolate":
        return "prolate"
    return "oblate (discocyte)" if tau < 0.88 else "oblate"


def _late_slope(time, values, split: float = 0.5) -> float:
    """Least-squares slope of ``values`` after ``split`` × the run's duration (units per τ_κ);
    NaN with fewer than three finite samples there."""
    time, values = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    good = np.isfinite(time) & np.isfinite(values)
    t, v = time[good], values[good]
    if t.size < 3:
        return math.nan
    late = t >= t[0] + split * (t[-1] - t[0])
    if late.sum() < 3:
        return math.nan
    return float(np.polyfit(t[late], v[late], 1)[0])


def tank_treading_results(plan: Mapping, runs_dir) -> dict:
    """Case 3: θ per (τ, width) and its ε → 0 limit; box and C_κ scans; theory at λ = 1."""
    def measure(run_id, params, role):
        path = _path(runs_dir, run_id)
        record = run_record(path, params)
        record.update(role=role, reduced_volume=float(params["reduced_volume"]),
                      capillary_number=float(params["capillary_number"]),
                      theta=math.nan, theta_last=math.nan, theta_drift=math.nan, regime="",
                      regime_reason="", strain=math.nan)
        if record["status"] in {"completed", "failed"} and path.exists():
            with open_run(path) as run:
                result = classify(run)
                series = inclination_series(run)
                theta = series.values
                record.update(regime=result.regime, regime_reason=result.reason,
                              theta=result.inclination_angle,
                              theta_last=float(np.nanmean(theta[len(theta) // 2:])),
                              theta_drift=_late_slope(series["time"].values, theta),
                              strain=record["final_time"] * record["capillary_number"])
        return record

    rows = [measure(i, p, "main") for i, p in _runs_of(plan, "tank_treading")]
    scans = [measure(i, p, role) for role in ("box_scan", "capillary_scan")
             for i, p in _runs_of(plan, "tank_treading", role)]
    groups = {}
    for r in rows:
        groups.setdefault(r["reduced_volume"], []).append(r)
    summary = []
    for tau, items in sorted(groups.items(), reverse=True):
        items.sort(key=lambda r: -r["interface_width"])
        # The settled mean where the classifier found one, else the mean of the last half;
        # failed runs (drift or blow-up) stay in the table but not in the ε → 0 fit.
        values = [_theta(r) for r in items]
        usable = [(r["interface_width"], v) for r, v in zip(items, values, strict=True)
                  if r["status"] == "completed" and math.isfinite(v)]
        limit = _extrapolate([e for e, _ in usable], [v for _, v in usable])
        finest = usable[-1][1] if usable else (values[-1] if values else math.nan)
        finest_width = usable[-1][0] if usable else math.nan
        extrapolated = math.isfinite(limit["value"])
        value = limit["value"] if extrapolated else finest
        ks = theory.keller_skalak_prolate_angle(tau, 1.0)
        sd = (theory.small_deformation_angle(tau, 1.0) if theory.small_deformation_valid(tau)
              else math.nan)
        summary.append({"reduced_volume": tau, "theta": value, "theta_error": limit["error"],
                        "theta_finest": finest,
                        "basis": ("ε → 0" if extrapolated else
                                  f"ε = {finest_width:g} only" if usable else
                                  "failed runs only"),
                        "settled": all(r["regime"] == "tank_treading" for r in items),
                        "regimes": [r["regime"] or r["status"] for r in items],
                        "keller_skalak": ks,
                        "small_deformation": sd, "relative_error_ks": _relative(value, ks),
                        "relative_error_sd": _relative(value, sd),
                        "finest_relative_error_ks": _relative(finest, ks), "items": items})
    def checks(thetas):
        # monotone None: not decidable (a value is missing).
        monotone = (all(a > b for a, b in zip(thetas, thetas[1:], strict=False))
                    if all(math.isfinite(t) for t in thetas) and len(thetas) >= 2 else None)
        return monotone, all(0.0 < t < math.pi / 4 for t in thetas if math.isfinite(t))

    monotone, inside = checks([s["theta"] for s in summary])
    monotone_finest, inside_finest = checks([s["theta_finest"] for s in summary])
    return {"rows": rows, "scans": scans, "summary": summary, "monotone": monotone,
            "inside": inside, "monotone_finest": monotone_finest,
            "inside_finest": inside_finest}


def tumbling_results(bisections) -> list[dict]:
    """Case 4: per bisection the steps, the final bracket and λ_c against the theories."""
    out = []
    for spec in bisections:
        tau = float(spec["parameters"]["reduced_volume"])
        low, high = spec["final_bracket"]
        steps = []
        for step in spec["steps"]:
            record = run_record(step["run_file"])
            steps.append({**record, **step})
        out.append({
            "name": spec.get("name", ""), "parameters": spec["parameters"],
            "bracket": spec["bracket"], "final_bracket": [low, high],
            "estimate": 0.5 * (low + high), "half_width": 0.5 * (high - low),
            "keller_skalak": theory.keller_skalak_prolate_critical_viscosity_ratio(tau),
            "small_deformation": theory.small_deformation_critical_viscosity_ratio(tau),
            "provisional": any(s.get("provisional", True) for s in spec["steps"]),
            "bracketed": bool(spec.get("bracketed", True)),
            "keller_skalak_fit": fit_keller_skalak_threshold(
                [s["viscosity_ratio"] for s in steps],
                [s.get("fitted_b", math.nan) for s in steps]),
            "bracket_checked": bool(spec.get("check_bracket")), "steps": steps,
        })
    out.sort(key=lambda item: (-float(item["parameters"]["reduced_volume"]),
                               -float(item["parameters"].get("interface_width", 0.0))))
    return out


def box_size_limit(box_lengths, values) -> dict:
    """L → ∞ of a quantity measured in periodic boxes of side L: value(L) = value_∞ + c/L³.

    A tank-treading vesicle is force-free, so its periodic images act on it through their
    stresslets, whose lattice sum is proportional to the volume fraction V/L³ (Hasimoto's
    periodic Stokeslet corrections at the stresslet order): the image correction of θ falls as
    L⁻³. Least squares in x = L⁻³ over two or more box sizes; returns ``value`` (the L → ∞
    limit), ``slope`` (c) and ``points`` (NaN where fewer than two distinct L are finite).
    """
    box = np.asarray(box_lengths, dtype=float)
    y = np.asarray(values, dtype=float)
    good = np.isfinite(box) & np.isfinite(y) & (box > 0)
    out = {"value": math.nan, "slope": math.nan, "points": int(good.sum())}
    if np.unique(box[good]).size < 2:
        return out
    slope, intercept = np.polyfit(box[good] ** -3.0, y[good], 1)
    out.update(value=float(intercept), slope=float(slope))
    return out


def threshold_width_limit(tumbling: list[dict]) -> list[dict]:
    """ε → 0 of the tumbling threshold, per (τ, C_κ) searched at two or more widths.

    Keller–Skalak's B(λ) = 1 gives λ_c = 1 + 1/(r f2): the threshold is set by the coupling
    r·f2 between the internal flow and the rotation of the shape, and that coupling, not λ_c,
    is what the diffuse interface weakens smoothly (λ_c − 1 diverges as the coupling vanishes).
    So the coupling 1/(λ_c − 1) is extrapolated linearly in ε, for the bisection's estimate and
    for the λ_c of the fitted Keller–Skalak form, and turned back into λ_c(ε → 0). Returns one
    dict per group: τ, C_κ, widths, the per-width λ_c and their limits (NaN where not defined).
    """
    groups: dict[tuple[float, float], list[dict]] = {}
    for item in tumbling:
        p = item["parameters"]
        key = (float(p["reduced_volume"]), float(p["capillary_number"]))
        groups.setdefault(key, []).append(item)

    def limit(widths, thresholds):
        coupling = [1.0 / (t - 1.0) if math.isfinite(t) and t > 1.0 else math.nan
                    for t in thresholds]
        fit = _extrapolate(widths, coupling)
        value = fit["value"]
        return 1.0 + 1.0 / value if math.isfinite(value) and value > 0 else math.nan

    out = []
    for (tau, capillary), items in sorted(groups.items()):
        items = sorted(items, key=lambda i: -float(i["parameters"]["interface_width"]))
        widths = [float(i["parameters"]["interface_width"]) for i in items]
        if len(set(widths)) < 2:
            continue
        bisection = [i["estimate"] if i["bracketed"] else math.nan for i in items]
        fitted = [i["keller_skalak_fit"]["estimate"] for i in items]
        out.append({"reduced_volume": tau, "capillary_number": capillary,
                    "interface_width": widths, "estimate": bisection,
                    "keller_skalak_fit": fitted,
                    "limit": limit(widths, bisection),
                    "keller_skalak_fit_limit": limit(widths, fitted),
                    "keller_skalak": items[0]["keller_skalak"],
                    "small_deformation": items[0]["small_deformation"],
                    "provisional": any(i["provisional"] for i in items)})
    return out


#: What :func:`steady_inextensibility` returns for a run without a usable time series.
NO_STEADY_INEXTENSIBILITY = {"startup_area_change": math.nan, "steady_area_drift_rate": math.nan,
                             "steady_max_stretch": math.nan}


def steady_inextensibility(time, area, stretch, split: float = 0.5) -> dict:
    """Split a shear run's area and local stretch into its start-up and its steady part.

    A run starts with σ = 0, so the tension first has to build up: the membrane stretches or
    shrinks by ≈ Δσ/T while it does (docs/physics.md, "Area conservation"), a property of the
    initial condition. What measures the inextensibility of the scheme is the later, steady part:
    the time after ``split`` × the run's duration.

    Returns ``startup_area_change`` (relative area change up to the split),
    ``steady_area_drift_rate`` (least-squares slope of A(t)/A(0) after the split, 1/τ_κ) and
    ``steady_max_stretch`` (largest |∇_s·v| after the split, 1/τ_κ); NaN where fewer than three
    samples lie after the split.
    """
    time, area, stretch = (np.asarray(x, dtype=float) for x in (time, area, stretch))
    out = dict(NO_STEADY_INEXTENSIBILITY)
    good = np.isfinite(time) & np.isfinite(area)
    if good.sum() < 4:
        return out
    time, area, stretch = time[good], area[good], stretch[good]
    late = time >= time[0] + split * (time[-1] - time[0])
    if late.sum() < 3:
        return out
    relative = area / area[0]
    out["startup_area_change"] = float(relative[~late][-1] - 1.0) if (~late).any() else 0.0
    out["steady_area_drift_rate"] = _late_slope(time, relative, split)
    late_stretch = stretch[late][np.isfinite(stretch[late])]
    if late_stretch.size:
        out["steady_max_stretch"] = float(late_stretch.max())
    return out


def inextensibility_results(plan: Mapping, runs_dir) -> dict:
    """Case 5: local stretch and area drift per width under shear, whole run and steady part.

    The verdicts ("falls as ε falls") are taken on the steady part (:func:`steady_inextensibility`);
    the whole-run values, which include the tension's start-up, are reported beside them.
    """
    rows = []
    for run_id, params in _runs_of(plan, "inextensibility"):
        path = _path(runs_dir, run_id)
        record = run_record(path, params)
        record["capillary_number"] = float(params["capillary_number"])
        duration = record["final_time"]
        record["area_drift_rate"] = (record["area_drift"] / duration
                                     if duration and math.isfinite(duration) else math.nan)
        record.update(NO_STEADY_INEXTENSIBILITY)
        if record["status"] == "completed":
            with open_run(path) as run:
                record.update(steady_inextensibility(
                    run["time"].values, run["area"].values, run["max_local_stretch"].values))
        rows.append(record)
    rows.sort(key=lambda r: -r["interface_width"])
    stretch = [r["steady_max_stretch"] for r in rows]
    drift = [abs(r["steady_area_drift_rate"]) for r in rows]
    return {"rows": rows, "stretch_falls": _falls(stretch), "drift_falls": _falls(drift),
            "whole_run_stretch_falls": _falls([r["max_local_stretch"] for r in rows]),
            "whole_run_drift_falls": _falls([abs(r["area_drift_rate"]) for r in rows])}


def _falls(values) -> bool | None:
    """Whether values (ordered from the widest to the narrowest ε) fall; None if undecidable."""
    if len(values) < 2 or not all(math.isfinite(v) for v in values):
        return None
    return all(a > b for a, b in zip(values, values[1:], strict=False))


def _yes(flag) -> str:
    return "undecided (missing values)" if flag is None else ("yes" if flag else "no")


# --------------------------------------------------------------------------- formatting
def _f(value, digits: int = 4) -> str:
    """Format a number for a table (— for NaN)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.{digits}g}"


def _pct(value) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{100 * value:+.1f} %"


def _pct2(value) -> str:
    """A percentage with two decimals, for drifts of a few tenths of a per cent."""
    if value is None or not math.isfinite(value):
        return "—"
    return "0.00 %" if abs(value) < 5e-5 else f"{100 * value:+.2f} %"


def _rate(value) -> str:
    """A signed rate with two decimals (0.00 for |value| < 0.005, never "-0.00")."""
    if value is None or not math.isfinite(value):
        return "—"
    return "0.00" if abs(value) < 0.005 else f"{value:+.2f}"


def _deg(value) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{math.degrees(value):.1f}°"


def _table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _wall(seconds) -> str:
    return "—" if seconds is None or not math.isfinite(seconds) else f"{seconds:.0f} s"


def _list(values, fmt=_f) -> str:
    return ", ".join(fmt(v) for v in values)


# --------------------------------------------------------------------------- figures
def _save(fig, figures_dir: Path, name: str) -> str:
    """Write ``name.png`` (the committed report keeps PNG only) and return its file name."""
    if fig.get_layout_engine() is not None:
        fig.draw_without_rendering()
        fig.set_layout_engine("none")
    save_figure(fig, figures_dir / name, formats=("png",), dpi=110)
    return f"{name}.png"


def plot_sphere(sphere: dict, figures_dir: Path) -> str | None:
    rows = [r for r in sphere["rows"] if math.isfinite(r["energy_error"])]
    if not rows:
        return None
    fig, (ax, bx) = new_figure(1, 2)
    h = [r["grid_spacing"] for r in rows]
    ax.loglog(h, [abs(r["energy_error"]) for r in rows], "o-", label="|E_b/(8πκ) − 1|")
    ax.loglog(h, [abs(r["curvature_error"]) for r in rows], "s--", label="|ĉR/(−2) − 1|")
    ax.set_xlabel("grid spacing h (R)")
    ax.set_ylabel("relative error")
    ax.legend(fontsize=8)
    ax.set_title(f"sphere at rest, order p = {_f(sphere['order'], 2)}", fontsize=9)
    eps = [r["interface_width"] for r in rows]
    bx.plot(eps, [100 * r["area_drift"] for r in rows], "o-", label="area")
    bx.plot(eps, [100 * r["volume_drift"] for r in rows], "s--", label="volume")
    bx.set_xlabel("interface width ε (R)")
    bx.set_ylabel("drift over the run (%)")
    bx.legend(fontsize=8)
    return _save(fig, figures_dir, "sphere")


def plot_equilibrium(equilibrium: dict, figures_dir: Path) -> str | None:
    if not equilibrium["summary"]:
        return None
    fig, (ax,) = new_figure(1, 1, width_per_panel=5.5, height_per_panel=4.0)
    v = np.linspace(0.6, 0.999, 200)
    for branch, color in (("prolate", "C0"), ("oblate", "C3")):
        ax.plot(v, reference_reduced_energy(v, branch), "-", color=color, lw=1,
                label=f"reference, {branch}")
    starts = dict.fromkeys((s["branch"], s["initial_shape"], s["label"])
                           for s in equilibrium["summary"])
    colors = {("prolate", "prolate"): "C0", ("oblate", "oblate"): "C3"}
    spare = iter(("C2", "C1", "C4", "C5"))
    for branch, start, label in starts:
        color = colors.get((branch, start)) or next(spare, "C7")
        items = [s for s in equilibrium["summary"]
                 if s["branch"] == branch and s["initial_shape"] == start]
        for s in items:
            ax.plot([s["reduced_volume"]] * len(s["energies"]), s["energies"], "x", color=color,
                    ms=5, alpha=0.6)
            ax.plot(s["measured_reduced_volumes"], s["energies"], ".", color=color, alpha=0.4)
        limits = [(s["reduced_volume"], s["energy_limit"]) for s in items
                  if math.isfinite(s["energy_limit"])]
        if limits:
            ax.plot(*zip(*limits, strict=True), "o", color=color, mfc="none", ms=8,
                    label=f"ε → 0, {label}")
    ax.set_xlabel("reduced volume τ")
    ax.set_ylabel("E_b / (8πκ)")
    ax.set_title("× nominal τ, · measured τ, per interface width", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, figures_dir, "equilibrium_energy")


def plot_tank_treading(tank: dict, runs_dir, figures_dir: Path) -> str | None:
    if not tank["summary"]:
        return None
    fig, (ax, bx) = new_figure(1, 2)
    v = np.linspace(0.7, 0.99, 60)
    ax.plot(v, [math.degrees(theory.keller_skalak_prolate_angle(x, 1.0)) for x in v], "-",
            label="Keller–Skalak")
    vs = v[v > 0.802]
    ax.plot(vs, [math.degrees(theory.small_deformation_angle(x, 1.0)) for x in vs], "--",
            label="small deformation")
    for s in tank["summary"]:
        for r in s["items"]:
            ax.plot(s["reduced_volume"], math.degrees(_theta(r)),
                    "x" if r["status"] == "failed" else "+", color="0.4", ms=6)
    ax.plot([s["reduced_volume"] for s in tank["summary"]],
            [math.degrees(s["theta"]) for s in tank["summary"]], "ko", mfc="none",
            label="this solver (ε → 0 where possible)")
    ax.plot([], [], "+", color="0.4", label="per width (× failed run)")
    ax.set_xlabel("reduced volume τ")
    ax.set_ylabel("θ (deg)")
    ax.legend(fontsize=8)
    for r in tank["rows"] + tank["scans"]:
        path = Path(r["run_file"])
        if not path.exists():
            continue
        try:
            with open_run(path) as run:
                theta = inclination_series(run)
                strain = theta["time"].values * r["capillary_number"]
                label = (f"τ={r['reduced_volume']:g} ε={r['interface_width']:g} "
                         f"L={r['box_length']:g} C={r['capillary_number']:g}")
                bx.plot(strain, np.degrees(theta.values), lw=1, label=label)
        except RunFileError:
            continue
    bx.set_xlabel("strain γt")
    bx.set_ylabel("θ (deg)")
    if bx.lines:
        bx.legend(fontsize=6)
    return _save(fig, figures_dir, "tank_treading")


def plot_tumbling(tumbling: list[dict], figures_dir: Path) -> str | None:
    if not tumbling:
        return None
    fig, axes = new_figure(1, len(tumbling) + 1)
    for ax, item in zip(axes, tumbling, strict=False):
        for step in item["steps"]:
            path = Path(step["run_file"])
            if not path.exists():
                continue
            try:
                with open_run(path) as run:
                    theta = inclination_series(run)
                    gamma = float(_parameter(run, "capillary_number"))
                    ax.plot(theta["time"].values * gamma, np.degrees(theta.values),
                            label=f"λ = {step['viscosity_ratio']:g}: {step['side']}")
            except RunFileError:
                continue
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.set_xlabel("strain γt")
        ax.set_ylabel("θ (deg)")
        ax.set_title(f"bisection {item['name']}", fontsize=9)
        ax.legend(fontsize=7)
    # Last panel: the Keller–Skalak B of every step against λ, with the fitted B(λ) per width
    ax = axes[-1]
    for item in tumbling:
        lam = np.array([s["viscosity_ratio"] for s in item["steps"]], dtype=float)
        b = np.array([s.get("fitted_b", math.nan) for s in item["steps"]], dtype=float)
        label = f"ε = {float(item['parameters']['interface_width']):g}"
        (points,) = ax.plot(lam, b, "o", label=label)
        fit = item["keller_skalak_fit"]
        if math.isfinite(fit["estimate"]):
            grid = np.linspace(1.0, max(float(np.nanmax(lam)), fit["estimate"]) * 1.1, 200)
            r, f2 = fit["r"], fit["f2"]
            ax.plot(grid, theory.keller_skalak_b_of(r, f2, grid), "-",
                    color=points.get_color(), lw=0.8)
    ax.axhline(1.0, color="0.5", lw=0.5)
    ax.axvline(tumbling[0]["keller_skalak"], color="0.3", ls=":", lw=0.8,
               label="Keller–Skalak λ_c")
    ax.set_xlabel("viscosity ratio λ")
    ax.set_ylabel("fitted Keller–Skalak B")
    ax.set_title("B(λ) and its Keller–Skalak fit (B = 1: threshold)", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, figures_dir, "tumbling_bisection")


def plot_inextensibility(inext: dict, rest: list[dict], figures_dir: Path) -> str | None:
    rows = inext["rows"]
    if not rows and not rest:
        return None
    fig, (ax, bx) = new_figure(1, 2)
    if rows:
        eps = [r["interface_width"] for r in rows]
        ax.plot(eps, [r["steady_max_stretch"] for r in rows], "o-", label="steady max")
        ax.plot(eps, [r["max_local_stretch"] for r in rows], "s--", label="whole-run max")
        ax.plot(eps, [r["mean_local_stretch"] for r in rows], "^:", label="whole-run mean")
        ax.set_yscale("log")
        bx.plot(eps, [100 * abs(r["steady_area_drift_rate"]) for r in rows], "o-",
                label=f"shear, C_κ = {rows[0]['capillary_number']:g}, steady")
        bx.plot(eps, [100 * abs(r["area_drift_rate"]) for r in rows], "s--",
                label="shear, whole run")
    ax.set_xlabel("interface width ε (R)")
    ax.set_ylabel("max local stretch |∇_s·v| (1/τ_κ)")
    ax.legend(fontsize=8)
    if rest:
        bx.plot([r["interface_width"] for r in rest],
                [100 * abs(r["area_drift"]) / r["final_time"] for r in rest], "x",
                label="at rest (sphere, equilibrium runs)")
    bx.set_xlabel("interface width ε (R)")
    bx.set_ylabel("|area drift| per τ_κ (%)")
    bx.legend(fontsize=8)
    return _save(fig, figures_dir, "inextensibility")


# --------------------------------------------------------------------------- the report
def _provenance(vconfig: Mapping) -> list[str]:
    return [
        f"# Validation against the literature — {vconfig.get('title', vconfig['name'])}",
        "",
        "Generated by `snakemake validate` (workflow/rules/validate.smk, report builder "
        "`analysis.validation.build_report`) from the validation config "
        f"**`{vconfig['name']}`**: {vconfig.get('description', '').strip()} Do not edit by hand: "
        "re-run the target. Reference values: the project's literature notes (exact sphere; "
        "axisymmetric Helfrich minimisation for the equilibrium energies, "
        "`analysis/data/equilibrium_shapes_c0.csv`; closed-form Keller–Skalak and "
        "small-deformation theories, `analysis.theory`). Relative error = (ours − reference) / "
        "reference; ε → 0 values are linear fits in ε (`fit_sharp_interface_limit`, degree 1) "
        "wherever a case has two or more widths.",
        "",
        "Run it with `snakemake validate --cores 1` (the full validation, "
        "`config/validation.yaml`) or `VESICLE_VALIDATION_CONFIG=config/validation_quick.yaml "
        "snakemake validate --cores 1` (the quick one); the runs are kept under "
        f"`results/validation/{vconfig['name']}/`.",
        "",
    ]


def build_report(vconfig: Mapping, plan: Mapping, runs_dir, bisections, report_path,
                 figures_dir, notes: str | None = None) -> Path:
    """Measure every case, draw the figures and write the markdown report; return its path.

    Parameters
    ----------
    vconfig : the validation config (config/validation.yaml layout).
    plan : ``validation_plan.build_plan(vconfig)``: runs (parameters, uses) and bisections.
    runs_dir : directory with ``runs/<run_id>.nc`` (results/validation/<name>).
    bisections : the bisection records written by the ``validation_bisect`` rule.
    report_path : the markdown file to write; figures_dir : its figure directory (created).
    notes : optional markdown appended as a last section ("Interpretation"); the config's
        ``scope`` (markdown) becomes a section after the provenance.
    """
    report_path = Path(report_path)
    figures_dir = Path(figures_dir)
    figures_dir.mkdir(parents=True, exist_ok=True)
    link = Path(figures_dir.name) if figures_dir.parent == report_path.parent else figures_dir
    cases = vconfig["cases"]
    lines = _provenance(vconfig)
    if vconfig.get("scope"):
        lines += ["## Scope of this run", "", str(vconfig["scope"]).strip(), ""]
    summary_rows: list[list] = []
    findings: list[str] = []

    def figure(name: str | None, caption: str) -> None:
        if name:
            body.extend(["", f"![{caption}]({(link / name).as_posix()})", ""])

    sphere = sphere_results(plan, runs_dir) if "sphere" in cases else None
    equilibrium = (equilibrium_results(plan, runs_dir, float(cases["equilibrium"].get(
        "tolerance", 0.03))) if "equilibrium" in cases else None)
    tank = tank_treading_results(plan, runs_dir) if "tank_treading" in cases else None
    tumbling = tumbling_results(bisections) if "tumbling" in cases else []
    inext = inextensibility_results(plan, runs_dir) if "inextensibility" in cases else None
    body: list[str] = []

    # 1. Sphere
    if sphere is not None:
        rows = sphere["rows"]
        body += ["## 1. Sphere at rest", "",
                 "Reference: " + REFERENCE_SOURCE_SPHERE + ". ĉR uses the radius of the measured "
                 "volume; ĉ = −∇·(∇φ/|∇φ|) averaged over |φ| < 0.5 (weight |∇φ|). Drifts are over "
                 "the whole run.", "",
                 _table(["ε", "h", "grid", "box L", "t_end (τ_κ)", "E_b/(8πκ)", "rel. error",
                         "ĉR (ref −2)", "rel. error", "area drift", "volume drift", "wall time",
                         "status"],
                        [[_f(r["interface_width"]), _f(r["grid_spacing"]),
                          f"{_f(r['grid_points'])}³", _f(r["box_length"]), _f(r["final_time"]),
                          _f(r["energy"], 5), _pct(r["energy_error"]),
                          _f(r["curvature_radius"], 4), _pct(r["curvature_error"]),
                          _pct(r["area_drift"]), _pct(r["volume_drift"]),
                          _wall(r["wall_time_seconds"]), r["status"]] for r in rows]),
                 "", f"Order of convergence of |E_b/(8πκ) − 1| in h: **p = "
                 f"{_f(sphere['order'], 2)}** (log–log fit over {len(rows)} spacings). "
                 f"ε → 0 limit of E_b/(8πκ): {_f(sphere['energy_limit']['value'], 5)}."]
        figure(plot_sphere(sphere, figures_dir), "sphere: errors against h, drifts against ε")
        finest = rows[-1] if rows else None
        if finest:
            summary_rows.append(["1 sphere", "E_b/(8πκ), finest grid", _f(finest["energy"], 5),
                                 "1", "exact", _pct(finest["energy_error"])])
            summary_rows.append(["1 sphere", "E_b/(8πκ), ε → 0",
                                 _f(sphere["energy_limit"]["value"], 5), "1", "exact",
                                 _pct(_relative(sphere["energy_limit"]["value"], 1.0))])
            summary_rows.append(["1 sphere", "ĉR, finest grid", _f(finest["curvature_radius"]),
                                 "−2", "exact", _pct(finest["curvature_error"])])
            summary_rows.append(["1 sphere", "area drift over the run, finest",
                                 _pct(finest["area_drift"]), "0", "exact", "—"])
            summary_rows.append(["1 sphere", "order of convergence in h", _f(sphere["order"], 2),
                                 "≥ 1", "model: O(ε) to O(ε²)", "—"])
            worst = max((abs(r["energy_error"]) for r in rows if math.isfinite(
                r["energy_error"])), default=math.nan)
            findings.append(
                f"Sphere: E_b/(8πκ) within {_pct(worst).lstrip('+')} of 1 on every grid; "
                f"order in h p = {_f(sphere['order'], 2)}; the φ = 0 area drifts by "
                f"{_pct(finest['area_drift'])} over {_f(finest['final_time'])} τ_κ at rest on the "
                "finest grid.")

    # 2. Equilibrium shapes
    if equilibrium is not None:
        tol = equilibrium["tolerance"]
        body += ["", "## 2. Equilibrium shapes, c0 = 0", "",
                 f"Reference: {REFERENCE_SOURCE_SHAPES}, at the nominal τ. Criterion: prolate "
                 f"branch, τ from 0.95 to 0.7, within {tol:.0%} after ε → 0. Shape class "
                 "(`analysis.shapes`) on the finest grid; expected: prolate on the prolate branch, "
                 "oblate (discocyte below τ ≈ 0.88) on the oblate branch, whether relaxed from the "
                 "oblate spheroid or (rows 'from discocyte') from a biconcave disc "
                 "(docs/physics.md, \"Initial shapes\"). Dimple: 1 − centre/largest thickness along "
                 "the short axis on the finest grid (`analysis.shapes`; a discocyte above 0.03 "
                 "or when concave). τ_meas is the reduced "
                 "volume of the φ = 0 surface at the end of the run; the error at τ_meas compares "
                 "each run with the reference at its own τ_meas (the coarse widths lose area, so "
                 "their shapes end at a larger τ than the nominal one), and its ε → 0 value is "
                 "the linear fit of those errors.", "",
                 _table(["branch", "τ", "ε", "grid", "box L", "E_b/(8πκ) per ε", "τ_meas per ε",
                         "ε → 0", "reference", "rel. error", "basis", "rel. error, finest ε",
                         "error at τ_meas per ε", "error at τ_meas, ε → 0",
                         "within tol.", "shape (expected)", "dimple",
                         "regime", "wall time"],
                        [[s["label"], _f(s["reduced_volume"]), _list(s["widths"]),
                          _list(s["grids"]), _list(s["boxes"]), _list(s["energies"]),
                          _list(s["measured_reduced_volumes"]),
                          _f(s["energy_limit"]) + (f" ± {_f(s['energy_limit_error'], 2)}"
                                                   if math.isfinite(s["energy_limit_error"])
                                                   else ""),
                          _f(s["reference"]), _pct(s["relative_error"]), s["basis"],
                          _pct(s["finest_relative_error"]),
                          _list(s["errors_at_measured"], _pct),
                          _pct(s["error_at_measured_limit"]),
                          ("yes" if s["within_tolerance"] else "**no**")
                          if s["in_tolerance_range"] else "n/a",
                          f"{s['shape_class'] or '—'} {s['shape_variant']} ({s['expected_shape']})"
                          + (" **wrong**" if s["shape_ok"] is False else "")
                          + (" **no discocyte**" if s["shape_ok"] and s["variant_ok"] is False
                             else ""),
                          _f(s["dimple"], 2) if s["branch"] == "oblate" else "",
                          ", ".join(s["regimes"]), _wall(s["wall_time_seconds"])]
                         for s in equilibrium["summary"]])]
        figure(plot_equilibrium(equilibrium, figures_dir),
               "equilibrium energies against the reference branches")
        for s in equilibrium["summary"]:
            summary_rows.append([f"2 equilibrium, {s['label']}",
                                 f"E_b/(8πκ) at τ = {s['reduced_volume']:g}, {s['basis']}",
                                 _f(s["value"]),
                                 _f(s["reference"]), "reference table",
                                 _pct(s["relative_error"])])
            summary_rows.append([f"2 equilibrium, {s['label']}",
                                 f"E_b/(8πκ) at τ = {s['reduced_volume']:g}, finest ε",
                                 _f(s["finest_energy"]),
                                 _f(s["reference"]), "reference table",
                                 _pct(s["finest_relative_error"])])
        tested = [s for s in equilibrium["summary"] if s["in_tolerance_range"]]
        passed = [s for s in tested if s["within_tolerance"]]
        wrong = [s for s in equilibrium["summary"] if s["shape_ok"] is False]
        drift_tau = [s["measured_reduced_volumes"][-1] - s["reduced_volume"]
                     for s in equilibrium["summary"] if s["measured_reduced_volumes"]
                     and math.isfinite(s["measured_reduced_volumes"][-1])]
        wrong_text = ", ".join(f"{s['label']} τ = {s['reduced_volume']:g}" for s in wrong)
        missing, formed = [], []
        for start in dict.fromkeys(s["initial_shape"] for s in equilibrium["summary"]):
            of_start = [s for s in equilibrium["summary"] if s["initial_shape"] == start]
            flat = [s["reduced_volume"] for s in of_start
                    if s["shape_ok"] and s["variant_ok"] is False]
            dimpled = [s["reduced_volume"] for s in of_start if s["variant_ok"]]
            if flat:
                missing.append(f"at τ = {_list(flat)} from the {start} start")
            if dimpled:
                formed.append(f"at τ = {_list(dimpled)} from the {start} start")
        flat_text = ""
        if missing:
            flat_text += ("; the discocyte expected on the oblate branch is missing (convex) "
                          + " and ".join(missing))
        if formed:
            flat_text += "; the discocyte forms " + " and ".join(formed)
        findings.append(
            f"Equilibrium energies: {len(passed)} of {len(tested)} prolate points in τ ∈ "
            f"[0.7, 0.95] within {tol:.0%} of the reference after ε → 0; shape classes "
            f"{'all as expected' if not wrong else 'wrong for ' + wrong_text}{flat_text}. "
            + (f"The measured reduced volume ends {_f(min(drift_tau), 2)} to "
               f"{_f(max(drift_tau), 2)} away from the nominal one on the finest grid (area "
               "loss of the φ = 0 surface raises τ and lowers E_b)." if drift_tau else ""))

    # 3. Tank-treading
    if tank is not None:
        body += ["", "## 3. Tank-treading at λ = 1", "",
                 f"References: {REFERENCE_SOURCE_KS}; {REFERENCE_SOURCE_SD} (only for τ > 0.80). θ "
                 "is the settled mean of the last half when `analysis.regimes.classify` finds "
                 "tank-treading, otherwise the mean of the last half of the run (unsettled: the "
                 "regime column says so); dθ/dt is its least-squares slope over that half, the "
                 "measure of how far from settled a run is. Relative error against "
                 "Keller–Skalak.", "",
                 _table(["τ", "C_κ", "ε", "grid", "box L", "strain γt", "θ per ε",
                         "dθ/dt per ε (°/τ_κ)", "θ (ε → 0)",
                         "basis", "Keller–Skalak", "small def.", "rel. error (KS)",
                         "rel. error (KS), finest ε", "regime", "wall time"],
                        [[_f(s["reduced_volume"]), _list([r["capillary_number"] for r in
                                                          s["items"]]),
                          _list([r["interface_width"] for r in s["items"]]),
                          _list([r["grid_points"] for r in s["items"]]),
                          _list([r["box_length"] for r in s["items"]]),
                          _list([r["strain"] for r in s["items"]], lambda v: _f(v, 3)),
                          _list([r["theta"] if math.isfinite(r["theta"]) else r["theta_last"]
                                 for r in s["items"]], _deg),
                          _list([math.degrees(r["theta_drift"]) for r in s["items"]], _rate),
                          _deg(s["theta"]), s["basis"], _deg(s["keller_skalak"]),
                          _deg(s["small_deformation"]), _pct(s["relative_error_ks"]),
                          _pct(s["finest_relative_error_ks"]),
                          ", ".join(s["regimes"]),
                          _wall(_total(r["wall_time_seconds"] for r in s["items"]))]
                         for s in tank["summary"]]),
                 "", f"θ falls as τ falls: **{_yes(tank['monotone'])}** (ε → 0), "
                 f"**{_yes(tank['monotone_finest'])}** (finest width; failed runs count where "
                 "none completed); θ inside "
                 f"(0, 45°): **{'yes' if tank['inside'] else 'no'}** (ε → 0), "
                 f"**{'yes' if tank['inside_finest'] else 'no'}** (finest). Failed runs are "
                 "listed but left out of the ε → 0 fit."]
        if tank["scans"]:
            base = {(r["reduced_volume"], r["interface_width"]): r for r in tank["rows"]}
            body += ["", "Dependence on the box size and on C_κ (the main runs of the same τ and "
                     "ε come first):", "",
                     _table(["scan", "τ", "ε", "C_κ", "box L", "grid", "strain γt", "θ",
                             "Δθ vs main run", "dθ/dt (°/τ_κ)", "regime", "wall time"],
                            [[r["role"], _f(r["reduced_volume"]), _f(r["interface_width"]),
                              _f(r["capillary_number"]), _f(r["box_length"]),
                              _f(r["grid_points"]), _f(r["strain"], 3),
                              _deg(r["theta"] if math.isfinite(r["theta"]) else r["theta_last"]),
                              _deg(_theta(r) - _theta(base[(r["reduced_volume"],
                                                            r["interface_width"])]))
                              if (r["reduced_volume"], r["interface_width"]) in base else "—",
                              _rate(math.degrees(r["theta_drift"])),
                              r["regime"], _wall(r["wall_time_seconds"])]
                             for r in [base[k] for k in base if any(
                                 (s["reduced_volume"], s["interface_width"]) == k
                                 for s in tank["scans"])] + tank["scans"]])]
            by_box = {}
            for r in tank["scans"]:
                if r["role"] == "box_scan" and r["status"] == "completed":
                    by_box.setdefault((r["reduced_volume"], r["box_length"]), []).append(r)
            # ε → 0 angle per (τ, box): the box scans, and the main runs where they share a box
            limits_by_box: dict[float, dict[float, float]] = {}
            for s in tank["summary"]:
                boxes = {r["box_length"] for r in s["items"]}
                if s["basis"] == "ε → 0" and len(boxes) == 1 and all(
                        math.isfinite(b) for b in boxes):
                    limits_by_box.setdefault(s["reduced_volume"], {})[boxes.pop()] = s["theta"]
            for (tau, box), items in sorted(by_box.items()):
                limit = _extrapolate([r["interface_width"] for r in items],
                                     [_theta(r) for r in items])
                if math.isfinite(limit["value"]):
                    limits_by_box.setdefault(tau, {})[box] = limit["value"]
                    ks = theory.keller_skalak_prolate_angle(tau, 1.0)
                    body += ["", f"Box L = {box:g} at τ = {tau:g}: θ = "
                             f"{_list([_theta(r) for r in items], _deg)} at ε = "
                             f"{_list([r['interface_width'] for r in items])}, ε → 0 "
                             f"**{_deg(limit['value'])}** (Keller–Skalak {_deg(ks)}, "
                             f"{_pct(_relative(limit['value'], ks))})."]
            for tau, per_box in sorted(limits_by_box.items()):
                if tau not in {t for t, _ in by_box}:
                    continue
                boxes = sorted(per_box)
                fit = box_size_limit(boxes, [per_box[b] for b in boxes])
                if not math.isfinite(fit["value"]):
                    continue
                ks = theory.keller_skalak_prolate_angle(tau, 1.0)
                body += ["", f"**Box size → ∞** at τ = {tau:g}: the ε → 0 angles "
                         f"{_list([per_box[b] for b in boxes], _deg)} at L = {_list(boxes)} "
                         f"fitted with θ(L) = θ_∞ + c/L³ (the images' stresslets scale with the "
                         f"volume fraction) give θ_∞ = **{_deg(fit['value'])}**, c = "
                         f"{_f(math.degrees(fit['slope']), 3)}° R³ (Keller–Skalak {_deg(ks)}, "
                         f"{_pct(_relative(fit['value'], ks))})."]
                summary_rows.append(["3 tank-treading", f"θ at τ = {tau:g}, ε → 0 and L → ∞",
                                     _deg(fit["value"]), f"{_deg(ks)} (KS)",
                                     "Keller–Skalak", _pct(_relative(fit["value"], ks))
                                     + " (KS)"])
        figure(plot_tank_treading(tank, runs_dir, figures_dir),
               "tank-treading angle against τ and θ(t) of every run")
        for s in tank["summary"]:
            reference = (f"{_deg(s['keller_skalak'])} (KS), {_deg(s['small_deformation'])} (SD)")
            label = f"θ at τ = {s['reduced_volume']:g}, C_κ = {s['items'][0]['capillary_number']:g}"
            summary_rows.append(["3 tank-treading", f"{label}, {s['basis']}", _deg(s["theta"]),
                                 reference, "Keller–Skalak / small deformation",
                                 _pct(s["relative_error_ks"]) + " (KS)"])
            summary_rows.append(["3 tank-treading", f"{label}, finest ε",
                                 _deg(s["theta_finest"]), reference,
                                 "Keller–Skalak / small deformation",
                                 _pct(s["finest_relative_error_ks"]) + " (KS)"])
        unsettled = [s for s in tank["summary"] if not s["settled"]]
        findings.append(
            f"Tank-treading: after ε → 0, θ "
            f"{_verb(tank['monotone'], 'falls', 'does not fall monotonically')} as τ falls and "
            f"{'lies' if tank['inside'] else 'does not lie'} inside (0, 45°); on the finest "
            f"width it {_verb(tank['monotone_finest'], 'falls', 'does not fall')} and "
            f"{'lies' if tank['inside_finest'] else 'does not lie'} inside"
            + (f"; {len(unsettled)} of {len(tank['summary'])} τ values had not settled at every "
               "width by the end of the run, so their θ is provisional" if unsettled else "") + ".")

    # 4. Tumbling threshold
    if tumbling:
        body += ["", "## 4. Tumbling threshold (bisection in λ)", ""]
        body += ["Each step is one run at the midpoint of the current bracket [tank-treading, "
                 "beyond]. `tumbling_verdict`: tumbling or swinging regime, or θ < 0 at any time "
                 "(the long axis crossed the flow direction) → beyond; settled tank-treading → "
                 "below; an unsettled run is decided provisionally by the Keller–Skalak B fitted "
                 "to the end of θ(t) (B ≥ 1: a fixed point exists).", ""]
        for item in tumbling:
            p = item["parameters"]
            checked = ("simulated" if item["bracket_checked"]
                       else "assumed from theory, not simulated")
            body += [f"**{item['name']}** (τ = {p['reduced_volume']:g}, C_κ = "
                     f"{p['capillary_number']:g}, ε = {p['interface_width']:g}); initial bracket "
                     f"{item['bracket']} ({checked}).", "",
                     _table(["step", "λ", "verdict", "provisional", "why", "θ at the end",
                             "fitted B", "grid", "box L", "t_end (τ_κ)", "wall time"],
                            [[s.get("role", ""), _f(s["viscosity_ratio"]), s["side"],
                              "yes" if s.get("provisional") else "no", s["reason"],
                              _deg(s.get("inclination_angle", math.nan)),
                              _f(s.get("fitted_b", math.nan), 3), _f(s["grid_points"]),
                              _f(s["box_length"]), _f(s["final_time"]),
                              _wall(s["wall_time_seconds"])] for s in item["steps"]]),
                     "", f"λ_c ∈ [{_f(item['final_bracket'][0])}, {_f(item['final_bracket'][1])}]"
                     f", estimate **{_f(item['estimate'])} ± {_f(item['half_width'])}**"
                     f"{' (provisional)' if item['provisional'] else ''}; Keller–Skalak "
                     f"{_f(item['keller_skalak'])}, small-deformation "
                     f"{_f(item['small_deformation'])}.", ""]
            if not item["bracketed"]:
                body += ["**The simulated bracket ends do not hold the threshold** (both on one "
                         "side even after widening): the bracket above is not a result.", ""]
            ks_fit = item["keller_skalak_fit"]
            if math.isfinite(ks_fit["estimate"]):
                body += [f"Keller–Skalak form B(λ) = r + (1 − r²)/(r[1 + f2(λ − 1)]) fitted to "
                         f"the {ks_fit['points']} steps with a fitted B: r = {_f(ks_fit['r'], 3)}, "
                         f"f2 = {_f(ks_fit['f2'], 3)}, B = 1 at λ_c ≈ "
                         f"**{_f(ks_fit['estimate'], 3)}** (a fixed-shape estimate; a prolate "
                         f"spheroid of this τ has f2 ≈ 0.4).", ""]
            summary_rows.append(["4 tumbling", f"λ_c at τ = {p['reduced_volume']:g}, ε = "
                                 f"{p['interface_width']:g}",
                                 f"{_f(item['estimate'])} ± {_f(item['half_width'])}",
                                 f"{_f(item['keller_skalak'])} (KS), "
                                 f"{_f(item['small_deformation'])} (SD)",
                                 "Keller–Skalak / small deformation",
                                 _pct(_relative(item["estimate"], item["keller_skalak"]))
                                 + " (KS)"])
            between = (item["final_bracket"][0] <= item["keller_skalak"] <= item["final_bracket"][1]
                       or item["final_bracket"][0] <= item["small_deformation"]
                       <= item["final_bracket"][1])
            findings.append(
                f"Tumbling threshold at τ = {p['reduced_volume']:g}, ε = "
                f"{p['interface_width']:g}: λ_c ∈ "
                f"[{_f(item['final_bracket'][0])}, {_f(item['final_bracket'][1])}]"
                f"{' (provisional verdicts)' if item['provisional'] else ''}; the bracket "
                f"{'contains a' if between else 'contains neither'} theoretical value "
                f"(KS {_f(item['keller_skalak'])}, SD {_f(item['small_deformation'])}).")
        for group in threshold_width_limit(tumbling):
            ks = group["keller_skalak"]
            body += [f"**ε → 0 of the threshold** at τ = {group['reduced_volume']:g}, C_κ = "
                     f"{group['capillary_number']:g}: bisection estimates "
                     f"{_list(group['estimate'])} and Keller–Skalak-fit λ_c "
                     f"{_list(group['keller_skalak_fit'], lambda v: _f(v, 3))} at ε = "
                     f"{_list(group['interface_width'])}. The coupling 1/(λ_c − 1) = r·f2, "
                     "extrapolated linearly in ε, gives λ_c(ε → 0) = "
                     f"**{_f(group['limit'], 3)}** (bisection) and "
                     f"**{_f(group['keller_skalak_fit_limit'], 3)}** (fit); Keller–Skalak "
                     f"{_f(ks)}, small-deformation {_f(group['small_deformation'])}"
                     f"{' (provisional verdicts)' if group['provisional'] else ''}.", ""]
            summary_rows.append(["4 tumbling", f"λ_c at τ = {group['reduced_volume']:g}, ε → 0",
                                 _f(group["limit"], 3),
                                 f"{_f(ks)} (KS), {_f(group['small_deformation'])} (SD)",
                                 "Keller–Skalak / small deformation",
                                 _pct(_relative(group["limit"], ks)) + " (KS)"])
            findings.append(
                f"Tumbling threshold after ε → 0 (coupling 1/(λ_c − 1) linear in ε, "
                f"{len(group['interface_width'])} widths): λ_c ≈ {_f(group['limit'], 3)} "
                f"(Keller–Skalak-fit route {_f(group['keller_skalak_fit_limit'], 3)}) against "
                f"Keller–Skalak {_f(ks)}.")
        figure(plot_tumbling(tumbling, figures_dir),
               "θ(t) of the bisection steps; B(λ) of every step with its Keller–Skalak fit")

    # 5. Inextensibility
    if inext is not None:
        rest = [r for r in (sphere["rows"] if sphere else []) +
                (equilibrium["rows"] if equilibrium else [])
                if r["status"] == "completed" and math.isfinite(r["area_drift"])]
        rows = inext["rows"]
        body += ["", "## 5. Local inextensibility", "",
                 "Max local stretch: the largest |surface divergence of the velocity| on the "
                 "membrane (1/τ_κ; zero for an inextensible membrane). Area drift: relative "
                 "change of the φ = 0 area (reference 0). Each run starts with σ = 0, and the "
                 "membrane stretches or shrinks by ≈ Δσ/T while the tension builds up; the "
                 "*start-up* columns cover the first half of the run, the *steady* columns the "
                 "second half (max stretch, and the least-squares slope of A(t)/A(0)), and the "
                 "*whole run* columns both (max and time mean after the first sample; total "
                 "change divided by the duration). Both should fall as ε → 0; the verdict is "
                 "taken on the steady part.", "",
                 _table(["ε", "h", "grid", "box L", "C_κ", "t_end (τ_κ)",
                         "steady max stretch", "steady area drift per τ_κ",
                         "start-up area change", "whole-run max stretch", "whole-run mean stretch",
                         "whole-run area drift per τ_κ", "volume drift", "wall time"],
                        [[_f(r["interface_width"]), _f(r["grid_spacing"]), _f(r["grid_points"]),
                          _f(r["box_length"]), _f(r["capillary_number"]), _f(r["final_time"]),
                          _f(r["steady_max_stretch"], 3), _pct2(r["steady_area_drift_rate"]),
                          _pct2(r["startup_area_change"]),
                          _f(r["max_local_stretch"], 3), _f(r["mean_local_stretch"], 3),
                          _pct2(r["area_drift_rate"]),
                          _pct2(r["volume_drift"]), _wall(r["wall_time_seconds"])] for r in rows]),
                 "", "Steady max local stretch falls as ε falls: "
                 f"**{_yes(inext['stretch_falls'])}**; "
                 f"steady area drift per τ_κ falls as ε falls: **{_yes(inext['drift_falls'])}** "
                 f"(whole run: {_yes(inext['whole_run_stretch_falls'])} and "
                 f"{_yes(inext['whole_run_drift_falls'])})."]
        figure(plot_inextensibility(inext, rest, figures_dir),
               "local stretch and area drift against ε")
        for r in rows:
            summary_rows.append(["5 inextensibility", f"steady area drift per τ_κ, ε = "
                                 f"{r['interface_width']:g}", _pct2(r["steady_area_drift_rate"]),
                                 "0", "exact", "—"])
            summary_rows.append(["5 inextensibility", f"steady max local stretch, ε = "
                                 f"{r['interface_width']:g}", _f(r["steady_max_stretch"], 3),
                                 "0", "exact", "—"])
        stretch_verb = _verb(inext["stretch_falls"], "falls", "does not fall")
        drift_verb = _verb(inext["drift_falls"], "falls", "does not fall")
        findings.append(
            f"Inextensibility: in the steady part of the runs the max local stretch {stretch_verb} "
            f"and the area drift rate {drift_verb} as ε falls"
            + (f" (steady max stretch {_list([r['steady_max_stretch'] for r in rows], _f)}, "
               f"area drift per τ_κ {_list([r['steady_area_drift_rate'] for r in rows], _pct2)} "
               f"at ε = {_list([r['interface_width'] for r in rows])}; the start-up changes the "
               f"area by {_list([r['startup_area_change'] for r in rows], _pct2)})"
               if rows else "") + ".")

    lines += ["## Summary", "", _table(["case", "quantity", "ours", "reference", "source",
                                        "rel. error"], summary_rows), "",
              "### What agrees and what does not", ""]
    lines += [f"- {f}" for f in findings]
    lines += [""] + body
    if notes:
        lines += ["", "## Interpretation", "", notes.strip()]
    with atomic_path(report_path) as tmp:
        Path(tmp).write_text("\n".join(lines) + "\n")
    log.info("validation report written to %s", report_path)
    return report_path


def _verb(flag, yes: str, no: str) -> str:
    return "(undecided: values missing)" if flag is None else (yes if flag else no)


def _theta(record: Mapping) -> float:
    return record["theta"] if math.isfinite(record["theta"]) else record["theta_last"]
