"""Equilibrium-shape catalog from the runs without flow (``capillary_number`` = 0).

For each such run (docs/analysis.md, the equilibrium-shape catalog): the initial branch (the run's
``initial_shape``), the shape class of the final state (analysis.shape_classes), E_b/(8πκ) (final
``bending_energy`` over 8π), the semi-axes, asphericity, convexity, the measured reduced volume of
the φ = 0 surface, the regime check (equilibrium = settled energy) and the reference energy of the
same branch at the measured reduced volume (analysis.reference).

Outputs in ``out_dir``: ``catalog.nc`` and ``catalog.csv`` (one row per run), ``crossings.csv``
(where two branches exchange the ground state, :mod:`analysis.branch_crossings`),
``sharp_limit.csv`` (the ε → 0 energies of every branch and τ relaxed at two or more widths against
the reference, :mod:`analysis.catalog_limits`), ``shapes.png``/
``.svg`` (φ = 0 isosurfaces in their principal frame, one column per reduced volume, one row per
branch, as Figs 1–2 of Biben, Kassner & Misbah 2005; the surfaces are rasterised inside the SVG to
keep it small) and ``energy_vs_reduced_volume.png``/``.svg`` (with the reference curves and, where
a shape was computed at several ε, its ε → 0 extrapolation).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from analysis import files, plotting
from analysis.branch_crossings import catalog_crossings
from analysis.catalog_limits import relaxed_on_branch, sharp_interface_limits
from analysis.inclination import grid_spacing
from analysis.reference import (
    BRANCHES,
    equilibrium_reference,
    reference_branch,
    reference_reduced_energy,
)
from analysis.regimes import classify
from analysis.runfile import RunFileError, open_run, reduced_volume_deviation, run_parameter
from analysis.shape_classes import describe_shape, principal_frame_mesh
from analysis.variables import attributes
from vesiclecore.provenance import unit_attributes

__all__ = ["CATALOG_TABLE", "NOT_RUN_FILE", "NOT_RUN_COLUMNS", "build_catalog", "read_catalog",
           "read_not_run", "catalog_row", "run_catalog_row", "unreadable_row", "plot_shapes",
           "plot_energy"]

log = logging.getLogger(__name__)

_NO_FLOW = 1e-12
_FLOAT_COLUMNS = (
    "reduced_volume",
    "interface_width",
    "viscosity_ratio",
    "final_reduced_volume",
    "reduced_volume_deviation",
    "reduced_bending_energy",
    "reference_reduced_bending_energy",
    "semi_axis_1",
    "semi_axis_2",
    "semi_axis_3",
    "asphericity",
    "triaxiality",
    "convexity",
    "dimple",
    "asymmetry",
    "grid_points",
    "box_length",
    "end_time",
    "wall_time",
)
#: The catalog's table, one row per run, in the output directory of :func:`build_catalog`.
CATALOG_TABLE = "catalog.csv"
#: The runs of a catalog config not (yet) run, beside a catalog built from the finished ones
#: (the workflow's rule ``catalog_so_far``), and its columns.
NOT_RUN_FILE = "not_run.csv"
NOT_RUN_COLUMNS = ("run_id", "branch", "reduced_volume", "interface_width")
_STRING_COLUMNS = ("run_id", "branch", "status", "regime", "regime_reason", "shape_class",
                   "shape_variant", "source_file")


def _empty_row(path: Path) -> dict:
    row = {name: math.nan for name in _FLOAT_COLUMNS}
    row.update({name: "" for name in _STRING_COLUMNS})
    row["run_id"] = path.stem
    row["source_file"] = str(path)
    return row


def catalog_row(path) -> tuple[dict | None, tuple | None]:
    """Return (row, display mesh) of the run file ``path``; (None, None) if the run has flow.

    An unreadable file gives a row with status ``failed`` and the reason, and no mesh
    (:func:`unreadable_row`); a readable one is :func:`run_catalog_row` of the open file.
    """
    path = Path(path)
    try:
        ds = open_run(path)
    except RunFileError as error:
        log.warning("catalog: %s", error)
        return unreadable_row(path, str(error)), None
    with ds:
        return run_catalog_row(ds, path)


def unreadable_row(path, reason: str) -> dict:
    """The catalog row of a run file that could not be opened: status and regime ``failed``,
    ``regime_reason`` the ``reason``, every measure NaN or empty."""
    row = _empty_row(Path(path))
    row.update(status="failed", regime="failed", regime_reason=reason)
    return row


def run_catalog_row(ds: xr.Dataset, path) -> tuple[dict | None, tuple | None]:
    """Return (row, display mesh) of a run file already open (:func:`analysis.runfile.open_run`)
    at ``path``; (None, None) if the run has flow.

    The row holds the branch, status, parameters, regime, E_b/(8πκ), the shape measures and class
    of the final phase field, the measured reduced volume and the reference energy (columns of
    the catalog; lengths in R). A failed run, one without a final phase field or one whose shape
    cannot be measured gives the row so far and no mesh; the mesh is (vertices (R) in the
    principal frame, faces). The dataset is read, not closed.
    """
    path = Path(path)
    row = _empty_row(path)
    capillary = float(run_parameter(ds, "capillary_number"))
    if capillary > _NO_FLOW:
        return None, None
    row.update(
        run_id=str(ds.attrs.get("run_id", path.stem)),
        branch=str(ds.attrs.get("initial_shape", "")),
        status=str(ds.attrs["status"]),
        reduced_volume=float(run_parameter(ds, "reduced_volume")),
        interface_width=float(run_parameter(ds, "interface_width")),
        viscosity_ratio=float(run_parameter(ds, "viscosity_ratio")),
        grid_points=float(ds.attrs.get("grid_points", math.nan)),
        box_length=float(ds.attrs.get("box_length", math.nan)),
        end_time=float(ds.attrs.get("final_time", math.nan)),
        wall_time=float(ds.attrs.get("wall_time_seconds", math.nan)),
    )
    result = classify(ds)
    row.update(regime=result.regime, regime_reason=result.reason)
    if row["status"] == "failed":
        return row, None
    energy = np.asarray(ds["bending_energy"].values, dtype=float)
    energy = energy[np.isfinite(energy)]
    if energy.size:
        row["reduced_bending_energy"] = float(energy[-1] / (8.0 * math.pi))
    phi = ds["phi_final"].values if "phi_final" in ds else (
        ds["phi"].isel(snapshot=-1).values if "phi" in ds else None)
    if phi is None:
        row["regime_reason"] += "; no final phase field"
        return row, None
    h = grid_spacing(ds)
    try:
        shape = describe_shape(phi, h)
        mesh = principal_frame_mesh(phi, h)
    except ValueError as error:
        row["regime_reason"] += f"; shape not measured: {error}"
        return row, None
    measured = np.asarray(ds["reduced_volume_measured"].values, dtype=float)
    measured = measured[np.isfinite(measured)]
    row.update(
        final_reduced_volume=float(measured[-1]) if measured.size else shape.reduced_volume,
        reduced_volume_deviation=reduced_volume_deviation(ds),
        semi_axis_1=shape.semi_axes[0],
        semi_axis_2=shape.semi_axes[1],
        semi_axis_3=shape.semi_axes[2],
        asphericity=shape.asphericity,
        triaxiality=shape.triaxiality,
        convexity=shape.convexity,
        dimple=shape.dimple,
        asymmetry=shape.asymmetry,
        shape_class=shape.shape_class,
        shape_variant=shape.variant,
    )
    if reference_branch(row["branch"]) is not None:
        row["reference_reduced_bending_energy"] = reference_reduced_energy(
            row["final_reduced_volume"], reference_branch(row["branch"]))
    return row, mesh


_DESCRIPTIONS = {
    "reduced_volume": attributes("reduced_volume"),
    "interface_width": attributes("interface_width"),
    "viscosity_ratio": attributes("viscosity_ratio"),
    "final_reduced_volume": attributes("final_reduced_volume"),
    "reduced_volume_deviation": attributes("reduced_volume_deviation"),
    "reduced_bending_energy": attributes("reduced_bending_energy"),
    "reference_reduced_bending_energy": {
        "long_name": "reference E_b/(8 pi kappa) of the branch at the measured reduced volume "
                     "(docs/references.md, section 2)", "units": "1"},
    "semi_axes": attributes("semi_axes"),
    "asphericity": attributes("asphericity"),
    "triaxiality": {"long_name": "triaxiality (a1^2 - a2^2)/(a1^2 - a3^2)", "units": "1"},
    "convexity": attributes("convexity"),
    "dimple": {"long_name": "1 - centre/largest thickness along the shortest principal axis",
               "units": "1"},
    "asymmetry": {"long_name": "largest |skewness| of the interior along a principal axis",
                  "units": "1"},
    "grid_points": {"long_name": "grid points per side", "units": "1"},
    "box_length": {"long_name": "box side L", **unit_attributes("R")},
    "end_time": attributes("end_time"),
    "wall_time": attributes("wall_time"),
    "run_id": attributes("run_id"),
    "branch": {"long_name": "initial shape (branch)"},
    "status": attributes("status"),
    "regime": {"long_name": "regime (equilibrium: energy settled)"},
    "regime_reason": attributes("regime_reason"),
    "shape_class": attributes("shape_class"),
    "shape_variant": {"long_name": "shape variant (convex, discocyte, dumbbell, cup, triaxial)"},
    "source_file": {"long_name": "run file"},
}


def _dataset(frame: pd.DataFrame) -> xr.Dataset:
    n = len(frame)
    data = {}
    for name in _FLOAT_COLUMNS:
        if name.startswith("semi_axis_"):
            continue
        data[name] = ("run", frame[name].to_numpy(dtype=float), _DESCRIPTIONS[name])
    axes = frame[["semi_axis_1", "semi_axis_2", "semi_axis_3"]].to_numpy(dtype=float)
    data["semi_axes"] = (("run", "axis"), axes.reshape(n, 3), _DESCRIPTIONS["semi_axes"])
    for name in _STRING_COLUMNS:
        data[name] = ("run", frame[name].astype(str).to_numpy(dtype=object), _DESCRIPTIONS[name])
    ds = xr.Dataset(data, coords={"run": np.arange(n), "axis": np.arange(3)})
    ds.attrs.update({
        "Conventions": "CF-1.10",
        "title": "vesicle-sweeps: equilibrium shape catalog (capillary_number = 0)",
        "reference": "analysis/data/equilibrium_shapes_c0.csv (docs/references.md, section 2)",
    })
    return ds


def build_catalog(run_paths, out_dir) -> xr.Dataset:
    """Build the equilibrium-shape catalog of the runs with ``capillary_number`` = 0.

    Parameters
    ----------
    run_paths : run files; those with flow are ignored, unreadable ones are listed as failed.
    out_dir : output directory (created).

    Returns
    -------
    The catalog dataset (dim ``run``), also written to ``out_dir/catalog.nc`` with
    ``catalog.csv``, ``crossings.csv``, ``sharp_limit.csv``, ``shapes.png``/``.svg`` and
    ``energy_vs_reduced_volume.png``/``.svg``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows, meshes = [], []
    for path in run_paths:
        row, mesh = catalog_row(path)
        if row is None:
            log.debug("catalog: %s has flow, skipped", path)
            continue
        rows.append(row)
        meshes.append(mesh)
    frame = pd.DataFrame(rows, columns=[*_STRING_COLUMNS, *_FLOAT_COLUMNS])
    order = frame.sort_values(["branch", "reduced_volume", "interface_width"],
                              ascending=[True, False, True]).index
    frame = frame.loc[order].reset_index(drop=True)
    meshes = [meshes[i] for i in order]
    log.info("catalog: %d runs without flow", len(frame))
    ds = _dataset(frame)
    encoding = {name: {"dtype": str} for name in _STRING_COLUMNS}
    files.write_netcdf(ds, out / "catalog.nc", encoding=encoding)
    files.write_csv(frame, out / CATALOG_TABLE)
    crossings = catalog_crossings(frame)
    files.write_csv(crossings, out / "crossings.csv")
    limits = sharp_interface_limits(frame)
    files.write_csv(limits, out / "sharp_limit.csv")
    plot_shapes(frame, meshes, out / "shapes")
    plot_energy(frame, out / "energy_vs_reduced_volume", crossings, limits)
    return ds


