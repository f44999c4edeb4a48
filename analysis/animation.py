"""An animation of one run: the membrane at every snapshot beside θ(t) (``vesicle animate``).

Each frame shows the φ = 0 surface of one snapshot of the run file (``phi`` along ``snapshot``,
docs/interfaces.md), drawn as in the per-run view (:func:`analysis.run_view.draw_membrane`: box
frame, x the flow, y the gradient, seen down the vorticity axis z), and the inclination angle θ(t)
of the whole run with a marker at the frame's time: tank-treading shows as a fixed shape at a fixed
angle, tumbling as the shape turning over, swinging as θ and the shape oscillating together.

The format follows the file's suffix, through matplotlib's animation writers: ``.gif`` (the
Pillow writer; Pillow is a dependency of matplotlib, so it is always there) or ``.mp4`` (the
FFmpeg writer, which needs the ``ffmpeg`` program on the PATH). The file is written to a temporary
name and renamed into place. Units: lengths in R, times in τ_κ.
"""

from __future__ import annotations

import contextlib
import math
import os
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib import animation

from analysis import plotting
from analysis.files import atomic_path
from analysis.inclination import grid_spacing, inclination_series
from analysis.run_view import display_mesh, draw_membrane
from analysis.runfile import RunFileError, open_run

__all__ = ["WRITERS", "AnimationError", "animation_writer", "animate_run", "animate_run_file"]

#: Writer (matplotlib's registry name) per file suffix.
WRITERS = {".gif": "pillow", ".mp4": "ffmpeg"}


class AnimationError(ValueError):
    """The animation cannot be written as asked (suffix, writer, frame rate); the message names
    the value and what is allowed."""


def animation_writer(path, fps: float, dpi: int = 80) -> animation.AbstractMovieWriter:
    """Return the matplotlib writer for ``path`` (its suffix: :data:`WRITERS`) at ``fps`` frames
    per second; :class:`AnimationError` for another suffix, a frame rate or resolution ≤ 0 or a
    writer that is not installed (mp4 without ffmpeg)."""
    if dpi <= 0:
        raise AnimationError(f"dpi = {dpi}: must be a positive number of dots per inch")
    suffix = Path(path).suffix.lower()
    if suffix not in WRITERS:
        raise AnimationError(f"output = {path}: the format comes from the suffix: give "
                             + " or ".join(WRITERS))
    if not (math.isfinite(fps) and fps > 0):
        raise AnimationError(f"fps = {fps}: must be a positive number of frames per second")
    name = WRITERS[suffix]
    if not animation.writers.is_available(name):
        raise AnimationError(f"output = {path}: the {name} writer of matplotlib is not available "
                             "(install ffmpeg for .mp4, or write a .gif)")
    return animation.writers[name](fps=fps)


def _snapshot_meshes(run: xr.Dataset):
    """Return [(time, vertices or None, faces or None)] of every snapshot."""
    if "phi" not in run or not run.sizes.get("snapshot", 0):
        raise RunFileError("the run file holds no φ snapshots to animate (snapshot_interval "
                           "sets how often a run writes them)")
    spacing = grid_spacing(run)
    times = np.asarray(run["snapshot_time"].values, dtype=float)
    meshes = []
    for index, time in enumerate(times):
        try:
            vertices, faces = display_mesh(run["phi"].isel(snapshot=index).values, spacing)
        except ValueError:  # no φ = 0 surface left in this snapshot
            vertices = faces = None
        meshes.append((float(time), vertices, faces))
    return meshes


def animate_run(run: xr.Dataset, path, fps: float = 6.0, dpi: int = 80,
                title: str = "run") -> Path:
    """Write the animation of ``run`` (module docstring; a dataset from
    :func:`analysis.runfile.open_run`) to ``path``, one frame per snapshot; return the path.

    Raises :class:`AnimationError` for an unsupported output (before anything is drawn) and
    :class:`analysis.runfile.RunFileError` for a run without snapshots."""
    path = Path(path)
    writer = animation_writer(path, fps, dpi)
    meshes = _snapshot_meshes(run)
    extent = max((np.abs(v).max() for _, v, _ in meshes if v is not None), default=1.0)
    series = inclination_series(run)  # unwrapped θ(t), rad (the snapshots' when no series)
    time = np.asarray(series[series.dims[0]].values, dtype=float)
    theta = np.degrees(np.asarray(series.values, dtype=float))

    fig = plotting.blank_figure(10.0, 4.5)
    fig.set_layout_engine("none")
    membrane_ax = fig.add_axes((0.0, 0.02, 0.45, 0.86), projection="3d")
    angle_ax = fig.add_axes((0.55, 0.14, 0.42, 0.72))
    angle_ax.plot(time, theta, color="#1f77b4", lw=1.2)
    angle_ax.set_xlabel(r"time $t$ ($\tau_\kappa$)")
    angle_ax.set_ylabel(r"inclination angle $\theta$, unwrapped (deg)")
    cursor = angle_ax.axvline(time[0] if time.size else 0.0, color="0.4", lw=0.8)
    (marker,) = angle_ax.plot([], [], "o", color="#d62728")
    fig.suptitle(title, fontsize="medium")

    def draw_frame(frame_time, vertices, faces):
        membrane_ax.cla()
        draw_membrane(membrane_ax, vertices, faces, extent)
        membrane_ax.set_title(rf"membrane, $t$ = {frame_time:.3g} $\tau_\kappa$",
                              fontsize="medium")
        cursor.set_xdata([frame_time, frame_time])
        if time.size:
            marker.set_data([frame_time], [np.interp(frame_time, time, theta)])

    with atomic_path(path) as tmp:
        # the writers pick the container from the suffix, so the frames go to a name ending in it
        staged = tmp.with_name(tmp.name + path.suffix)
        try:
            with writer.saving(fig, str(staged), dpi):
                for frame in meshes:
                    draw_frame(*frame)
                    writer.grab_frame()
            os.replace(staged, tmp)
        finally:
            with contextlib.suppress(FileNotFoundError):
                staged.unlink()
    return path


def animate_run_file(run_file, path, fps: float = 6.0, dpi: int = 80) -> Path:
    """Write the animation of the run file ``run_file`` to ``path`` (:func:`animate_run`)."""
    run_file = Path(run_file)
    animation_writer(path, fps, dpi)  # refuse a bad output before the run file is read
    with open_run(run_file) as run:
        return animate_run(run, path, fps=fps, dpi=dpi, title=run_file.name)
