"""The ParaView export of one run (analysis.export, ``vesicle export``), read back file by file."""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from solver_runs import write_shear_run
from vtk_xml import read_vtk_xml

from analysis.export import (
    COLLECTION_NAME,
    FIELDS_NAME,
    FINAL_SURFACE_NAME,
    export_run_file,
    sample_at_vertices,
    surface_name,
)
from analysis.runfile import open_run
from vesiclecore.shape_measures import mesh_area_volume


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    return write_shear_run(tmp_path_factory.mktemp("solver") / "shear.nc")


@pytest.fixture(scope="module")
def exported(run_file, tmp_path_factory):
    return export_run_file(run_file, tmp_path_factory.mktemp("export") / "paraview")


def _triangles(arrays):
    faces = arrays["connectivity"].reshape(-1, 3)
    assert np.array_equal(arrays["offsets"], 3 * np.arange(1, len(faces) + 1))
    return arrays["points"], faces


def test_each_surface_has_the_area_the_run_file_measured(run_file, exported):
    """The run file's area is measured on the float64 φ at each sample; the snapshots are float32
    copies of the same φ, so the two meshes agree to the rounding of float32 (~1e-7)."""
    with open_run(run_file) as run:
        times = run["snapshot_time"].values
        area = run["area"]
        assert len(exported.surfaces) == len(times) == 6
        for index, (time, path) in enumerate(exported.surfaces):
            assert path.name == surface_name(index) and time == times[index]
            root, arrays = read_vtk_xml(path)
            assert root.get("type") == "PolyData"
            vertices, faces = _triangles(arrays)
            measured, _ = mesh_area_volume(vertices, faces)
            expected = float(area.sel(time=time, method="nearest"))
            assert measured == pytest.approx(expected, rel=1e-5), time
            assert np.abs(vertices).max() < 2.0  # R about the box centre (box half-width 3 R)


def test_collection_lists_every_snapshot_at_its_time(run_file, exported):
    root = ET.parse(exported.collection).getroot()
    assert exported.collection.name == COLLECTION_NAME and root.get("type") == "Collection"
    entries = root.findall("./Collection/DataSet")
    with open_run(run_file) as run:
        times = run["snapshot_time"].values
    assert [entry.get("file") for entry in entries] == [surface_name(i) for i in range(len(times))]
    np.testing.assert_allclose([float(entry.get("timestep")) for entry in entries], times)
    for entry in entries:
        assert (exported.collection.parent / entry.get("file")).is_file()


def test_grid_fields_are_the_final_state_point_for_point(run_file, exported):
    root, arrays = read_vtk_xml(exported.fields)
    assert exported.fields.name == FIELDS_NAME and root.get("type") == "ImageData"
    image = root.find("ImageData")
    with open_run(run_file) as run:
        phi, sigma = run["phi_final"].values, run["sigma_final"].values
        u = run["u_final"].transpose("component", "z", "y", "x").values
        x = run["x"].values
    n = phi.shape[0]
    assert image.get("WholeExtent").split() == ["0", str(n - 1)] * 3
    np.testing.assert_allclose([float(v) for v in image.get("Origin").split()], [x[0]] * 3)
    np.testing.assert_allclose([float(v) for v in image.get("Spacing").split()], [x[1] - x[0]] * 3)
    assert arrays["phi"].shape == arrays["sigma"].shape == (n**3,) and arrays["u"].shape == (n**3, 3)
    for i, j, k in [(0, 0, 0), (3, 7, 11), (n - 1, 5, 2), (12, 12, 12)]:  # x, y, z indices
        point = i + n * (j + n * k)  # VTK's order: x fastest
        assert arrays["phi"][point] == phi[k, j, i]
        assert arrays["sigma"][point] == sigma[k, j, i]
        np.testing.assert_array_equal(arrays["u"][point], u[:, k, j, i])


def test_final_surface_carries_tension_and_velocity(run_file, exported):
    root, arrays = read_vtk_xml(exported.final_surface)
    assert exported.final_surface.name == FINAL_SURFACE_NAME
    vertices, faces = _triangles(arrays)
    assert arrays["sigma"].shape == (len(vertices),) and arrays["u"].shape == (len(vertices), 3)
    with open_run(run_file) as run:
        sigma = run["sigma_final"].values
        area = float(run["area"][-1])
    assert sigma.min() <= arrays["sigma"].min() and arrays["sigma"].max() <= sigma.max()
    assert mesh_area_volume(vertices, faces)[0] == pytest.approx(area, rel=1e-5)


def test_vertex_sampling_is_exact_for_a_linear_field():
    n, h = 8, 0.5
    c = (np.arange(n) - (n - 1) / 2) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    field = 2.0 * x - y + 3.0 * z + 1.0
    vertices = np.array([[0.1, -0.3, 0.7], [-1.2, 0.25, 0.0], [1.5, 1.5, -1.5]])
    expected = 2.0 * vertices[:, 0] - vertices[:, 1] + 3.0 * vertices[:, 2] + 1.0
    np.testing.assert_allclose(sample_at_vertices(field, vertices, h), expected, rtol=1e-12)


def _vesicle(*args):
    return subprocess.run([sys.executable, "-m", "analysis.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120, check=False)


def test_vesicle_export_writes_the_files(run_file, tmp_path):
    done = _vesicle("export", run_file, tmp_path / "out")
    assert done.returncode == 0, done.stderr
    names = {p.name for p in (tmp_path / "out").iterdir()}
    assert {COLLECTION_NAME, FIELDS_NAME, FINAL_SURFACE_NAME, surface_name(0)} <= names
    assert not [name for name in names if name.endswith(".tmp")]


def test_vesicle_export_refuses_a_bad_file_in_one_line(tmp_path):
    path = tmp_path / "notes.nc"
    path.write_text("not a run file\n")
    done = _vesicle("export", path, tmp_path / "out")
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    assert line.startswith("vesicle: error: ") and str(path) in line
