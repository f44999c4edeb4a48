"""The validation report builder (analysis.validation) on synthetic run files."""

import math

import numpy as np
import pytest
from synthetic_runs import (
    ellipsoid_phi,
    keller_skalak_tumbling,
    make_run_dataset,
    tank_treading_series,
    write_run,
)

from analysis import theory
from analysis.reference import reference_reduced_energy
from analysis.validation import (
    build_report,
    equilibrium_results,
    fit_keller_skalak_b,
    mean_curvature,
    sphere_results,
    steady_inextensibility,
    tumbling_verdict,
)
from vesiclecore.grid import Grid
from vesiclecore.initial_state import initial_phase_field

TAU_EQ = 0.85


def keller_skalak_fixed_point_series(t, b, gamma, theta0=0.4):
    """Integrate dθ/dt = (γ/2)(−1 + B cos 2θ) with RK4 (B ≥ 1: relaxes to a fixed point)."""
    theta = np.empty_like(t)
    theta[0] = theta0

    def rate(y):
        return 0.5 * gamma * (-1.0 + b * math.cos(2 * y))

    for i in range(1, t.size):
        dt = t[i] - t[i - 1]
        y = theta[i - 1]
        k1 = rate(y)
        k2 = rate(y + 0.5 * dt * k1)
        k3 = rate(y + 0.5 * dt * k2)
        k4 = rate(y + dt * k3)
        theta[i] = y + dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6
    return theta


@pytest.mark.parametrize("b", [0.6, 0.9])
def test_fit_keller_skalak_b_recovers_tumbling(b):
    t = np.linspace(0.0, 3.0, 600)
    theta = keller_skalak_tumbling(t, b=b, gamma=2.0, theta0=0.3)
    fitted, residual = fit_keller_skalak_b(t, theta, 2.0)
    assert fitted == pytest.approx(b, abs=0.01)
    assert residual < 0.05


def test_fit_keller_skalak_b_recovers_tank_treading():
    t = np.linspace(0.0, 2.0, 400)
    theta = keller_skalak_fixed_point_series(t, 1.4, 2.0)
    fitted, _ = fit_keller_skalak_b(t, theta, 2.0)
    assert fitted == pytest.approx(1.4, abs=0.01)


def test_tumbling_verdict_sides():
    t = np.arange(0.0, 20.0, 0.02)
    tumbling = make_run_dataset(capillary_number=2.0, viscosity_ratio=8.0, time=t,
                                theta=keller_skalak_tumbling(t, b=0.6, gamma=2.0))
    verdict = tumbling_verdict(tumbling)
    assert verdict["side"] == "beyond" and not verdict["provisional"]

    settled = make_run_dataset(capillary_number=0.5, time=t,
                               theta=tank_treading_series(t, theta0=0.4, relax=1.0))
    verdict = tumbling_verdict(settled)
    assert verdict["side"] == "tank_treading" and not verdict["provisional"]
    assert math.degrees(verdict["inclination_angle"]) == pytest.approx(25.0, abs=0.5)

    # Short, unsettled runs: decided provisionally by the fitted B.
    short = np.arange(0.0, 0.75, 0.01)
    below = make_run_dataset(capillary_number=2.0, viscosity_ratio=3.0, time=short,
                             theta=keller_skalak_fixed_point_series(short, 1.3, 2.0))
    verdict = tumbling_verdict(below)
    assert verdict["side"] == "tank_treading" and verdict["provisional"]
    above = make_run_dataset(capillary_number=2.0, viscosity_ratio=8.0, time=short,
                             theta=keller_skalak_fixed_point_series(short, 0.8, 2.0))
    verdict = tumbling_verdict(above)
    assert verdict["side"] == "beyond" and verdict["provisional"]
    assert verdict["fitted_b"] == pytest.approx(0.8, abs=0.02)

    failed = make_run_dataset(status="failed", failure_reason="blow-up")
    assert tumbling_verdict(failed)["side"] == "failed"


def test_mean_curvature_of_a_sphere():
    phi = ellipsoid_phi(40, 4.0, (1.0, 1.0, 1.0), 0.15)
    mean, std = mean_curvature(phi, 0.1)
    assert mean == pytest.approx(-2.0, rel=0.05)
    assert std < 0.3


# ------------------------------------------------------------------------------ whole report
WIDTHS = (0.3, 0.2, 0.1)


