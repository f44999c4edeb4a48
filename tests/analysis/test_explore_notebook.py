"""The exploration notebook runs headless on a tiny synthetic sweep of summary files."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from synthetic_runs import write_summary_files

import analysis

NOTEBOOK = Path(analysis.__file__).parent / "notebooks" / "explore_sweep.ipynb"


@pytest.fixture
def summaries(tmp_path):
    return write_summary_files(tmp_path / "summaries")


def test_notebook_runs_on_summary_directory(summaries, tmp_path, monkeypatch):
    monkeypatch.setenv("VESICLE_SWEEP", str(summaries))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(notebook, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    outputs = "\n".join(
        out.get("text", "") + str(out.get("data", {}).get("text/plain", ""))
        for cell in notebook.cells if cell.cell_type == "code" for out in cell.outputs
    )
    assert str(summaries) in outputs
    assert "lazy (dask-backed): True" in outputs
    # finest-ε slice aside, the counts are over the whole grid: 4 tank-treading, 2 tumbling
    assert "'tank_treading': 4" in outputs and "'tumbling': 2" in outputs
    assert not any(out.get("output_type") == "error" for cell in notebook.cells
                   for out in cell.get("outputs", []))
