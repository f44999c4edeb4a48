"""One run at a glance: the figure of ``vesicle show`` and of the workflow's per-run report entry.

The figure of one run file (docs/interfaces.md, "Run file") has five time-series panels and a row
of membrane snapshots:

* θ(t), the inclination angle unwrapped in time (degrees), with the settled window of
  :mod:`analysis.timeseries` (through :func:`analysis.inclination.steady_value`) shaded and its
  mean drawn, and, for a run in shear (C_κ > 0), the tank-treading angles of Keller & Skalak (1982)
  for the prolate spheroid of the run's τ and of the small-deformation theory
  (:mod:`analysis.theory`) at the run's λ;
* the bending energy E_b(t)/(8πκ) (1 for a sphere);
* the relative drift of the area and of the volume of the φ = 0 surface, A(t)/A(0) − 1 and
  V(t)/V(0) − 1 (the solver's inextensibility and volume constraints keep both near 0);
* the semi-axes a1 ≥ a2 ≥ a3 of the gyration ellipsoid (R);
* the φ = 0 surface (marching cubes, :func:`vesiclecore.shape_measures.membrane_mesh`) at up to four
  snapshots spread over the run, in the box frame: x the flow, y the gradient, z the vorticity.

A failed run is drawn up to the failure (the run file holds the series up to then and the last good
state), with the failure time marked and the reason in the title. Units: lengths in R, times in
τ_κ = η_out R³/κ, energies in κ. Figures are built on the Agg canvas (:mod:`analysis.plotting`).
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from analysis import files, plotting, theory
from analysis.inclination import grid_spacing, steady_value
from analysis.regimes import classify
from analysis.runfile import open_run, run_parameter
from vesiclecore.shape_measures import membrane_mesh

__all__ = [
    "SNAPSHOT_PANELS",
    "KELLER_SKALAK_LABEL",
    "SMALL_DEFORMATION_LABEL",
    "snapshot_indices",
    "display_mesh",
    "draw_membrane",
    "draw_run",
    "draw_run_file",
    "draw_missing_run",
    "save_run_view",
]

#: Most snapshots drawn in the bottom row.
SNAPSHOT_PANELS = 4
#: Largest grid (points per side) meshed at full resolution for display; finer grids are
#: subsampled so that each surface keeps a few thousand triangles and the figure draws in ~1 s.
DISPLAY_POINTS = 40
#: Legend labels of the theory lines, naming their sources.
KELLER_SKALAK_LABEL = "Keller & Skalak (1982)"
SMALL_DEFORMATION_LABEL = "small deformation (Misbah 2006)"

_THEORY_STYLE = {KELLER_SKALAK_LABEL: dict(color="k", ls="--", lw=1.2),
                 SMALL_DEFORMATION_LABEL: dict(color="k", ls=":", lw=1.5)}
_SURFACE_COLOUR = "#8fb3d9"
_FAILURE_COLOUR = "#d62728"


def snapshot_indices(count: int, panels: int = SNAPSHOT_PANELS) -> list[int]:
    """Return up to ``panels`` snapshot indices spread evenly over ``count`` snapshots, the first
    and the last included."""
    if count <= 0:
        return []
    return sorted({int(round(i)) for i in np.linspace(0, count - 1, min(panels, count))})


def display_mesh(phi: np.ndarray, spacing: float,
                 max_points: int = DISPLAY_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """Return the φ = 0 surface (vertices (n, 3) in x, y, z order, R about the box centre; faces)
    for drawing: on a grid finer than ``max_points`` per side, φ is subsampled by the smallest
    integer stride that brings it to at most that many points first.

    Subsampling keeps the box centre where it was: the subsampled grid's own centre sits
    ((n' − 1)·s − (n − 1))/2 cells away from the full grid's, and the vertices are moved back.
    """
    phi = np.asarray(phi, dtype=np.float64)
    stride = max(1, math.ceil(max(phi.shape) / max_points))
    if stride == 1:
        return membrane_mesh(phi, spacing)
    coarse = phi[::stride, ::stride, ::stride]
    vertices, faces = membrane_mesh(coarse, spacing * stride)
    # (x, y, z) order of the shift, the arrays being (z, y, x)
    shift = [((m - 1) * stride - (n - 1)) / 2.0 * spacing
             for m, n in zip(coarse.shape[::-1], phi.shape[::-1], strict=True)]
    return vertices + np.asarray(shift), faces


def _format(value) -> str:
    return "–" if value is None else f"{float(value):g}"


def _theory_angles(reduced_volume: float, viscosity_ratio: float) -> dict[str, tuple[float, str]]:
    """Return {label: (θ in rad or NaN, note when NaN)} of the two tank-treading theories."""
    angles = {}
    ks = theory.keller_skalak_prolate_angle(reduced_volume, viscosity_ratio)
    ks_note = ""
    if not math.isfinite(ks):
        critical = theory.keller_skalak_prolate_critical_viscosity_ratio(reduced_volume)
        ks_note = f"tumbling (λ > λ_c = {critical:.3g})"
    angles[KELLER_SKALAK_LABEL] = (ks, ks_note)
    if theory.small_deformation_valid(reduced_volume):
        sd = theory.small_deformation_angle(reduced_volume, viscosity_ratio)
        note = "" if math.isfinite(sd) else "tumbling"
    else:
        sd = math.nan
        note = f"not defined for τ < {theory.SMALL_DEFORMATION_MIN_REDUCED_VOLUME}"
    angles[SMALL_DEFORMATION_LABEL] = (sd, note)
    return angles


def _draw_inclination(ax, run: xr.Dataset, capillary_number: float) -> None:
    time = np.asarray(run["time"].values, dtype=float)
    name = "inclination_angle_unwrapped" if "inclination_angle_unwrapped" in run else "inclination_angle"
    theta = np.asarray(run[name].values, dtype=float)
    if name == "inclination_angle":
        theta = np.unwrap(theta, period=np.pi)
    ax.plot(time, np.degrees(theta), color="#1f77b4", lw=1.5, label="simulation")
    mean, std, start = steady_value(time, theta)
    if math.isfinite(start):
        window = time >= start
        ax.axvspan(start, time[-1], color="#1f77b4", alpha=0.12, lw=0,
                   label="settled window (analysis.timeseries)")
        # the line follows the unwrapped series; the label gives the wrapped steady value
        ax.hlines(np.degrees(np.nanmean(theta[window])), start, time[-1], color="#1f77b4", lw=1,
                  ls="-.", label=f"steady θ = {math.degrees(mean):.2f} ± {math.degrees(std):.2f}°")
    elif time.size:
        ax.plot([], [], " ", label="not settled (analysis.timeseries)")
    if capillary_number > 0:
        tau = float(run_parameter(run, "reduced_volume"))
        lam = float(run_parameter(run, "viscosity_ratio"))
        for label, (angle, note) in _theory_angles(tau, lam).items():
            if math.isfinite(angle):  # hlines, unlike axhline, widens the y range to the line
                ax.hlines(math.degrees(angle), time[0], time[-1], **_THEORY_STYLE[label],
                          label=f"{label}: {math.degrees(angle):.1f}°")
            else:
                ax.plot([], [], **_THEORY_STYLE[label], label=f"{label}: {note}")
    ax.set_xlabel(r"time $t$ ($\tau_\kappa$)")
    ax.set_ylabel(r"inclination angle $\theta$, unwrapped (deg)")
    ax.set_title("inclination angle")
    ax.legend(fontsize="x-small", loc="lower right")


def _draw_energy(ax, run: xr.Dataset) -> None:
    ax.plot(run["time"], run["bending_energy"] / (8 * math.pi), color="#2ca02c")
    ax.set_xlabel(r"time $t$ ($\tau_\kappa$)")
    ax.set_ylabel(r"bending energy $E_b/(8\pi\kappa)$")
    ax.set_title("bending energy (sphere: 1)")


def _draw_drift(ax, run: xr.Dataset) -> None:
    for name, symbol, colour in (("area", "A", "#9467bd"), ("volume", "V", "#ff7f0e")):
        if name in run and run.sizes["time"]:
            values = np.asarray(run[name].values, dtype=float)
            ax.plot(run["time"], 100.0 * (values / values[0] - 1.0), color=colour,
                    label=rf"${symbol}(t)/{symbol}(0) - 1$")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"time $t$ ($\tau_\kappa$)")
    ax.set_ylabel("relative drift (%)")
    ax.set_title("area and volume of the φ = 0 surface")
    ax.legend(fontsize="small")


def _draw_semi_axes(ax, run: xr.Dataset) -> None:
    axes = run["semi_axes"].transpose("time", "axis").values
    for i, colour in enumerate(("#1f77b4", "#ff7f0e", "#2ca02c")):
        ax.plot(run["time"], axes[:, i], color=colour, label=f"$a_{i + 1}$")
    ax.set_xlabel(r"time $t$ ($\tau_\kappa$)")
    ax.set_ylabel(r"semi-axes $a_1 \geq a_2 \geq a_3$ ($R$)")
    ax.set_title("gyration ellipsoid")
    ax.legend(fontsize="small")


def _snapshots(run: xr.Dataset) -> list[tuple[float, np.ndarray]]:
    """Return [(time, φ)] of the snapshots drawn (the final state when there are none)."""
    if "phi" in run and run.sizes.get("snapshot", 0):
        times = np.asarray(run["snapshot_time"].values, dtype=float)
        return [(times[i], run["phi"].isel(snapshot=i).values)
                for i in snapshot_indices(times.size)]
    if "phi_final" in run:
        final = run.attrs.get("final_time", run["time"].values[-1] if run.sizes["time"] else 0.0)
        return [(float(final), run["phi_final"].values)]
    return []


def _draw_surfaces(fig, grid_row, run: xr.Dataset) -> None:
    snapshots = _snapshots(run)
    spacing = grid_spacing(run)
    meshes = []
    for time, phi in snapshots:
        try:
            meshes.append((time, *display_mesh(phi, spacing)))
        except ValueError:  # no φ = 0 surface left in this snapshot
            meshes.append((time, None, None))
    extent = max((np.abs(v).max() for _, v, _ in meshes if v is not None), default=1.0)
    for column, (time, vertices, faces) in enumerate(meshes):
        ax = fig.add_subplot(grid_row[column], projection="3d")
        draw_membrane(ax, vertices, faces, extent)
        ax.set_title(rf"$t$ = {time:.3g} $\tau_\kappa$", fontsize="medium")


def draw_membrane(ax, vertices: np.ndarray | None, faces: np.ndarray | None,
                  extent: float) -> None:
    """Draw the φ = 0 surface (:func:`display_mesh`; None: "no φ = 0 surface") on the 3-D axes
    ``ax``, in the box frame over [−extent, extent]³ (R), seen down the vorticity axis z, tilted,
    so that the inclination angle θ shows as in the flow–gradient (x–y) plane."""
    if vertices is None:
        ax.text2D(0.5, 0.5, "no φ = 0 surface", transform=ax.transAxes, ha="center")
    else:
        ax.plot_trisurf(vertices[:, 0], vertices[:, 1], faces, vertices[:, 2],
                        color=_SURFACE_COLOUR, linewidth=0, antialiased=False, shade=True)
    for setter in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setter(-extent, extent)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=60, azim=-90)
    ax.set_xlabel("x, flow ($R$)", fontsize="small", labelpad=-8)
    ax.set_ylabel("y, gradient ($R$)", fontsize="small", labelpad=-8)
    ax.set_zticks([])  # the vorticity axis points at the viewer: its ticks would crowd y's
    ax.tick_params(labelsize="x-small", pad=-3)


def _title(run: xr.Dataset, name: str) -> str:
    values = {key: run_parameter(run, key) for key in
              ("reduced_volume", "capillary_number", "viscosity_ratio", "interface_width")}
    points = run.attrs.get("grid_points", run.sizes.get("x"))
    head = (f"{name}:  τ = {_format(values['reduced_volume'])},  "
            f"$C_\\kappa$ = {_format(values['capillary_number'])},  "
            f"λ = {_format(values['viscosity_ratio'])},  ε = {_format(values['interface_width'])} R,  "
            f"N = {points}³")
    status = str(run.attrs.get("status", "?"))
    end = float(run["time"].values[-1]) if run.sizes.get("time") else 0.0
    if status == "failed":
        reason = run.attrs.get("failure_reason") or "no reason given"
        tail = f"FAILED at t = {end:.4g} $\\tau_\\kappa$: {reason}"
    else:
        regime = classify(run)
        name_of_regime = regime.regime.replace("_", "-")
        tail = f"{status} at t = {end:.4g} $\\tau_\\kappa$; regime {name_of_regime}: {regime.reason}"
    return head + "\n" + textwrap.fill(tail, 170)


def draw_run(run: xr.Dataset, name: str = "run") -> Figure:
    """Return the figure of one run (module docstring), opened with
    :func:`analysis.runfile.open_run`; ``name`` heads the title (e.g. the file's name)."""
    fig = plotting.blank_figure(15.0, 8.0)
    # a fixed layout: the constrained one would draw the 3-D panels twice, doubling the cost
    fig.set_layout_engine("none")
    layout = fig.add_gridspec(2, 1, height_ratios=(1.0, 1.0), left=0.05, right=0.99, top=0.87,
                              bottom=0.02, hspace=0.25)
    series = layout[0].subgridspec(1, 4, wspace=0.3)
    capillary = float(run_parameter(run, "capillary_number") or 0.0)
    axes = [fig.add_subplot(series[i]) for i in range(4)]
    if run.sizes.get("time", 0):
        _draw_inclination(axes[0], run, capillary)
        _draw_energy(axes[1], run)
        _draw_drift(axes[2], run)
        _draw_semi_axes(axes[3], run)
        if run.attrs.get("status") == "failed":
            failed_at = float(run["time"].values[-1])
            for ax in axes:
                ax.axvline(failed_at, color=_FAILURE_COLOUR, lw=1, ls="--")
            axes[0].plot([], [], color=_FAILURE_COLOUR, lw=1, ls="--", label="failure")
            axes[0].legend(fontsize="x-small", loc="lower right")
    else:
        for ax in axes:
            ax.text(0.5, 0.5, "no samples", transform=ax.transAxes, ha="center")
    _draw_surfaces(fig, layout[1].subgridspec(1, SNAPSHOT_PANELS), run)
    fig.suptitle(_title(run, name), fontsize="medium")
    return fig


def draw_run_file(path) -> Figure:
    """Return :func:`draw_run` of the run file ``path``; :class:`analysis.runfile.RunFileError`
    naming the file when it is missing, unreadable or not a run file."""
    path = Path(path)
    with open_run(path) as run:
        return draw_run(run, name=path.name)


def draw_missing_run(name: str, reason: str) -> Figure:
    """Return a small figure saying that the run ``name`` has no usable run file, and why."""
    fig = plotting.blank_figure(8.0, 2.0)
    fig.text(0.5, 0.5, textwrap.fill(f"{name}: no run file to draw. {reason}", 90),
             ha="center", va="center")
    return fig


def save_run_view(fig, path, dpi: int = 100) -> Path:
    """Write ``fig`` to ``path`` (its suffix, .png, .svg or .pdf, gives the format) atomically."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in {"png", "svg", "pdf"}:
        raise ValueError(f"output = {path}: the figure's format comes from its suffix: give "
                         ".png, .svg or .pdf")
    with files.atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi)
    return path
