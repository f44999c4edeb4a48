"""The exploration notebook runs headless on a tiny synthetic sweep: summary files or a sweep file."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from synthetic_runs import write_summary_files

import analysis
from analysis.sweep import combine_summaries, write_sweep

NOTEBOOK = Path(analysis.__file__).parent / "notebooks" / "explore_sweep.ipynb"


@pytest.fixture(params=["summary directory", "sweep file"])
def location(request, tmp_path):
    summaries = write_summary_files(tmp_path / "summaries")
    if request.param == "summary directory":
        return summaries
    return write_sweep(combine_summaries(sorted(summaries.glob("*.nc"))), tmp_path / "sweep.nc")


def test_notebook_runs_on_summaries_and_on_a_sweep_file(location, tmp_path, monkeypatch):
    monkeypatch.setenv("VESICLE_SWEEP", str(location))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(notebook, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    assert not any(out.get("output_type") == "error" for cell in notebook.cells
                   for out in cell.get("outputs", []))
    outputs = "\n".join(
        out.get("text", "") + str(out.get("data", {}).get("text/plain", ""))
        for cell in notebook.cells if cell.cell_type == "code" for out in cell.outputs
    )
    assert str(location) in outputs
    # the default grid of write_summary_files: 6 runs, 4 tank-treading and 2 tumbling
    assert "runs in the sweep: 6" in outputs
    assert "'tank_treading': 4" in outputs and "'tumbling': 2" in outputs
    table = next(str(out["data"]["text/plain"]) for out in notebook.cells[5].outputs
                 if "data" in out)
    assert "tank_treading" in table and "tumbling" in table  # regimes by name, not by code