def _plan_and_runs(tmp_path):
    """Synthetic runs of all five cases, and the plan (validation_plan layout) naming them."""
    runs = tmp_path / "runs_dir" / "runs"
    runs.mkdir(parents=True)
    plan = {"runs": {}, "bisections": {}}

    def add(run_id, case, parameters, role="main", **run):
        plan["runs"][run_id] = {"parameters": parameters, "uses": [[case, role]]}
        if run:
            write_run(runs / f"{run_id}.nc", **run)

    for eps in WIDTHS:
        # Sphere: E_b/(8πκ) = 1 + 0.2 ε² on grids with h = ε (second order in h).
        n = round(4.8 / eps)
        add(f"sphere-{eps}", "sphere", {"interface_width": eps, "reduced_volume": 1.0},
            reduced_volume=1.0, capillary_number=0.0, interface_width=eps,
            box_length=4.8, time=np.arange(0.0, 1.0, 0.02),
            bending_energy=np.full(50, 8 * np.pi * (1 + 0.2 * eps**2)),
            phi_final=ellipsoid_phi(n, 4.8, (1.0, 1.0, 1.0), max(eps, 0.2)))
        # Prolate τ = 0.85: linear in ε towards 1 % above the reference (passes the 3 %).
        ref = float(reference_reduced_energy(TAU_EQ, "prolate"))
        add(f"eq-{eps}", "equilibrium", {"interface_width": eps, "reduced_volume": TAU_EQ,
                                        "initial_shape": "prolate"},
            reduced_volume=TAU_EQ, capillary_number=0.0, interface_width=eps,
            time=np.arange(0.0, 2.0, 0.02),
            bending_energy=np.full(100, 8 * np.pi * ref * (1.01 - 0.5 * eps)))
    # Oblate τ = 0.8, one width: a convex oblate spheroid where a discocyte is expected.
    add("eq-oblate-0.2", "equilibrium", {"interface_width": 0.2, "reduced_volume": 0.8,
                                        "initial_shape": "oblate"},
        reduced_volume=0.8, capillary_number=0.0, interface_width=0.2,
        time=np.arange(0.0, 2.0, 0.02),
        bending_energy=np.full(100, 8 * np.pi * float(reference_reduced_energy(0.8, "oblate"))),
        phi_final=ellipsoid_phi(32, 4.8, (1.343, 0.5544, 1.343), 0.2))
    # Oblate τ = 0.8 from the discocyte start, two widths: biconcave, linear in ε towards the
    # reference + 2 %; grouped apart from the spheroid start at the same τ.
    ref_oblate = float(reference_reduced_energy(0.8, "oblate"))
    for eps in (0.2, 0.1):
        add(f"eq-disc-{eps}", "equilibrium", {"interface_width": eps, "reduced_volume": 0.8,
                                             "initial_shape": "discocyte"}, role="branch_scan",
            reduced_volume=0.8, capillary_number=0.0, interface_width=eps,
            time=np.arange(0.0, 2.0, 0.02),
            bending_energy=np.full(100, 8 * np.pi * ref_oblate * (1.02 + eps)),
            phi_final=initial_phase_field("discocyte", 0.8, Grid(32, 4.8).coordinates, 0.2))
    # Prolate τ = 0.95: 10 % too low after ε → 0 (fails the 3 %); one width has no run file.
    ref95 = float(reference_reduced_energy(0.95, "prolate"))
    for eps in WIDTHS[:2]:
        add(f"eq95-{eps}", "equilibrium", {"interface_width": eps, "reduced_volume": 0.95,
                                          "initial_shape": "prolate"},
            reduced_volume=0.95, capillary_number=0.0, interface_width=eps,
            time=np.arange(0.0, 2.0, 0.02), bending_energy=np.full(100, 8 * np.pi * ref95 * 0.9))
    add("eq95-missing", "equilibrium", {"interface_width": 0.1, "reduced_volume": 0.95,
                                       "initial_shape": "prolate"})
    # Tank-treading: θ∞ at the Keller–Skalak value + 1°, settled.
    t = np.arange(0.0, 20.0, 0.05)
    for tau in (0.95, 0.9, 0.8):
        ks = theory.keller_skalak_prolate_angle(tau, 1.0)
        add(f"tt-{tau}", "tank_treading", {"interface_width": 0.2, "reduced_volume": tau,
                                          "capillary_number": 0.5},
            reduced_volume=tau, capillary_number=0.5, interface_width=0.2, time=t,
            theta=tank_treading_series(t, theta_inf=ks + math.radians(1.0), theta0=0.4,
                                       noise=1e-3, seed=int(100 * tau)))
    add("tt-box", "tank_treading", {"interface_width": 0.2, "reduced_volume": 0.9,
                                    "capillary_number": 0.5}, role="box_scan",
        reduced_volume=0.9, capillary_number=0.5, interface_width=0.2, time=t, box_length=6.0,
        theta=tank_treading_series(t, theta_inf=math.radians(27.0), theta0=0.4, noise=1e-3))
    # Inextensibility: the steady area drift shrinks with ε; the start-up loss (while the
    # tension builds up) grows as ε falls, so the whole-run drift does not fall.
    for eps in WIDTHS:
        ds = make_run_dataset(capillary_number=0.5, interface_width=eps,
                              time=np.arange(0.0, 1.0, 0.02))
        t_run = ds["time"].values
        startup = 0.01 / eps * (1.0 - np.exp(-t_run / 0.05))
        ds["area"].values[:] = ds["area"].values[0] * (1 - startup - 0.1 * eps * t_run)
        ds["max_local_stretch"].values[:] = eps
        ds.to_netcdf(runs / f"inext-{eps}.nc")
        plan["runs"][f"inext-{eps}"] = {"parameters": {"interface_width": eps,
                                                       "reduced_volume": 0.9,
                                                       "capillary_number": 0.5},
                                        "uses": [["inextensibility", "main"]]}
    # Bisection record of two steps (λ = 5 below, λ = 6.5 beyond).
    steps = []
    for lam, b in ((5.0, 1.3), (6.5, 0.8)):
        short = np.arange(0.0, 0.75, 0.01)
        path = write_run(runs / f"bisect-{lam}.nc", capillary_number=2.0, viscosity_ratio=lam,
                         interface_width=0.2, time=short,
                         theta=keller_skalak_fixed_point_series(short, b, 2.0))
        from analysis.runfile import open_run
        with open_run(path) as run:
            steps.append({"viscosity_ratio": lam, "run_id": path.stem, "run_file": str(path),
                          "wall_time_seconds": 1.0, "role": "bisection", **tumbling_verdict(run)})
    bisection = {"name": "tau0.9", "parameters": {"reduced_volume": 0.9, "capillary_number": 2.0,
                                                  "interface_width": 0.2},
                 "bracket": [2.0, 8.0], "check_bracket": False, "steps": steps,
                 "final_bracket": [5.0, 6.5]}
    return plan, tmp_path / "runs_dir", [bisection]


