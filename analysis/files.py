"""Every file the analysis writes goes through here, atomically (docs/contributing.md, habit 7).

Each writer goes through :func:`vesiclecore.io.atomic_path`: a temporary file in the destination
directory renamed into place, so a reader (or a Snakemake rule that dies half-way) never sees a
partial file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vesiclecore.io import atomic_path

__all__ = ["atomic_path", "write_netcdf", "write_csv", "save_figure", "netcdf_encoding"]



def write_netcdf(ds, path, encoding: dict | None = None) -> Path:
    """Write an xarray Dataset to netCDF-4 atomically; return the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding or {})
    return path


def write_csv(frame, path) -> Path:
    """Write a pandas DataFrame to CSV (no index) atomically; return the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False)
    return path


def save_figure(fig, path_stem, formats=("png", "svg"), dpi: int = 150) -> list:
    """Save a matplotlib figure as ``path_stem.<fmt>`` for each format, atomically."""
    stem = Path(path_stem)
    if stem.suffix.lower() in {".png", ".svg", ".pdf"}:
        stem = stem.with_suffix("")
    paths = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi)
        paths.append(path)
    return paths


def netcdf_encoding(ds) -> dict:
    """Return the netCDF encoding of a summary or sweep dataset (one place for all of it).

    ``regime`` is stored as int8 codes without a fill value (every run has a regime, so it reads
    back as int8); floats as float64 with NaN fill; strings as variable-length strings.
    """
    encoding = {}
    for name, var in ds.data_vars.items():
        if name == "regime":
            encoding[name] = {"dtype": "int8", "_FillValue": None}
        elif var.dtype.kind == "f":
            encoding[name] = {"dtype": "float64", "_FillValue": np.nan}
        elif var.dtype.kind in "OUS":
            encoding[name] = {"dtype": str}
    return encoding
