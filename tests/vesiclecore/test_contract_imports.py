"""The parameter contract is importable without the compiler: the workflow validates a sweep's
runs with it while Snakemake parses, and must not load Numba or pyFFTW for that."""

import subprocess
import sys


def test_parameter_contract_imports_without_numba():
    code = ("import sys, vesiclecore.config, vesiclecore.shapes, vesiclecore.grid, vesiclecore.io; "
            "from vesiclecore.config import SimulationParameters; "
            "SimulationParameters(reduced_volume=0.7, initial_shape='discocyte'); "
            "print(sorted(m for m in ('numba', 'pyfftw') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
