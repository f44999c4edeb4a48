"""``vesicle bench`` produces the documented report, with figures that make sense."""

import json
import subprocess
import sys

import pytest

from vesiclecore.benchmark import run_benchmark


def test_benchmark_report_has_the_documented_keys_and_sane_values():
    report = run_benchmark(sizes=[32], repeats=1, threads=1, progress=False, compile_times=False)
    entry = report["sizes"]["32"]
    for key in ("step_seconds", "floor_seconds", "points_per_second", "peak_memory_bytes"):
        assert entry[key] > 0, key
    assert entry["floor_seconds"] < entry["step_seconds"]
    assert entry["points_per_second"] == pytest.approx(32**3 / entry["step_seconds"])
    breakdown = entry["breakdown_seconds"]
    assert breakdown["rate_evaluation"] >= breakdown["geometry"]
    assert report["numpy_reference_speedup"]["32"] > 1.0
    assert report["threads"] == 1
    # a step of the GMRES (viscosity contrast) path needs more transforms than the direct one
    assert entry["contrast"]["ffts_per_step"] > entry["uniform"]["ffts_per_step"]


@pytest.mark.slow
def test_bench_command_prints_one_json_object():
    out = subprocess.run([sys.executable, "-m", "vesiclecore.cli", "bench", "--json", "--sizes",
                          "32,48", "--repeats", "1"], capture_output=True, text=True, check=True)
    report = json.loads(out.stdout)
    for key in ("numpy_reference_speedup", "threads", "compile_seconds_cold",
                "compile_seconds_cached"):
        assert key in report
