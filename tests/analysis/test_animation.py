"""The animation of one run (analysis.animation) and the ``vesicle animate`` command."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from synthetic_runs import ellipsoid_phi, make_run_dataset, prolate_axes, write_run

from analysis.animation import AnimationError, animate_run, animation_writer
from analysis.runfile import RunFileError

Image = pytest.importorskip("PIL.Image")

VESICLE = [sys.executable, "-m", "analysis.cli"]
SNAPSHOTS = 5


def _turning_run(path):
    """A synthetic run whose membrane turns by 90° over its snapshots (as in tumbling)."""
    run = make_run_dataset(n=24, box_length=4.0, n_snapshots=SNAPSHOTS)
    angles = np.linspace(0.0, np.pi / 2, SNAPSHOTS)
    axes = prolate_axes(0.9)
    phi = np.stack([ellipsoid_phi(24, 4.0, axes, 0.2, inclination=float(a)) for a in angles])
    run["phi"] = (("snapshot", "z", "y", "x"), phi.astype(np.float32))
    run.to_netcdf(path, engine="netcdf4")
    return path


def _frames(path):
    with Image.open(path) as movie:
        frames = []
        for index in range(movie.n_frames):
            movie.seek(index)
            frames.append(np.asarray(movie.convert("L"), dtype=float))
    return frames


def test_gif_has_one_frame_per_snapshot_and_the_membrane_moves(tmp_path):
    from analysis.runfile import open_run

    with open_run(_turning_run(tmp_path / "turning.nc")) as run:
        path = animate_run(run, tmp_path / "turning.gif", fps=4, dpi=40)
    frames = _frames(path)
    assert len(frames) == SNAPSHOTS
    # the picture changes from frame to frame (the surface turns and the θ marker moves)
    changes = [np.mean(np.abs(b - a)) for a, b in zip(frames, frames[1:], strict=False)]
    assert min(changes) > 0.1
    assert not list(tmp_path.glob(".*tmp*"))  # nothing left of the staged file


@pytest.mark.parametrize(("output", "fps", "dpi", "named"), [
    ("movie.avi", 6, 80, "output"),
    ("movie.gif", 0, 80, "fps"),
    ("movie.gif", float("nan"), 80, "fps"),
    ("movie.gif", 6, 0, "dpi"),
])
def test_bad_output_is_refused_naming_the_value(tmp_path, output, fps, dpi, named):
    with pytest.raises(AnimationError, match=rf"^{named} = "):
        animation_writer(tmp_path / output, fps, dpi)


def test_run_without_snapshots_is_refused(tmp_path):
    from analysis.runfile import open_run

    path = write_run(tmp_path / "none.nc", n_snapshots=0)
    with open_run(path) as run, pytest.raises(RunFileError, match="no φ snapshots"):
        animate_run(run, tmp_path / "none.gif")
    assert not (tmp_path / "none.gif").exists()


def test_vesicle_animate_writes_a_gif_and_refuses_in_one_line(tmp_path):
    run = _turning_run(tmp_path / "turning.nc")
    done = subprocess.run([*VESICLE, "animate", str(run), "-o", str(tmp_path / "t.gif"),
                           "--dpi", "40"], capture_output=True, text=True, check=False, timeout=120)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "t.gif").read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    bad = subprocess.run([*VESICLE, "animate", str(tmp_path / "missing.nc"), "-o",
                          str(tmp_path / "m.gif")], capture_output=True, text=True, check=False,
                         timeout=120)
    lines = bad.stderr.strip().splitlines()
    assert bad.returncode == 2
    assert len(lines) == 1 and lines[0].startswith("vesicle: error: ") and "missing.nc" in lines[0]
