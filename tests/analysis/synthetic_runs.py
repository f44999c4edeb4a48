"""Synthetic phase fields and run files that follow docs/interfaces.md, for the analysis tests.

Phase fields are φ = tanh(d/(√2 ε)) with d the Euclidean signed distance (positive outside) to an
ellipsoid (closest-point root by bisection, Eberly's method) or to a constructive shape (cup,
discocyte) built with the usual min/max rules for unions and differences.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from vesiclecore.io import RUN_FILE_VERSION

SQRT2 = math.sqrt(2.0)
TWENTY_FIVE_DEGREES = math.radians(25.0)


def cell_coordinates(n: int, box_length: float) -> np.ndarray:
    """Cell centres (R), origin at the box centre, as in vesiclecore.shape_measures."""
    h = box_length / n
    return (np.arange(n) - (n - 1) / 2.0) * h


def _grid(n, box_length):
    c = cell_coordinates(n, box_length)
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    return x, y, z


def _rotate(x, y, z, inclination, tilt=0.0):
    """Body-frame coordinates of a shape rotated by ``inclination`` about z, then ``tilt`` about x."""
    cos_t, sin_t = math.cos(tilt), math.sin(tilt)
    y, z = cos_t * y + sin_t * z, -sin_t * y + cos_t * z
    cos_i, sin_i = math.cos(inclination), math.sin(inclination)
    return cos_i * x + sin_i * y, -sin_i * x + cos_i * y, z


def ellipsoid_distance(px, py, pz, semi_axes, iterations=52):
    """Signed distance of points (body frame) to the ellipsoid with semi-axes along x, y, z."""
    shape = np.shape(px)
    e = np.asarray(semi_axes, dtype=float)[:, None]
    q = np.stack([np.ravel(px), np.ravel(py), np.ravel(pz)])
    p = np.abs(q)
    inside = ((p / e) ** 2).sum(axis=0) - 1.0
    smallest = int(np.argmin(e))
    p[smallest] = np.maximum(p[smallest], 1e-12 * e.max())
    # root s > 0 of G(s) = Σ (e_i p_i / (s + e_i² − e_min²))² − 1, bracketed then bisected
    shift = e**2 - e.min() ** 2
    lo = e.min() * p[smallest]
    hi = e.max() * np.sqrt((p**2).sum(axis=0)) + e.max() ** 2
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        positive = ((e * p / (mid + shift)) ** 2).sum(axis=0) > 1.0
        lo = np.where(positive, mid, lo)
        hi = np.where(positive, hi, mid)
    closest = e**2 * p / (0.5 * (lo + hi) + shift)
    d = np.sqrt(((np.abs(q) - closest) ** 2).sum(axis=0))
    return np.where(inside > 0, d, -d).reshape(shape)


def ellipsoid_phi(n, box_length, semi_axes, interface_width, inclination=0.0, tilt=0.0):
    """φ(z, y, x) of an ellipsoid (semi-axes along body x, y, z) rotated by ``inclination``."""
    x, y, z = _grid(n, box_length)
    bx, by, bz = _rotate(x, y, z, inclination, tilt)
    d = ellipsoid_distance(bx, by, bz, semi_axes)
    return np.tanh(d / (SQRT2 * interface_width))


def sphere_distance(x, y, z, centre, radius):
    return np.sqrt((x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2) - radius


def cup_phi(n, box_length, interface_width, outer=1.2, inner=0.78, offset=0.5):
    """φ of a stomatocyte-like cup: a ball minus an off-centre ball (opening towards +z)."""
    x, y, z = _grid(n, box_length)
    d = np.maximum(sphere_distance(x, y, z, (0, 0, 0), outer),
                   -sphere_distance(x, y, z, (0, 0, offset), inner))
    return np.tanh(d / (SQRT2 * interface_width))


def discocyte_phi(n, box_length, interface_width, semi_axes=(1.45, 1.45, 0.62), dimple=0.7,
                  depth=0.4):
    """φ of a biconcave disc: an oblate spheroid with a spherical dimple on each face."""
    x, y, z = _grid(n, box_length)
    d = ellipsoid_distance(x, y, z, semi_axes)
    c = semi_axes[2] + dimple - depth
    d = np.maximum(d, -sphere_distance(x, y, z, (0, 0, c), dimple))
    d = np.maximum(d, -sphere_distance(x, y, z, (0, 0, -c), dimple))
    return np.tanh(d / (SQRT2 * interface_width))


def prolate_axes(reduced_volume):
    """(c, a, a): prolate spheroid with V = 4π/3 (analysis.theory)."""
    from analysis.theory import spheroid_semi_axes

    a, c = spheroid_semi_axes(reduced_volume, "prolate")
    return (c, a, a)


def oblate_axes(reduced_volume):
    """(a, c, a) with the symmetry axis along body y, as vesiclecore.shapes does."""
    from analysis.theory import spheroid_semi_axes

    a, c = spheroid_semi_axes(reduced_volume, "oblate")
    return (a, c, a)


def make_run_dataset(
    *,
    reduced_volume=0.9,
    capillary_number=1.0,
    viscosity_ratio=1.0,
    interface_width=0.2,
    time=None,
    theta=None,
    semi_axes=None,
    bending_energy=None,
    status="completed",
    failure_reason=None,
    initial_shape="prolate",
    phi_final=None,
    n=16,
    box_length=4.0,
    n_snapshots=2,
) -> xr.Dataset:
    """Return a run dataset with every variable, coordinate and attribute of docs/interfaces.md.

    Unspecified series are plausible constants: θ = 0.4 rad, the prolate semi-axes of
    ``reduced_volume``, E_b = 1.19·8π.
    """
    time = np.arange(0.0, 5.0, 0.02) if time is None else np.asarray(time, dtype=float)
    nt = time.size
    theta = np.full(nt, 0.4) if theta is None else np.asarray(theta, dtype=float)
    theta_unwrapped = np.unwrap(theta, period=np.pi) if nt else theta
    wrapped = np.pi / 2 - np.mod(np.pi / 2 - theta, np.pi)
    if semi_axes is None:
        semi_axes = np.tile(np.sort(prolate_axes(min(reduced_volume, 0.999)))[::-1], (nt, 1))
    semi_axes = np.asarray(semi_axes, dtype=float).reshape(nt, 3)
    energy = np.full(nt, 1.19 * 8 * np.pi) if bending_energy is None else bending_energy
    energy = np.asarray(energy, dtype=float)
    h = box_length / n
    coords1d = cell_coordinates(n, box_length)
    if phi_final is None:
        axes = prolate_axes(min(reduced_volume, 0.999))
        phi_final = ellipsoid_phi(n, box_length, axes, max(interface_width, 1.2 * h),
                                  inclination=float(wrapped[-1]) if nt else 0.0)
    phi_final = np.asarray(phi_final, dtype=float)
    n = phi_final.shape[0]
    h = box_length / n
    coords1d = cell_coordinates(n, box_length)
    snap_times = np.linspace(time[0] if nt else 0.0, time[-1] if nt else 0.0, n_snapshots)
    volume = np.full(nt, 4 * np.pi / 3)
    area = np.full(nt, 4 * np.pi * reduced_volume ** (-2 / 3))
    ts = ("time",)
    ds = xr.Dataset(
        data_vars={
            "volume": (ts, volume, {"long_name": "volume of the phi = 0 surface", "units": "R3"}),
            "area": (ts, area, {"long_name": "area of the phi = 0 surface", "units": "R2"}),
            "reduced_volume_measured": (ts, np.full(nt, reduced_volume),
                                        {"long_name": "reduced volume", "units": "1"}),
            "diffuse_volume": (ts, volume * 1.05, {"long_name": "diffuse volume", "units": "R3"}),
            "diffuse_area": (ts, area * 1.01, {"long_name": "diffuse area", "units": "R2"}),
            "bending_energy": (ts, energy, {"long_name": "bending energy", "units": "kappa"}),
            "inclination_angle": (ts, wrapped, {"long_name": "inclination angle",
                                                "units": "rad"}),
            "inclination_angle_unwrapped": (ts, theta_unwrapped,
                                            {"long_name": "inclination angle unwrapped",
                                             "units": "rad"}),
            "semi_axes": (("time", "axis"), semi_axes, {"long_name": "semi-axes", "units": "R"}),
            "max_local_stretch": (ts, np.full(nt, 1e-3), {"units": "1/tau_kappa"}),
            "tension_mean": (ts, np.zeros(nt), {"units": "kappa/R2"}),
            "velocity_max": (ts, np.full(nt, capillary_number * 2.0), {"units": "R/tau_kappa"}),
            "phi": (("snapshot", "z", "y", "x"),
                    np.repeat(phi_final[None].astype(np.float32), n_snapshots, axis=0)),
            "phi_final": (("z", "y", "x"), phi_final),
            "sigma_final": (("z", "y", "x"), np.zeros_like(phi_final)),
            "u_final": (("component", "z", "y", "x"),
                        np.zeros((3, *phi_final.shape), dtype=np.float64)),
        },
        coords={
            "time": ("time", time, {"units": "tau_kappa", "long_name": "time"}),
            "axis": ("axis", np.arange(3)),
            "snapshot_time": ("snapshot", snap_times, {"units": "tau_kappa"}),
            "x": ("x", coords1d, {"units": "R"}),
            "y": ("y", coords1d, {"units": "R"}),
            "z": ("z", coords1d, {"units": "R"}),
            "component": ("component", np.array(["x", "y", "z"], dtype=object)),
            "reduced_volume": reduced_volume,
            "capillary_number": capillary_number,
            "viscosity_ratio": viscosity_ratio,
            "interface_width": interface_width,
        },
        attrs={
            "reduced_volume": reduced_volume,
            "capillary_number": capillary_number,
            "viscosity_ratio": viscosity_ratio,
            "interface_width": interface_width,
            "grid_points": n,
            "box_length": box_length,
            "grid_spacing": h,
            "time_step": 1e-3,
            "end_time": float(time[-1]) if nt else 0.0,
            "initial_shape": initial_shape,
            "run_file_version": RUN_FILE_VERSION,
            "status": status,
            "steps_taken": 1000,
            "wall_time_seconds": 1.0,
            "software_version": "0.1.0",
            "threads": 1,
            "history": "synthetic run file for the analysis tests",
            "created": "2025-01-01T00:00:00Z",
            "Conventions": "CF-1.10",
        },
    )
    if failure_reason is not None:
        ds.attrs["failure_reason"] = failure_reason
    return ds


def write_run(path, **kwargs) -> Path:
    """Write :func:`make_run_dataset` to ``path`` (netCDF-4); return the path."""
    path = Path(path)
    make_run_dataset(**kwargs).to_netcdf(path, engine="netcdf4")
    return path


# ----------------------------------------------------------------------------- time series


def tank_treading_series(t, theta_inf=TWENTY_FIVE_DEGREES, theta0=0.0, relax=1.5, noise=0.0,
                         seed=0):
    """θ(t) relaxing exponentially to θ∞ with Gaussian noise (rad)."""
    rng = np.random.default_rng(seed)
    return theta_inf + (theta0 - theta_inf) * np.exp(-t / relax) + rng.normal(0, noise, t.size)


def keller_skalak_tumbling(t, b=0.6, gamma=1.0, theta0=0.3):
    """Exact Keller–Skalak tumbling θ(t) of dθ/dt = (γ/2)(−1 + B cos 2θ), B < 1 (unwrapped, rad).

    With tan θ = k tan ψ, k = √((1 − B)/(1 + B)), the phase ψ advances uniformly,
    ψ(t) = ψ0 − (γ/2)√(1 − B²) t, so the half-turn period is 2π/(γ√(1 − B²)).
    """
    k = math.sqrt((1 - b) / (1 + b))
    psi0 = math.atan(math.tan(theta0) / k)
    psi = psi0 - 0.5 * gamma * math.sqrt(1 - b * b) * np.asarray(t, dtype=float)
    # θ and ψ advance together by π per half-turn: pick the continuous branch
    turns = np.round((psi - np.arctan(np.tan(psi))) / np.pi)
    return np.arctan(k * np.tan(psi)) + np.pi * turns


# ----------------------------------------------------------------------------- sweeps


def synthetic_grid(
    reduced_volume=(0.8, 0.9),
    capillary_number=(0.0, 1.0),
    viscosity_ratio=(1.0, 3.0, 8.0),
    interface_width=(0.1, 0.2),
    angle_slope=0.3,
    missing=(),
    failed=(),
) -> xr.Dataset:
    """A grid of the four sweep axes with the variables of analysis.summary, from Keller–Skalak theory.

    θ(ε) = θ_KS + ``angle_slope``·ε (rad), E_b(ε) = 8π·1.2·(1 + ε). ``missing``/``failed``: index
    tuples (τ, C_κ, λ, ε) of grid points left empty (no run: NaN, "" strings) or marked failed.
    """
    from analysis import theory
    from analysis.variables import (
        REGIME_CODES,
        STRING_VARIABLES,
        SUMMARY_VARIABLES,
        SWEEP_AXES,
        attributes,
        regime_attributes,
    )

    axes = dict(zip(SWEEP_AXES, (reduced_volume, capillary_number, viscosity_ratio,
                                 interface_width), strict=True))
    shape = tuple(len(v) for v in axes.values())
    regime = np.full(shape, np.nan)
    floats = {name: np.full(shape, np.nan) for name in SUMMARY_VARIABLES}
    strings = {name: np.full(shape, "", dtype=object) for name in STRING_VARIABLES}
    for index in np.ndindex(shape):
        tau, cap, lam, eps = (axes[a][i] for a, i in zip(SWEEP_AXES, index, strict=True))
        strings["run_id"][index] = f"tau{tau}_Ca{cap}_lambda{lam}_eps{eps}"
        if index in missing:
            strings["run_id"][index] = ""
            continue
        strings["status"][index] = "completed"
        floats["final_bending_energy"][index] = 8 * np.pi * 1.2 * (1 + eps)
        floats["final_reduced_volume"][index] = tau
        strings["shape_class"][index] = "prolate"
        if index in failed:
            regime[index] = REGIME_CODES["failed"]
            strings["status"][index] = "failed"
            strings["regime_reason"][index] = "synthetic failure"
            floats["final_bending_energy"][index] = np.nan
            continue
        if cap == 0:
            regime[index] = REGIME_CODES["equilibrium"]
            strings["regime_reason"][index] = "no flow"
            continue
        theta = theory.keller_skalak_prolate_angle(tau, lam)
        if np.isfinite(theta):
            regime[index] = REGIME_CODES["tank_treading"]
            floats["inclination_angle"][index] = theta + angle_slope * eps
            floats["inclination_angle_std"][index] = 0.002
        else:
            a, c = theory.spheroid_semi_axes(tau)
            regime[index] = REGIME_CODES["tumbling"]
            floats["tumbling_period"][index] = theory.keller_skalak_tumbling_period(
                c, a, a, lam) / cap
        strings["regime_reason"][index] = "synthetic"
    dims = SWEEP_AXES
    data = {"regime": (dims, regime, regime_attributes())}
    data.update({k: (dims, v, attributes(k)) for k, v in floats.items()})
    data.update({k: (dims, v, attributes(k)) for k, v in strings.items()})
    coords = {k: (k, np.asarray(v, dtype=float), attributes(k)) for k, v in axes.items()}
    return xr.Dataset(data, coords=coords, attrs={"Conventions": "CF-1.10"})


def synthetic_sweep(**grid_kwargs) -> xr.Dataset:
    """The sweep dataset along ``run`` of the runs of :func:`synthetic_grid` (same arguments).

    Built as the workflow builds it, from a table with one row per run
    (analysis.sweep.sweep_from_table): the ``missing`` grid points are simply not there.
    """
    from analysis.sweep import sweep_from_table

    table = synthetic_grid(**grid_kwargs).to_dataframe().reset_index()
    table = table[table["run_id"] != ""]
    return sweep_from_table(table.astype({"regime": "int8"}))


def write_summary_files(directory, **sweep_kwargs) -> Path:
    """Write every run point of :func:`synthetic_grid` as its own summary file; return the dir.

    Default grid: τ = 0.9, C_κ = 1, λ ∈ {1, 3, 8}, ε ∈ {0.1, 0.2}: 4 tank-treading points, 2
    tumbling ones, minus the ``missing`` ones.
    """
    from analysis.summary import write_summary
    from analysis.variables import SWEEP_AXES

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    kwargs = dict(reduced_volume=(0.9,), capillary_number=(1.0,), viscosity_ratio=(1.0, 3.0, 8.0),
                  interface_width=(0.1, 0.2))
    kwargs.update(sweep_kwargs)
    sweep = synthetic_grid(**kwargs)
    shape = tuple(sweep.sizes[a] for a in SWEEP_AXES)
    for index in np.ndindex(shape):
        point = sweep.isel({a: [i] for a, i in zip(SWEEP_AXES, index, strict=True)})
        run_id = str(point["run_id"].values.ravel()[0])
        if run_id:
            point = point.assign(regime=point["regime"].astype("int8"))  # a run has a regime
            write_summary(point, directory / f"{run_id}.nc")
    return directory