VCONFIG = {
    "name": "test", "title": "Synthetic validation", "description": "Synthetic runs.",
    "report": "docs/validation.md", "figures": "docs/validation", "scope": "Synthetic scope.",
    "cases": {"sphere": {}, "equilibrium": {"tolerance": 0.03}, "tank_treading": {},
              "tumbling": {}, "inextensibility": {}},
}


def test_sphere_and_equilibrium_measures(tmp_path):
    plan, runs_dir, _ = _plan_and_runs(tmp_path)
    sphere = sphere_results(plan, runs_dir)
    assert sphere["order"] == pytest.approx(2.0, abs=0.01)
    assert [r["grid_points"] for r in sphere["rows"]] == [16, 24, 48]
    assert sphere["rows"][-1]["curvature_radius"] == pytest.approx(-2.0, rel=0.05)
    eq = equilibrium_results(plan, runs_dir, 0.03)
    by_tau = {s["reduced_volume"]: s for s in eq["summary"]}
    assert by_tau[TAU_EQ]["energy_limit"] == pytest.approx(
        1.01 * reference_reduced_energy(TAU_EQ, "prolate"), rel=1e-6)
    assert by_tau[TAU_EQ]["within_tolerance"] and by_tau[TAU_EQ]["shape_ok"]
    assert by_tau[0.95]["relative_error"] == pytest.approx(-0.1, abs=1e-6)
    assert not by_tau[0.95]["within_tolerance"]
    # the error at the shape's own reduced volume uses the reference at τ_meas, not at nominal τ
    for row in (r for r in eq["rows"] if r["status"] == "completed"):
        tau_meas = row["measured_reduced_volume"]
        expected = row["energy"] / float(reference_reduced_energy(tau_meas, row["branch"])) - 1
        assert row["error_at_measured"] == pytest.approx(expected, rel=1e-9)
    oblate = next(s for s in eq["summary"] if s["label"] == "oblate")
    assert oblate["shape_class"] == "oblate" and oblate["shape_ok"]
    assert oblate["variant_ok"] is False                    # convex, a discocyte is expected
    disc = next(s for s in eq["summary"] if s["initial_shape"] == "discocyte")
    assert disc["label"] == "oblate, from discocyte" and disc["branch"] == "oblate"
    assert disc["widths"] == [0.2, 0.1] and oblate["widths"] == [0.2]
    assert disc["reference"] == pytest.approx(float(reference_reduced_energy(0.8, "oblate")))
    assert disc["relative_error"] == pytest.approx(0.02, abs=1e-9)
    assert disc["variant_ok"] is True and disc["shape_variant"] == "discocyte"
    assert disc["dimple"] == pytest.approx(0.25, abs=0.02)  # the start's dimple depth
    assert not disc["in_tolerance_range"]                   # the criterion is the prolate branch
    assert by_tau[TAU_EQ]["variant_ok"] is None             # no variant expected on the prolate branch
    errors = by_tau[TAU_EQ]["errors_at_measured"]
    slope, intercept = np.polyfit(WIDTHS, errors, 1)
    assert by_tau[TAU_EQ]["error_at_measured_limit"] == pytest.approx(intercept, abs=1e-9)


