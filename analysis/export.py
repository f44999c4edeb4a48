"""Export of one run to ParaView: the membrane in time and the final fields (``vesicle export``).

Files written into the output directory (VTK XML, binary, by the pyevtk library):

* ``surface_<k>.vtp`` (VTK PolyData), the φ = 0 surface of snapshot k (marching cubes,
  :func:`vesiclecore.shape_measures.membrane_mesh`): vertices in R about the box centre, in the
  run file's frame (x the flow, y the gradient, z the vorticity), triangles oriented outwards;
* ``surface.pvd``, the time series of those surfaces (a ParaView collection: open this file and
  the time slider steps through the snapshots at their ``snapshot_time``, τ_κ);
* ``surface_final.vtp``, the surface of the final state φ_final with point data ``sigma`` (the
  tension σ, κ/R²) and ``u`` (the disturbance velocity, R/τ_κ) interpolated (trilinearly) at the
  vertices;
* ``fields_final.vti`` (VTK ImageData), the final fields on the grid: point data ``phi``,
  ``sigma`` (κ/R²) and ``u`` (R/τ_κ, a 3-vector), one point per cell centre, origin at the first
  cell centre, spacing h (R).

A snapshot without a φ = 0 surface (a vesicle that was lost) is left out with a warning. Every
file is written to a temporary name and renamed into place; the collection file comes last.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr
from pyevtk.vtk import VtkFile, VtkGroup, VtkImageData, VtkPolyData
from scipy.ndimage import map_coordinates

from analysis.files import atomic_path
from analysis.inclination import grid_spacing
from analysis.runfile import RunFileError, open_run
from vesiclecore.shape_measures import membrane_mesh

__all__ = [
    "COLLECTION_NAME",
    "FIELDS_NAME",
    "FINAL_SURFACE_NAME",
    "ExportedRun",
    "surface_name",
    "export_run",
    "export_run_file",
    "write_surface",
    "write_fields",
    "sample_at_vertices",
]

COLLECTION_NAME = "surface.pvd"
FINAL_SURFACE_NAME = "surface_final.vtp"
FIELDS_NAME = "fields_final.vti"

_log = logging.getLogger(__name__)


def surface_name(index: int) -> str:
    """Return the file name of the surface of snapshot ``index``."""
    return f"surface_{index:04d}.vtp"


@dataclass
class ExportedRun:
    """What :func:`export_run` wrote: the surface files with their times (τ_κ), the collection
    file, the final surface and the grid fields, and the snapshots left out (no surface)."""

    surfaces: list[tuple[float, Path]] = field(default_factory=list)
    collection: Path | None = None
    final_surface: Path | None = None
    fields: Path | None = None
    skipped_times: list[float] = field(default_factory=list)


def _write_atomically(target: Path, extension: str, write: Callable[[str], None]) -> Path:
    """Run ``write(stem)``, which writes ``stem + extension`` (pyevtk adds the extension itself),
    on a temporary stem next to ``target`` and rename the file to ``target``."""
    with atomic_path(target) as tmp:
        write(str(tmp))
        os.replace(str(tmp) + extension, tmp)
    return target


def _append_vectors(vtk: VtkFile, name: str, vectors: np.ndarray) -> np.ndarray:
    """Declare an (n, 3) array as one n-tuple DataArray; return it flat, interleaved, for the
    appended section (VTK's layout: x0 y0 z0 x1 y1 z1 …)."""
    vectors = np.ascontiguousarray(vectors)
    vtk.addHeader(name, vectors.dtype.name, vectors.shape[0], 3)
    return vectors.ravel()


def write_surface(path, vertices: np.ndarray, faces: np.ndarray,
                  point_data: dict[str, np.ndarray] | None = None) -> Path:
    """Write a triangle mesh as VTK PolyData (``.vtp``).

    Parameters
    ----------
    path : the file to write.
    vertices : (n, 3) vertex coordinates (R), x, y, z.
    faces : (m, 3) vertex indices of the triangles.
    point_data : name → (n,) scalars or (n, 3) vectors at the vertices.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    connectivity = np.ascontiguousarray(faces, dtype=np.int64).ravel()
    offsets = 3 * np.arange(1, len(faces) + 1, dtype=np.int64)
    point_data = {name: np.asarray(values, dtype=np.float64)
                  for name, values in (point_data or {}).items()}

    def write(stem: str) -> None:
        vtk = VtkFile(stem, VtkPolyData)
        vtk.openGrid()
        vtk.openPiece(npoints=len(vertices), npolys=len(faces))
        appended = []
        vtk.openElement("Points")
        appended.append(_append_vectors(vtk, "points", vertices))
        vtk.closeElement("Points")
        vtk.openElement("Polys")
        for name, array in (("connectivity", connectivity), ("offsets", offsets)):
            vtk.addData(name, array)
            appended.append(array)
        vtk.closeElement("Polys")
        if point_data:
            scalars = next((n for n, v in point_data.items() if v.ndim == 1), None)
            vectors = next((n for n, v in point_data.items() if v.ndim == 2), None)
            vtk.openData("Point", scalars=scalars, vectors=vectors)
            for name, values in point_data.items():
                if values.ndim == 2:
                    appended.append(_append_vectors(vtk, name, values))
                else:
                    vtk.addData(name, values)
                    appended.append(values)
            vtk.closeData("Point")
        _close_and_append(vtk, appended)

    return _write_atomically(Path(path), VtkPolyData.ext, write)


def _close_and_append(vtk, appended) -> None:
    """Close the piece and the grid of a pyevtk file, write its appended binary data and save."""
    vtk.closePiece()
    vtk.closeGrid()
    for array in appended:
        vtk.appendData(array)
    vtk.save()


def write_fields(path, spacing: float, phi: np.ndarray, sigma: np.ndarray, u: np.ndarray) -> Path:
    """Write the fields of one state as VTK ImageData (``.vti``), one point per cell centre.

    Parameters
    ----------
    path : the file to write.
    spacing : grid spacing h (R); the origin is the first cell centre, −(n − 1)h/2 on each axis.
    phi, sigma : (nz, ny, nx) arrays, the phase field and the tension (κ/R²).
    u : (3, nz, ny, nx) array, the disturbance velocity (R/τ_κ), components x, y, z.
    """
    phi = np.ascontiguousarray(phi, dtype=np.float64)
    sigma = np.ascontiguousarray(sigma, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    nz, ny, nx = phi.shape
    origin = tuple(-(n - 1) / 2.0 * spacing for n in (nx, ny, nz))
    # VTK orders points x fastest, then y, then z: the C order of a (z, y, x) array
    velocity = np.moveaxis(u, 0, -1).reshape(-1, 3)

    def write(stem: str) -> None:
        vtk = VtkFile(stem, VtkImageData)
        end = (nx - 1, ny - 1, nz - 1)
        vtk.openGrid(start=(0, 0, 0), end=end, origin=origin, spacing=(spacing,) * 3)
        vtk.openPiece(start=(0, 0, 0), end=end)
        vtk.openData("Point", scalars="phi", vectors="u")
        appended = []
        for name, values in (("phi", phi.ravel()), ("sigma", sigma.ravel())):
            vtk.addData(name, values)
            appended.append(values)
        appended.append(_append_vectors(vtk, "u", velocity))
        vtk.closeData("Point")
        _close_and_append(vtk, appended)

    return _write_atomically(Path(path), VtkImageData.ext, write)


def sample_at_vertices(field_zyx: np.ndarray, vertices: np.ndarray, spacing: float) -> np.ndarray:
    """Return a grid field (nz, ny, nx) interpolated trilinearly at vertices (n, 3) given in R
    about the box centre (x, y, z order, as :func:`vesiclecore.shape_measures.membrane_mesh`)."""
    field_zyx = np.asarray(field_zyx, dtype=np.float64)
    centre = (np.asarray(field_zyx.shape[::-1], dtype=float) - 1.0) / 2.0  # x, y, z
    index_xyz = np.asarray(vertices, dtype=float) / spacing + centre
    return map_coordinates(field_zyx, index_xyz[:, ::-1].T, order=1, mode="nearest")


def _write_collection(path: Path, surfaces: list[tuple[float, Path]]) -> Path:
    def write(stem: str) -> None:
        group = VtkGroup(stem)  # the listed files are named relative to the collection's folder
        for time, surface in surfaces:
            group.addFile(str(surface), sim_time=float(time))
        group.save()

    return _write_atomically(path, ".pvd", write)


def export_run(run: xr.Dataset, out_dir) -> ExportedRun:
    """Write the ParaView files of one run (module docstring) into ``out_dir`` (created if
    needed); ``run`` is a run file opened with :func:`analysis.runfile.open_run`."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    spacing = grid_spacing(run)
    exported = ExportedRun()
    if "phi" in run and run.sizes.get("snapshot", 0):
        times = np.asarray(run["snapshot_time"].values, dtype=float)
        for index, time in enumerate(times):
            phi = run["phi"].isel(snapshot=index).values
            try:
                vertices, faces = membrane_mesh(phi, spacing)
            except ValueError:
                _log.warning("snapshot %d (t = %g): no phi = 0 surface; left out", index, time)
                exported.skipped_times.append(float(time))
                continue
            path = write_surface(out_dir / surface_name(index), vertices, faces)
            exported.surfaces.append((float(time), path))
    phi = run["phi_final"].values
    sigma = run["sigma_final"].values
    u = run["u_final"].transpose("component", "z", "y", "x").values
    try:
        vertices, faces = membrane_mesh(phi, spacing)
    except ValueError:
        _log.warning("final state: no phi = 0 surface; %s not written", FINAL_SURFACE_NAME)
    else:
        velocity = np.stack([sample_at_vertices(c, vertices, spacing) for c in u], axis=1)
        exported.final_surface = write_surface(
            out_dir / FINAL_SURFACE_NAME, vertices, faces,
            point_data={"sigma": sample_at_vertices(sigma, vertices, spacing), "u": velocity})
    exported.fields = write_fields(out_dir / FIELDS_NAME, spacing, phi, sigma, u)
    exported.collection = _write_collection(out_dir / COLLECTION_NAME, exported.surfaces)
    return exported


def export_run_file(path, out_dir) -> ExportedRun:
    """Return :func:`export_run` of the run file ``path``; :class:`RunFileError` naming the file
    when it is missing, unreadable, not a run file or holds no final state."""
    path = Path(path)
    with open_run(path) as run:
        missing = [name for name in ("phi_final", "sigma_final", "u_final") if name not in run]
        if missing:
            raise RunFileError(f"{path}: run file lacks {', '.join(missing)}: nothing to export")
        return export_run(run, out_dir)
