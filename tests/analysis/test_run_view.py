"""The per-run view (analysis.run_view) and the ``vesicle show`` command."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mpl_toolkits.mplot3d import Axes3D
from solver_runs import write_shear_run
from synthetic_runs import ellipsoid_phi, tank_treading_series, write_run

from analysis.run_view import (
    KELLER_SKALAK_LABEL,
    SMALL_DEFORMATION_LABEL,
    display_mesh,
    draw_run_file,
    snapshot_indices,
)
from analysis.theory import keller_skalak_prolate_angle, small_deformation_angle
from vesiclecore.shape_measures import mesh_area_volume

VESICLE = [sys.executable, "-m", "analysis.cli"]


@pytest.fixture(scope="module")
def solver_run(tmp_path_factory):
    return write_shear_run(tmp_path_factory.mktemp("solver") / "shear.nc")


def _settling_run(path, **changes):
    """A synthetic run whose θ relaxes to 25° and settles well inside 5 τ_κ."""
    time = np.arange(0.0, 5.0, 0.02)
    theta = tank_treading_series(time, relax=0.3, noise=1e-4)
    return write_run(path, time=time, theta=theta, n_snapshots=6, **changes)


def _axes(fig):
    flat = [ax for ax in fig.axes if not isinstance(ax, Axes3D)]
    return flat, [ax for ax in fig.axes if isinstance(ax, Axes3D)]


def _labels(ax):
    return [artist.get_label() for artist in (*ax.get_lines(), *ax.collections, *ax.patches)]


def test_shear_run_shows_theta_with_its_window_and_both_theories(tmp_path):
    fig = draw_run_file(_settling_run(tmp_path / "shear.nc", capillary_number=1.0))
    series, surfaces = _axes(fig)
    assert len(series) == 4 and len(surfaces) == 4
    theta_ax = series[0]
    assert "deg" in theta_ax.get_ylabel() and "tau" in theta_ax.get_xlabel()
    labels = _labels(theta_ax)
    simulation = theta_ax.get_lines()[labels.index("simulation")]
    assert simulation.get_ydata()[-1] == pytest.approx(25.0, abs=0.05)  # degrees, not rad
    assert "settled window (analysis.timeseries)" in labels
    assert any(label.startswith("steady θ = 25.0") for label in labels)
    ks = next(c for c in theta_ax.collections if c.get_label().startswith(KELLER_SKALAK_LABEL))
    sd = next(c for c in theta_ax.collections if c.get_label().startswith(SMALL_DEFORMATION_LABEL))
    for line, expected in ((ks, keller_skalak_prolate_angle(0.9, 1.0)),
                           (sd, small_deformation_angle(0.9, 1.0))):
        assert line.get_segments()[0][0][1] == pytest.approx(math.degrees(expected))
    assert "completed" in fig._suptitle.get_text() and "tank-treading" in fig._suptitle.get_text()
    for ax in series:
        assert ax.get_xlabel() and ax.get_ylabel()


def test_run_without_flow_has_no_theory_lines(tmp_path):
    fig = draw_run_file(_settling_run(tmp_path / "rest.nc", capillary_number=0.0))
    labels = _labels(_axes(fig)[0][0])
    assert "simulation" in labels
    assert not any(KELLER_SKALAK_LABEL in label or SMALL_DEFORMATION_LABEL in label
                   for label in labels)


def test_failed_run_is_drawn_up_to_its_failure_with_the_reason(tmp_path):
    reason = "max_area_drift: area drift 2.1e-02 exceeds the limit 1.0e-02"
    time = np.arange(0.0, 1.3, 0.02)
    path = write_run(tmp_path / "failed.nc", time=time, theta=tank_treading_series(time),
                     status="failed", failure_reason=reason)
    fig = draw_run_file(path)
    title = fig._suptitle.get_text()
    assert "FAILED" in title and reason in title
    series, _ = _axes(fig)
    assert "failure" in _labels(series[0])
    failure_lines = [line for line in series[1].get_lines() if line.get_linestyle() == "--"]
    assert failure_lines and failure_lines[0].get_xdata()[0] == pytest.approx(time[-1])


def test_solver_run_figure_draws_every_panel(solver_run):
    fig = draw_run_file(solver_run)
    series, surfaces = _axes(fig)
    assert len(series) == 4
    assert len(surfaces) == 4  # 6 snapshots: the first, the last and two between
    assert [ax.get_title() for ax in surfaces][0].startswith("$t$ = 0 ")
    assert all(ax.collections for ax in surfaces)  # every snapshot has its φ = 0 surface


def test_snapshot_indices_spread_over_the_run():
    assert snapshot_indices(0) == []
    assert snapshot_indices(1) == [0]
    assert snapshot_indices(3) == [0, 1, 2]
    assert snapshot_indices(10) == [0, 3, 6, 9]


def test_display_mesh_of_a_fine_grid_is_coarser_and_stays_centred():
    phi = ellipsoid_phi(96, 4.0, (1.0, 1.0, 1.0), 0.1)
    vertices, faces = display_mesh(phi, 4.0 / 96)
    assert len(faces) < 12_000
    # a missing shift would move it by h = 0.042; the coarse sampling leaves a few thousandths
    assert np.abs(vertices.mean(axis=0)).max() < 0.01
    area, _ = mesh_area_volume(vertices, faces)
    assert area == pytest.approx(4 * math.pi, rel=0.02)


def _vesicle(*args, cwd=None):
    return subprocess.run([*VESICLE, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=120, check=False)


def test_vesicle_show_writes_a_png(solver_run, tmp_path):
    figure = tmp_path / "view.png"
    done = _vesicle("show", solver_run, "-o", figure)
    assert done.returncode == 0, done.stderr
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("content", [None, b"", b"not a netCDF file\n"])
def test_vesicle_show_refuses_a_bad_file_in_one_line(tmp_path, content):
    path = tmp_path / "bad.nc"
    if content is not None:
        path.write_bytes(content)
    done = _vesicle("show", path, "-o", tmp_path / "x.png")
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("vesicle: error: ") and str(path) in lines[0]
    assert not (tmp_path / "x.png").exists()


def test_vesicle_help_lists_every_command():
    done = _vesicle("--help")
    assert done.returncode == 0
    for command in ("run", "warmup", "bench", "show", "export", "animate"):
        assert command in done.stdout
    entry_point = Path(sys.executable).with_name("vesicle")
    if entry_point.exists():  # the installed command is this dispatcher
        installed = subprocess.run([str(entry_point), "--help"], capture_output=True, text=True,
                                   check=False)
        assert "show" in installed.stdout and "export" in installed.stdout


def test_solver_commands_are_handed_to_the_solver(tmp_path):
    done = _vesicle("run", "--output", tmp_path / "x.nc", "--reduced-volume", "1.5")
    assert done.returncode == 2  # as `python -m vesiclecore.cli run ...` (it logs its set-up too)
    assert done.stderr.strip().splitlines()[-1].startswith("vesicle: error: reduced_volume = 1.5")
