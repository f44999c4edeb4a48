"""Timing of the sweep aggregation on synthetic summaries (docs/performance.md, "Aggregating a sweep").

``python -m analysis.sweep_benchmark 1000 10000`` writes that many one-point summaries to a
temporary directory and times each step from the files to ``sweep.nc`` and back; ``--workers 2``
adds the read on a dask.distributed ``LocalCluster`` of that many single-threaded processes.

The summaries are files as analysis.summary writes them: one is made through the public contract
(:func:`analysis.summary.summarize_run` of a run without a file gives a complete ``failed`` point)
and written with :func:`analysis.summary.write_summary`; every synthetic run is a copy of it with
its values (sweep coordinates, ``run_id``, regime, a few variables) set in place with netCDF4,
which is ten times faster than writing each file through xarray and leaves the layout as it is.
The runs are a random half of a grid of 10 × 10 × 10 × 2⌈n/1000⌉ points, so the grid has holes.
"""

from __future__ import annotations

import argparse
import logging
import math
import shutil
import tempfile
import time
from pathlib import Path

import netCDF4
import numpy as np

from analysis.summary import summarize_run, write_summary
from analysis.summary_table import read_summaries
from analysis.sweep import combine_summaries, gridded, open_sweep, sweep_from_table, write_sweep
from analysis.variables import REGIMES, SWEEP_AXES

__all__ = ["write_synthetic_summaries", "benchmark_aggregation", "main"]

#: Values of the synthetic grid along each sweep axis but ε (whose count follows n).
_AXIS_VALUES = {
    "reduced_volume": np.linspace(0.60, 0.96, 10),
    "capillary_number": np.linspace(0.0, 4.5, 10),
    "viscosity_ratio": np.geomspace(0.1, 30.0, 10),
}


def _grid_points(n: int, rng) -> list[tuple[float, ...]]:
    """Return n distinct (τ, C_κ, λ, ε) points, a random half of the synthetic grid."""
    widths = np.linspace(0.05, 0.3, 2 * math.ceil(n / 1000))
    axes = [*(_AXIS_VALUES[name] for name in SWEEP_AXES[:3]), widths]
    shape = tuple(len(values) for values in axes)
    cells = np.sort(rng.choice(math.prod(shape), size=n, replace=False))
    return [tuple(float(values[i]) for values, i in zip(axes, np.unravel_index(cell, shape),
                                                          strict=True)) for cell in cells]


def write_synthetic_summaries(directory, n: int, seed: int = 0) -> list[Path]:
    """Write n synthetic summary files ``synthetic-<i>.nc`` into ``directory``; return their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    points = _grid_points(n, rng)
    template = directory / "template.nc.tmp"
    first = dict(zip(SWEEP_AXES, points[0], strict=True), run_id="template")
    logging.getLogger("analysis.summary").disabled = True  # the template's "failed" warning
    try:
        write_summary(summarize_run(directory / "no_run_file.nc", first), template)
    finally:
        logging.getLogger("analysis.summary").disabled = False
    index = (0,) * len(SWEEP_AXES)
    paths = []
    for i, point in enumerate(points):
        path = directory / f"synthetic-{i:06d}.nc"
        shutil.copyfile(template, path)
        regime = int(rng.integers(len(REGIMES)))
        with netCDF4.Dataset(path, "r+") as nc:
            for name, value in zip(SWEEP_AXES, point, strict=True):
                nc[name][0] = value
            nc["regime"][index] = regime
            nc["inclination_angle"][index] = rng.uniform(0.1, 0.7)
            nc["final_bending_energy"][index] = 8 * math.pi * rng.uniform(1.0, 1.6)
            nc["run_id"][index] = path.stem
            nc["status"][index] = "failed" if regime == 0 else "completed"
            nc["regime_reason"][index] = "synthetic run of the aggregation benchmark"
            nc.setncatts({"status": "failed" if regime == 0 else "completed",
                          "regime": REGIMES[regime], "run_id": path.stem,
                          "source_file": f"{path.stem}.nc"})
            nc.delncattr("failure_reason")
        paths.append(path)
    template.unlink()
    return paths


def _timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - start


def benchmark_aggregation(n: int, directory=None, client=None) -> dict:
    """Time the aggregation of n synthetic summaries; return {step: seconds} and the counts.

    Steps: ``write_summaries_s`` (making the files, not part of an aggregation), ``read_table_s``
    (:func:`analysis.summary_table.read_summaries` in this process), ``build_dataset_s``
    (:func:`analysis.sweep.sweep_from_table`), ``write_sweep_s``, ``open_sweep_s`` (open and
    load), ``gridded_s`` (the grid view); with ``client`` also ``combine_cluster_s`` (the same
    read on the cluster) and a check that both give the same dataset.

    Parameters
    ----------
    n : number of runs.
    directory : where to write the files (default a temporary directory, removed afterwards).
    client : optional dask.distributed Client (or scheduler address).
    """
    with tempfile.TemporaryDirectory(prefix="sweep-benchmark-") as scratch:
        base = Path(directory) if directory is not None else Path(scratch)
        paths, seconds = _timed(write_synthetic_summaries, base / "summaries", n)
        result = {"runs": n, "write_summaries_s": seconds}
        table, result["read_table_s"] = _timed(read_summaries, paths)
        sweep, result["build_dataset_s"] = _timed(sweep_from_table, table)
        _, result["write_sweep_s"] = _timed(write_sweep, sweep, base / "sweep.nc")
        _, result["open_sweep_s"] = _timed(lambda: open_sweep(base / "sweep.nc").load())
        grid, result["gridded_s"] = _timed(gridded, sweep)
        result["grid_cells"] = int(grid["regime"].size)
        if client is not None:
            remote, result["combine_cluster_s"] = _timed(combine_summaries, paths, client=client)
            result["cluster_matches"] = bool(remote.identical(sweep))
    result["aggregate_s"] = result["read_table_s"] + result["build_dataset_s"] + result["write_sweep_s"]
    return result


def _row(result: dict, keys) -> str:
    cells = [f"{result[key]:,}" if key in ("runs", "grid_cells") else f"{result.get(key, math.nan):.2f}"
             for key in keys]
    return "| " + " | ".join(cells) + " |"


def main(argv=None) -> None:
    """Command line: print one markdown table row per run count."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=int, nargs="+", help="numbers of synthetic runs")
    parser.add_argument("--workers", type=int, default=0,
                        help="also read on a LocalCluster of this many single-threaded processes")
    args = parser.parse_args(argv)
    keys = ["runs", "write_summaries_s", "read_table_s", "build_dataset_s", "write_sweep_s",
            "aggregate_s", "open_sweep_s", "gridded_s", "grid_cells"]
    cluster = None
    if args.workers:
        from distributed import Client, LocalCluster

        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        keys.append("combine_cluster_s")
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    try:
        client = Client(cluster) if cluster is not None else None
        for n in args.runs:
            result = benchmark_aggregation(n, client=client)
            if client is not None and not result["cluster_matches"]:
                raise SystemExit(f"{n} runs: the cluster's dataset differs from the serial one")
            print(_row(result, keys), flush=True)
    finally:
        if cluster is not None:
            client.close()
            cluster.close()


if __name__ == "__main__":
    main()