def test_build_report(tmp_path):
    plan, runs_dir, bisections = _plan_and_runs(tmp_path)
    report = tmp_path / "docs" / "validation.md"
    figures = tmp_path / "docs" / "validation"
    # the same search at a second width, with a lower threshold: the report takes ε → 0
    finer = {**bisections[0], "name": "tau0.9-eps0.15", "final_bracket": [4.0, 5.0],
             "parameters": {**bisections[0]["parameters"], "interface_width": 0.15}}
    bisections = [*bisections, finer]
    build_report(VCONFIG, plan, runs_dir, bisections, report, figures, notes="Extra notes.")
    text = report.read_text()
    # coupling 1/(λ_c − 1): 1/4.75 at ε = 0.2, 1/3.5 at 0.15 → 0.5113 at ε = 0 → λ_c = 2.96
    assert ("**ε → 0 of the threshold** at τ = 0.9, C_κ = 2: bisection estimates 5.75, 4.5"
            in text)
    assert "gives λ_c(ε → 0) = **2.96** (bisection)" in text
    for heading in ("## Summary", "## 1. Sphere at rest", "## 2. Equilibrium shapes",
                    "## 3. Tank-treading", "## 4. Tumbling threshold", "## 5. Local inextensibility",
                    "## Interpretation", "## Scope of this run"):
        assert heading in text, heading
    for name in ("sphere", "equilibrium_energy", "tank_treading", "tumbling_bisection",
                 "inextensibility"):
        path = figures / f"{name}.png"
        assert path.exists() and path.stat().st_size > 5000, name
        assert f"](validation/{name}.png)" in text
    assert "1 of 2 prolate points" in text                  # τ = 0.85 passes, τ = 0.95 fails
    assert ("the discocyte expected on the oblate branch is missing (convex) at τ = 0.8 from the "
            "oblate start; the discocyte forms at τ = 0.8 from the discocyte start" in text)
    assert "| oblate, from discocyte | 0.8 | 0.2, 0.1 |" in text
    assert "-10.0 %" in text                                # the τ = 0.95 error
    assert "missing" in text                                # the run without a file
    assert "θ falls as τ falls: **yes** (ε → 0), **yes** (finest width;" in text
    assert "had not settled" not in text                    # settled: classified tank-treading
    assert "| 0.9 | 0.5 | 0.2 | 16 | 4 | 9.98 | 28.0° | 0.00 | 28.0° | ε = 0.2 only | 27.0° |" in text
    assert "λ_c ∈ [5, 6.5], estimate **5.75 ± 0.75** (provisional)" in text
    assert "Steady max local stretch falls as ε falls: **yes**" in text
    assert "steady area drift per τ_κ falls as ε falls: **yes** (whole run: yes and no)" in text