def read_catalog(path) -> pd.DataFrame:
    """Read ``catalog.csv`` of :func:`build_catalog` back into the frame it was written from
    (text columns as strings, an empty cell as ""; the other columns as floats).

    A missing file is a FileNotFoundError that names it; a file without the catalog's columns a
    ValueError naming those missing."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no shape catalog there (build it with `snakemake "
                                "results/catalog --configfile config/catalog.yaml`, or "
                                "`catalog_so_far` for the runs finished so far)")
    frame = pd.read_csv(path, dtype={name: str for name in _STRING_COLUMNS},
                        keep_default_na=False, na_values={name: ["", "nan", "NaN"]
                                                          for name in _FLOAT_COLUMNS})
    missing = [name for name in (*_STRING_COLUMNS, *_FLOAT_COLUMNS) if name not in frame]
    if missing:
        raise ValueError(f"{path}: not a shape catalog, columns missing: {', '.join(missing)}")
    frame[list(_FLOAT_COLUMNS)] = frame[list(_FLOAT_COLUMNS)].astype(float)
    return frame


def read_not_run(catalog_dir) -> pd.DataFrame:
    """The runs not yet run beside the catalog in ``catalog_dir`` (:data:`NOT_RUN_FILE`; columns
    :data:`NOT_RUN_COLUMNS`); an empty frame when the catalog lists none (a complete one)."""
    path = Path(catalog_dir) / NOT_RUN_FILE
    if not path.is_file():
        return pd.DataFrame(columns=list(NOT_RUN_COLUMNS))
    return pd.read_csv(path, dtype={"run_id": str, "branch": str})


# --------------------------------------------------------------------------- figures


def _shade(vertices, faces, color=(0.55, 0.7, 0.9)):
    normals = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]],
                       vertices[faces[:, 2]] - vertices[faces[:, 0]])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    light = np.array([-0.4, -0.5, 0.77])
    light /= np.linalg.norm(light)
    intensity = 0.35 + 0.65 * np.clip(normals @ light, 0.0, 1.0)
    return np.clip(np.outer(intensity, color), 0.0, 1.0)


def plot_shapes(frame: pd.DataFrame, meshes, path_stem) -> list:
    """Draw the φ = 0 surfaces: columns by reduced volume (descending), rows by branch.

    Where a (branch, reduced volume) was run at several ε, the finest ε is shown.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    have = [i for i, m in enumerate(meshes) if m is not None]
    if not have:
        fig, (ax,) = plotting.new_figure()
        ax.text(0.5, 0.5, "no equilibrium shape to show", ha="center", va="center")
        ax.set_axis_off()
        return plotting.save_figure(fig, path_stem)
    sub = frame.loc[have]
    branches = sorted(sub["branch"].unique(),
                      key=lambda b: (BRANCHES.index(b) if b in BRANCHES else len(BRANCHES), b))
    volumes = sorted(sub["reduced_volume"].unique(), reverse=True)
    extent = max(float(np.abs(meshes[i][0]).max()) for i in have)
    fig = plotting.blank_figure(2.4 * len(volumes) + 0.6, 2.5 * len(branches) + 0.4)
    for r, branch in enumerate(branches):
        for c, volume in enumerate(volumes):
            ax = fig.add_subplot(len(branches), len(volumes), r * len(volumes) + c + 1,
                                 projection="3d")
            ax.set_axis_off()
            candidates = sub[(sub["branch"] == branch) & (sub["reduced_volume"] == volume)]
            if candidates.empty:
                continue
            i = int(candidates.sort_values("interface_width").index[0])
            vertices, faces = meshes[i]
            poly = Poly3DCollection(vertices[faces], facecolors=_shade(vertices, faces),
                                    edgecolors="none", rasterized=True)
            ax.add_collection3d(poly)
            for setter in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
                setter(-extent, extent)
            ax.set_box_aspect((1, 1, 1), zoom=1.5)
            ax.view_init(elev=20, azim=-65)
            row = frame.loc[i]
            ax.set_title(
                f"{branch}, $\\tau$ = {volume:g} (meas. {row['final_reduced_volume']:.3f})\n"
                f"{row['shape_class']} ({row['shape_variant']}), "
                f"$E_b/8\\pi\\kappa$ = {row['reduced_bending_energy']:.3f}",
                fontsize="x-small",
            )
    fig.suptitle("Equilibrium shapes ($C_\\kappa$ = 0), $\\phi$ = 0 isosurfaces", fontsize="small")
    return plotting.save_figure(fig, path_stem)


