"""Figures from a small synthetic sweep and the equilibrium catalog from synthetic run files."""

import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from synthetic_runs import (
    cup_phi,
    ellipsoid_phi,
    oblate_axes,
    prolate_axes,
    synthetic_sweep,
    write_run,
)

from analysis.catalog import build_catalog
from analysis.phase_diagram import make_all_figures, plot_angle, plot_regime_map
from analysis.plotting import axis_label
from analysis.reference import reference_reduced_energy
from analysis.sweep import open_sweep, write_sweep


def assert_figures(paths):
    assert paths, "no figure written"
    for path in paths:
        assert path.exists() and path.stat().st_size > 2000, path
    for path in paths:  # the stem may hold a dot of its own ("..._tau0.9")
        assert all((path.parent / f"{path.stem}.{fmt}").exists() for fmt in ("png", "svg"))


def test_make_all_figures_from_a_small_sweep(tmp_path):
    sweep = synthetic_sweep(reduced_volume=(0.9,), capillary_number=(0.0, 1.0),
                            viscosity_ratio=(1.0, 3.0, 8.0), interface_width=(0.1, 0.2),
                            missing=[(0, 0, 2, 0)], failed=[(0, 1, 1, 1)])
    paths = make_all_figures(sweep, tmp_path)
    assert_figures(paths)
    names = {p.stem for p in paths}
    assert "sweep_overview" in names
    assert "regime_map_viscosity_ratio_vs_capillary_number" in names
    assert "inclination_angle_vs_viscosity_ratio" in names
    assert "tumbling_period_vs_viscosity_ratio" in names
    assert "extrapolation_interface_width" in names
    assert "inclination_angle_extrapolated_vs_viscosity_ratio" in names
    # τ has one value: no figure over it; only C_κ = 1 has a steady angle: no curve against C_κ
    assert not any("vs_reduced_volume" in n for n in names)
    assert "inclination_angle_vs_capillary_number" not in names
    svg = (tmp_path / "regime_map_viscosity_ratio_vs_capillary_number.svg").read_text()
    assert "Keller" in svg  # the theory threshold is drawn and labelled
    assert "not run" not in svg  # a cell without a run is just empty
    overview = (tmp_path / "sweep_overview.svg").read_text()
    assert "Sweep of 11 runs" in overview and "not run" not in overview  # 12 cells, 1 missing


def test_figures_on_a_sweep_with_missing_cells_skip_the_empty_maps(tmp_path):
    # λ = 8 was run at ε = 0.2 only: the maps at the finest ε = 0.1 have nothing at λ = 8
    missing = [(i, j, 1, 0) for i in range(2) for j in range(2)]
    sweep = synthetic_sweep(reduced_volume=(0.8, 0.9), capillary_number=(0.0, 1.0),
                            viscosity_ratio=(1.0, 8.0), interface_width=(0.1, 0.2),
                            missing=missing)
    assert sweep.sizes["run"] == 12
    paths = make_all_figures(sweep, tmp_path)
    assert_figures(paths)
    names = {p.stem for p in paths}
    assert "regime_map_reduced_volume_vs_capillary_number_lambda1" in names
    assert "regime_map_reduced_volume_vs_capillary_number_lambda8" not in names
    assert "regime_map_viscosity_ratio_vs_capillary_number_tau0.8" in names
    assert "extrapolation_interface_width" in names
    assert "Sweep of 12 runs" in (tmp_path / "sweep_overview.svg").read_text()


def test_a_one_point_sweep_from_a_sweep_file_still_gets_an_overview(tmp_path):
    sweep = synthetic_sweep(reduced_volume=(0.9,), capillary_number=(1.0,),
                            viscosity_ratio=(1.0,), interface_width=(0.2,))
    write_sweep(sweep, tmp_path / "sweep.nc")  # as the workflow hands it over
    with open_sweep(tmp_path / "sweep.nc") as stored:
        paths = make_all_figures(stored.load(), tmp_path / "figures")
    assert {p.name for p in paths} == {"sweep_overview.png", "sweep_overview.svg"}


def test_regime_map_requires_the_other_axes_fixed(tmp_path):
    sweep = synthetic_sweep(reduced_volume=(0.8, 0.9), capillary_number=(1.0, 2.0),
                            viscosity_ratio=(1.0, 8.0), interface_width=(0.2,))
    with pytest.raises(ValueError, match="reduced_volume: has 2 values"):
        plot_regime_map(sweep, "capillary_number", "viscosity_ratio", tmp_path / "m")
    with pytest.raises(ValueError, match="reduced_volume = 0.85: not a value"):
        plot_regime_map(sweep, "capillary_number", "viscosity_ratio", tmp_path / "m",
                        reduced_volume=0.85)
    paths = plot_regime_map(sweep, "reduced_volume", "viscosity_ratio", tmp_path / "m",
                            capillary_number=2.0)
    assert_figures(paths)