def test_steady_inextensibility_separates_the_tension_start_up_from_the_steady_drift():
    # A(t)/A(0) = 1 − 0.004 (1 − e^{−t/0.1}) − 0.001 t: a start-up loss of 0.4 % and a steady
    # drift of −0.1 %/τ_κ; stretch 1/(1 + 10 t), largest after the split at t = 0.75
    time = np.linspace(0.0, 1.5, 76)
    area = 13.0 * (1.0 - 0.004 * (1.0 - np.exp(-time / 0.1)) - 0.001 * time)
    stretch = 1.0 / (1.0 + 10.0 * time)
    out = steady_inextensibility(time, area, stretch)
    assert out["steady_area_drift_rate"] == pytest.approx(-0.001, rel=0.03)
    late = time >= 0.75
    assert out["steady_max_stretch"] == pytest.approx(stretch[late].max())
    first_late = np.argmax(late)
    assert out["startup_area_change"] == pytest.approx(area[first_late - 1] / 13.0 - 1.0)
    assert out["startup_area_change"] == pytest.approx(-0.0047, abs=2e-4)
    # too short a series gives NaN, not a fit through two points
    short = steady_inextensibility(time[:3], area[:3], stretch[:3])
    assert all(np.isnan(v) for v in short.values())


def test_box_size_limit_removes_the_volume_fraction_correction():
    from analysis.validation import box_size_limit

    boxes = np.array([4.8, 6.0, 7.5])
    fit = box_size_limit(boxes, 0.47 - 3.3 / boxes**3)
    assert fit["value"] == pytest.approx(0.47, rel=1e-9)
    assert fit["slope"] == pytest.approx(-3.3, rel=1e-9) and fit["points"] == 3
    # a 1/L law is not removed: the limit of 0.47 − 0.5/L misses 0.47 by far more than a 1/L³ law
    wrong = box_size_limit(boxes, 0.47 - 0.5 / boxes)
    assert abs(wrong["value"] - 0.47) > 0.02
    # one box size (or missing values) gives no limit
    assert math.isnan(box_size_limit([6.0, 6.0], [0.4, 0.41])["value"])
    assert math.isnan(box_size_limit([6.0, 7.5], [0.4, math.nan])["value"])


def test_threshold_limit_extrapolates_the_coupling_not_the_threshold():
    from analysis.validation import threshold_width_limit

    # a coupling r·f2 = 1/(λ_c − 1) linear in ε, c(ε) = 0.2 − 0.7 ε: λ_c(0) = 6, λ_c(0.2) ≈ 17.7,
    # λ_c(0.15) ≈ 11.5; a straight line through λ_c itself would give a negative limit
    def item(eps, bracketed=True, tau=0.9):
        lam_c = 1.0 + 1.0 / (0.2 - 0.7 * eps)
        return {"parameters": {"reduced_volume": tau, "capillary_number": 2.0,
                               "interface_width": eps},
                "estimate": lam_c, "bracketed": bracketed, "provisional": True,
                "keller_skalak_fit": {"estimate": lam_c + 0.5},
                "keller_skalak": 5.27, "small_deformation": 2.14}

    (group,) = threshold_width_limit([item(0.2), item(0.15), item(0.25, tau=0.8)])
    assert group["interface_width"] == [0.2, 0.15]
    assert group["limit"] == pytest.approx(6.0, rel=1e-9)
    assert 6.0 < group["keller_skalak_fit_limit"] < 7.0
    assert group["provisional"]
    # a search whose bracket missed the threshold gives no limit; one width gives no group
    (group,) = threshold_width_limit([item(0.2), item(0.15, bracketed=False)])
    assert math.isnan(group["limit"]) and math.isfinite(group["keller_skalak_fit_limit"])
    assert threshold_width_limit([item(0.2)]) == []


def test_keller_skalak_threshold_fit_recovers_the_constants_of_synthetic_b():
    from analysis.validation import fit_keller_skalak_threshold

    r, f2 = 0.56, 0.14
    lam = np.array([5.5, 12.75, 20.0])
    b = r + (1 - r * r) / (r * (1 + f2 * (lam - 1)))
    fit = fit_keller_skalak_threshold(lam, b)
    assert fit["r"] == pytest.approx(r, rel=1e-4) and fit["f2"] == pytest.approx(f2, rel=1e-4)
    assert fit["estimate"] == pytest.approx(1 + 1 / (r * f2), rel=1e-4)
    # one finite B is not enough for two constants
    assert math.isnan(fit_keller_skalak_threshold([5.5, 9.0], [1.3, math.nan])["estimate"])
