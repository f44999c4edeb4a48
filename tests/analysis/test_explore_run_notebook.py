"""The single-run notebook runs headless on a tiny run file written by the solver."""

from pathlib import Path

import nbformat
from nbclient import NotebookClient
from solver_runs import write_shear_run

import analysis

NOTEBOOK = Path(analysis.__file__).parent / "notebooks" / "explore_run.ipynb"


def test_notebook_runs_on_one_run_file(tmp_path, monkeypatch):
    run_file = write_shear_run(tmp_path / "shear.nc")
    monkeypatch.setenv("VESICLE_RUN", str(run_file))
    monkeypatch.setenv("VESICLE_EXPORT_DIR", str(tmp_path / "paraview"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(notebook, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    outputs = "\n".join(
        out.get("text", "") + str(out.get("data", {}).get("text/plain", ""))
        for cell in notebook.cells if cell.cell_type == "code" for out in cell.outputs
    )
    assert str(run_file) in outputs
    assert "status: completed" in outputs and "regime:" in outputs
    assert "Keller & Skalak (1982)" in outputs
    assert (tmp_path / "paraview" / "surface.pvd").is_file()
    assert not any(out.get("output_type") == "error" for cell in notebook.cells
                   for out in cell.get("outputs", []))