def test_angle_against_reduced_volume_with_theory(tmp_path):
    sweep = synthetic_sweep(reduced_volume=(0.8, 0.85, 0.9, 0.95), capillary_number=(1.0,),
                            viscosity_ratio=(1.0,), interface_width=(0.2,), angle_slope=0.0)
    paths = plot_angle(sweep, "reduced_volume", tmp_path / "theta_tau")
    assert_figures(paths)
    assert "small deformation" in (tmp_path / "theta_tau.svg").read_text()


def test_axis_labels_come_from_attributes():
    sweep = synthetic_sweep(interface_width=(0.2,))
    assert axis_label(sweep["viscosity_ratio"]) == r"viscosity ratio, $\lambda$"
    assert axis_label(sweep["interface_width"]) == r"interface width, $\epsilon$ ($R$)"
    assert axis_label(sweep["inclination_angle"]) == r"steady inclination angle, $\theta$ (deg)"
    custom = xr.DataArray([1.0], dims="q", name="q", attrs={"long_name": "thing", "units": "m"})
    assert axis_label(custom) == "thing (m)"


def test_build_catalog(tmp_path):
    t = np.arange(0.0, 4.0, 0.02)
    runs = tmp_path / "runs"
    runs.mkdir()
    paths = []
    for branch, axes in (("prolate", prolate_axes(0.9)), ("oblate", oblate_axes(0.9))):
        for eps in (0.15, 0.2):
            energy = 8 * np.pi * reference_reduced_energy(0.9, branch) * (1 + 0.5 * eps)
            energy = energy * (1 + 0.1 * np.exp(-t / 0.3))
            paths.append(write_run(
                runs / f"{branch}_{eps}.nc", reduced_volume=0.9, capillary_number=0.0,
                interface_width=eps, time=t, bending_energy=energy, initial_shape=branch,
                phi_final=ellipsoid_phi(24, 4.0, axes, eps)))
    paths.append(write_run(runs / "cup.nc", reduced_volume=0.6, capillary_number=0.0,
                           interface_width=0.15, time=t, initial_shape="stomatocyte",
                           phi_final=cup_phi(24, 4.0, 0.15, outer=1.25, inner=0.8)))
    paths.append(write_run(runs / "sheared.nc", capillary_number=1.0, time=t))
    broken = runs / "broken.nc"
    broken.write_bytes(b"\x00" * 100)
    paths.append(broken)

    catalog = build_catalog(paths, tmp_path / "catalog")
    out = tmp_path / "catalog"
    for name in ("catalog.nc", "catalog.csv", "shapes.png", "shapes.svg",
                 "energy_vs_reduced_volume.png", "energy_vs_reduced_volume.svg"):
        assert (out / name).stat().st_size > 500, name

    table = pd.read_csv(out / "catalog.csv")
    assert len(table) == 6  # the sheared run is not in the catalog
    rows = table.set_index("run_id")
    assert rows.loc["broken", "status"] == "failed"
    assert "broken.nc" in rows.loc["broken", "regime_reason"]
    assert rows.loc["prolate_0.15", "shape_class"] == "prolate"
    assert rows.loc["oblate_0.2", "shape_class"] == "oblate"
    assert rows.loc["cup", "shape_class"] == "stomatocyte"
    assert rows.loc["prolate_0.15", "regime"] == "equilibrium"
    assert rows.loc["prolate_0.15", "reduced_bending_energy"] == pytest.approx(
        1.1896 * 1.075, rel=1e-3)
    assert rows.loc["oblate_0.2", "reference_reduced_bending_energy"] == pytest.approx(1.2179,
                                                                                      abs=1e-4)
    assert rows.loc["prolate_0.2", "asphericity"] > 0.05

    back = xr.open_dataset(out / "catalog.nc").load()
    assert back.sizes["run"] == 6 and back["semi_axes"].dims == ("run", "axis")
    assert list(back["run_id"].values) == list(catalog["run_id"].values)
    assert all(isinstance(v, str) for v in back["shape_class"].values)
    assert math.isfinite(float(back["semi_axes"].sel(run=1, axis=0)))