def plot_energy(frame: pd.DataFrame, path_stem, crossings: pd.DataFrame | None = None,
                limits: pd.DataFrame | None = None, formats=None) -> list:
    """Plot E_b/(8πκ) against the measured reduced volume with the reference branches, the ε → 0
    limits (:func:`analysis.catalog_limits.sharp_interface_limits` of ``frame`` unless given)
    and the branch crossings (:mod:`analysis.branch_crossings`) at the finest width or ε → 0
    beside the published ones; written as ``path_stem.png`` and ``.svg`` (or ``formats``)."""
    if limits is None:
        limits = sharp_interface_limits(frame)
    fig, (ax,) = plotting.new_figure(width_per_panel=9.0, height_per_panel=4.8)
    table = equilibrium_reference()
    styles = {"prolate": ("#1f77b4", "o"), "oblate": ("#d62728", "s"),
              "stomatocyte": ("#9467bd", "D")}
    v_fine = np.linspace(table["reduced_volume"].min(), 1.0, 200)
    for branch in BRANCHES:
        color, marker = styles[branch]
        ax.plot(v_fine, reference_reduced_energy(v_fine, branch), "-", color=color, lw=1,
                alpha=0.6)
        ax.plot(table["reduced_volume"], table[f"{branch}_reduced_energy"], marker, color=color,
                ms=3, alpha=0.6, label=f"{branch}, reference (axisymmetric minimisation)")
    ok = relaxed_on_branch(frame)
    off_branch = frame[np.isfinite(frame["reduced_bending_energy"].to_numpy(dtype=float))
                    & ~frame.index.isin(ok.index)]  # finite energy, yet on no branch
    if not off_branch.empty:  # on no branch: shown, but not fitted or interpolated
        ax.plot(off_branch["final_reduced_volume"], off_branch["reduced_bending_energy"], "x",
                color="0.4", label="pinched (neck closed or split), on no branch")
    for branch, group in ok.groupby("branch"):
        # a branch is drawn like its reference branch (the discocyte start like the oblate one)
        color, marker = styles.get(reference_branch(branch) or branch, ("#2ca02c", "^"))
        eps_values = sorted(group["interface_width"].unique())
        for k, eps in enumerate(eps_values):
            points = group[group["interface_width"] == eps]
            ax.plot(points["final_reduced_volume"], points["reduced_bending_energy"], marker,
                    color=color, alpha=1.0 - 0.5 * k / max(1, len(eps_values) - 1) ** 1,
                    mfc=color if k == 0 else "none",
                    label=f"{branch}, $\\epsilon$ = {eps:g}")
        limit = limits[(limits["branch"] == branch)
                       & np.isfinite(limits["sharp_energy"].to_numpy(dtype=float))
                       & np.isfinite(limits["sharp_reduced_volume"].to_numpy(dtype=float))]
        if not limit.empty:
            errors = limit["sharp_energy_error"].to_numpy(dtype=float)
            ax.errorbar(limit["sharp_reduced_volume"], limit["sharp_energy"],
                        yerr=np.where(np.isfinite(errors), errors, 0.0), fmt="*", ms=10,
                        color=color, capsize=3, label=f"{branch}, $\\epsilon\\to 0$")
    if crossings is not None and not crossings.empty:
        for (first, second), found in crossings.groupby(["first", "second"]):
            finest = found.sort_values("interface_width").iloc[0]
            label = ("ε → 0" if finest["interface_width"] == 0.0
                     else f"ε = {finest['interface_width']:g}")
            ax.axvspan(finest["reduced_volume"] - finest["uncertainty"],
                       finest["reduced_volume"] + finest["uncertainty"], color="0.5", alpha=0.25,
                       lw=0, label=f"{first}/{second} crossing, {label}: "
                                   f"{finest['reduced_volume']:.3f} ± {finest['uncertainty']:.3f}")
            ax.axvline(finest["published"], color="0.3", ls=":", lw=1,
                       label=f"{first}/{second}, Seifert, Berndl & Lipowsky (1991): "
                             f"{finest['published']:g}")
    if ok.empty and off_branch.empty:
        ax.text(0.5, 0.5, "no equilibrium run with an energy", ha="center", va="center",
                transform=ax.transAxes)
    ax.set_xlabel("reduced volume of the $\\phi$ = 0 surface, $\\tau$")
    ax.set_ylabel("bending energy, $E_b/8\\pi\\kappa$")
    ax.set_title("Equilibrium bending energy ($c_0$ = 0)", fontsize="medium")
    # beside the axes: a legend of every branch and width would hide the high-τ points
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    return plotting.save_figure(fig, path_stem, formats=formats)
