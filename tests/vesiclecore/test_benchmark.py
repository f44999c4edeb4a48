"""``vesicle bench`` produces the documented report, with figures that make sense."""

import json
import subprocess
import sys

import numpy as np
import pytest

from vesiclecore import benchmark
from vesiclecore.benchmark import run_benchmark


def test_benchmark_report_has_the_documented_keys_and_sane_values():
    report = run_benchmark(sizes=[32], repeats=1, threads=1, progress=False, compile_times=False)
    entry = report["sizes"]["32"]
    for key in ("step_seconds", "floor_seconds", "points_per_second", "peak_memory_bytes"):
        assert entry[key] > 0, key
    assert entry["floor_seconds"] < entry["step_seconds"]
    assert entry["points_per_second"] == pytest.approx(32**3 / entry["step_seconds"])
    breakdown = entry["breakdown_seconds"]
    # the rate evaluation contains the geometry, but the two are timed apart (one repeat each):
    # on a loaded machine the larger share that the geometry now has can come out a little
    # above the whole
    assert breakdown["rate_evaluation"] >= 0.75 * breakdown["geometry"]
    assert report["numpy_reference_speedup"]["32"] > 1.0
    assert report["threads"] == 1
    # one thread: the RKC2 step with every kernel serial, threaded, and as dispatched
    variants = entry["kernel_variants"]
    for key in ("rkc2_step_seconds_all_serial", "rkc2_step_seconds_all_threaded",
                "rkc2_step_seconds_default"):
        assert variants[key] > 0, key
    assert variants["default_speedup_over_all_serial"] == pytest.approx(
        variants["rkc2_step_seconds_all_serial"] / variants["rkc2_step_seconds_default"])
    # a step of the GMRES (viscosity contrast) path needs more transforms than the direct one
    assert entry["contrast"]["ffts_per_step"] > entry["uniform"]["ffts_per_step"]
    # λ = 2, 5, 10, the first also under its old key; a larger contrast needs more iterations
    contrasts = entry["viscosity_contrast"]
    assert entry["contrast"] == contrasts["2"]
    iterations = [contrasts[ratio]["gmres_iterations_per_rate_evaluation"]
                  for ratio in ("2", "5", "10")]
    assert 0 < iterations[0] <= iterations[1] <= iterations[2]
    for ratio in ("2", "5", "10"):
        assert contrasts[ratio]["viscosity_ratio"] == float(ratio)
        assert contrasts[ratio]["step_ratio_to_uniform"] > 1.0


def test_thread_scaling_times_both_thread_counts_interleaved(monkeypatch):
    """Each phase is timed 1, n, 1, n, … with the thread count set before every call."""
    calls = []
    monkeypatch.setattr(benchmark, "set_threads", lambda count: calls.append(count))
    result = benchmark._thread_scaling(32, repeats=2, threads=2)
    phases = ("step", "rate_evaluation", "geometry", "forces", "stokes_ffts")
    assert tuple(result["phase_seconds"]) == phases
    # two set-ups, then per phase one warm-up call each and two interleaved repeats
    assert calls == [1, 2] + [1, 2, 1, 2, 1, 2] * len(phases)
    for phase in phases:
        seconds = result["phase_seconds"][phase]
        assert seconds["1"] > 0 and seconds["2"] > 0
        assert result["phase_speedup"][phase] == pytest.approx(seconds["1"] / seconds["2"])
    assert result["speedup"] == result["phase_speedup"]["step"]
    assert result["step_seconds_2_threads"] == result["phase_seconds"]["step"]["2"]
    assert result["interleaved"] is True and result["size"] == 32


@pytest.mark.parametrize("flag, compile_times", [([], True), (["--no-compile-times"], False)])
def test_bench_command_leaves_out_the_compile_times_on_request(monkeypatch, capsys, flag,
                                                                 compile_times):
    from vesiclecore import cli

    seen = {}

    def fake_run_benchmark(**options):
        seen.update(options)
        return {"threads": 1}

    monkeypatch.setattr(benchmark, "run_benchmark", fake_run_benchmark)
    assert cli.main(["bench", "--json", "--sizes", "32", *flag]) == 0
    assert seen["compile_times"] is compile_times and seen["sizes"] == [32]
    assert json.loads(capsys.readouterr().out) == {"threads": 1}


@pytest.mark.slow
def test_bench_command_prints_one_json_object():
    out = subprocess.run([sys.executable, "-m", "vesiclecore.cli", "bench", "--json", "--sizes",
                          "32,48", "--repeats", "1"], capture_output=True, text=True, check=True)
    report = json.loads(out.stdout)
    for key in ("numpy_reference_speedup", "threads", "compile_seconds_cold",
                "compile_seconds_cached"):
        assert key in report


def test_time_to_accuracy_is_the_entry_into_the_final_band():
    """θ(t) = θ∞ + A e^(−t/τ): the band |θ − θ∞| ≤ δ is entered for good at t = τ ln(A/δ)."""
    from vesiclecore.time_to_solution import time_to_accuracy

    times = np.linspace(0.0, 5.0, 501)
    angles = 0.4 + 0.1 * np.exp(-times / 0.5)
    entered = time_to_accuracy(times, angles, 0.4, 1e-3)
    assert entered == pytest.approx(0.5 * np.log(0.1 / 1e-3), abs=0.011)
    # an excursion out of the band after a first entry delays the answer to the last entry
    angles[300] = 0.5
    assert time_to_accuracy(times, angles, 0.4, 1e-3) == pytest.approx(times[301])
    # a series that ends outside the band never converged
    assert np.isnan(time_to_accuracy(times, angles + 0.01, 0.4, 1e-3))
    # inside the band from the start
    assert time_to_accuracy(times, np.full_like(times, 0.4), 0.4, 1e-3) == 0.0


@pytest.mark.parametrize("bad, name", [
    ({"accuracy_degrees": -0.2}, "accuracy_degrees"),
    ({"settle_tolerance": -1e-3}, "settle_tolerance"),
    ({"reference_end_time": 0.5}, "reference_end_time"),
    ({"capillary_number": 0.0}, "capillary_number"),
])
def test_time_to_solution_refuses_bad_input_before_any_run(monkeypatch, bad, name):
    from vesiclecore import time_to_solution

    def no_run(*_args):
        raise AssertionError("a run started before the input was checked")

    monkeypatch.setattr(time_to_solution, "_run", no_run)
    with pytest.raises(ValueError, match=name):
        time_to_solution.measure_time_to_solution(progress=False, **bad)


def _keller_skalak_tumbling(times, theta0, a, b):
    """θ(t) of dθ/dt = −a + b cos 2θ (a > b > 0: tumbling), integrated on a fine grid."""
    from scipy.integrate import solve_ivp

    solution = solve_ivp(lambda _t, y: -a + b * np.cos(2 * y), (times[0], times[-1]), [theta0],
                         t_eval=times, rtol=1e-11, atol=1e-12)
    return solution.y[0]


def test_passage_times_are_one_period_apart_for_keller_skalak_tumbling():
    """For dθ/dt = −a + b cos 2θ the time per half-turn is π/√(a² − b²); the passages through
    −90° − kπ are that far apart even though the rotation is non-uniform."""
    from vesiclecore.observers import passage_times

    a, b = 1.0, 0.8
    period = np.pi / np.sqrt(a**2 - b**2)
    times = np.linspace(0.0, 3.4 * period, 1201)
    angles = _keller_skalak_tumbling(times, 0.4, a, b)
    passages = passage_times(times, angles)
    assert len(passages) == 3
    assert np.diff(passages) == pytest.approx([period, period], rel=2e-4)
    # the first passage: from θ = 0.4 to −π/2, ∫ dθ/(a − b cos 2θ) over (−π/2, 0.4)
    from scipy.integrate import quad

    first = quad(lambda th: 1.0 / (a - b * np.cos(2 * th)), -np.pi / 2, 0.4)[0]
    assert passages[0] == pytest.approx(first, rel=1e-3)
    # a tank-treading angle never passes −90°; a series that starts beyond a level skips it
    assert passage_times(times, np.full_like(times, 0.3)).size == 0
    assert passage_times(times[600:], angles[600:])[0] == pytest.approx(passages[1], rel=1e-6)


def test_passage_stop_stops_after_its_number_of_passages():
    from types import SimpleNamespace

    from vesiclecore.observers import PassageStop

    stop = PassageStop(2)
    for theta, expected in ((0.4, None), (-1.6, None), (-4.0, None), (-4.72, "passed")):
        reason = stop(SimpleNamespace(unwrapped=[0.4, theta]))
        assert (reason is None) if expected is None else expected in reason
    with pytest.raises(ValueError, match="passages"):
        PassageStop(0)


@pytest.mark.parametrize("bad, name", [
    ({"periods": 0}, "periods"),
    ({"periods": 1.5}, "periods"),
    ({"max_time": -1.0}, "max_time"),
    ({"capillary_number": 0.0}, "capillary_number"),
    ({"viscosity_ratio": -2.0}, "viscosity_ratio"),
])
def test_tumbling_time_to_solution_refuses_bad_input_before_any_run(monkeypatch, bad, name):
    from vesiclecore import time_to_solution

    def no_run(*_args, **_kwargs):
        raise AssertionError("a run started before the input was checked")

    monkeypatch.setattr(time_to_solution, "_run", no_run)
    with pytest.raises(ValueError, match=name):
        time_to_solution.measure_tumbling_time_to_solution(progress=False, **bad)


@pytest.mark.parametrize("case", ["tumbling", "both"])
def test_time_to_solution_command_refuses_a_bad_grid_with_one_line(case):
    """A bad --points is refused by the parameter checks with the parameter's name and exit
    code 2, before the first (hour-long) run starts."""
    out = subprocess.run([sys.executable, "-m", "vesiclecore.cli", "bench", "--time-to-solution",
                          "--case", case, "--points", "-4", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    assert "grid_points" in out.stderr and "Traceback" not in out.stderr
    assert out.stdout == ""


def _stored_tumbling_report(**case_changes):
    """A report of the tumbling case as `vesicle bench --time-to-solution --json` writes it, with
    an RK4 run of period 20 (passages at 16, 36, 56 τ_κ)."""
    from vesiclecore.time_to_solution import TUMBLING_MEMBRANE

    case = dict(reduced_volume=0.9, capillary_number=0.5, viscosity_ratio=20.0,
                interface_width=0.15, grid_points=48, box_length=6.0, initial_inclination=0.4,
                threads=1, output_interval=0.1, snapshot_interval=1.0e9, end_time=150.0,
                **TUMBLING_MEMBRANE, periods=2, time_integrators=["rk4", "rkc2"])
    case.update(case_changes)
    rk4 = {"passage_times": [16.0, 36.0, 56.0], "period": 20.0, "wall_seconds": 3000.0,
           "rate_evaluations": 65000, "time_step": 3.45e-3}
    return json.loads(json.dumps({"time_to_solution": {}, "tumbling": {"case": case, "rk4": rk4}}))


@pytest.mark.parametrize("changes, name", [
    ({"viscosity_ratio": 15.0}, "viscosity_ratio"),
    ({"grid_points": 32}, "grid_points"),
    ({"periods": 1}, "periods"),
])
def test_a_stored_reference_of_another_case_is_refused_before_any_run(monkeypatch, changes, name):
    from vesiclecore import time_to_solution

    def no_run(*_args, **_kwargs):
        raise AssertionError("a run started before the stored reference was checked")

    monkeypatch.setattr(time_to_solution, "_run", no_run)
    with pytest.raises(ValueError, match=f"reference: its case has {name}"):
        time_to_solution.measure_tumbling_time_to_solution(
            progress=False, stored_reference=_stored_tumbling_report(**changes))


def test_a_stored_reference_replaces_the_rk4_run_and_rkc2_gets_its_own_tolerance(monkeypatch):
    """With a stored reference only RKC2 runs, at the tolerance asked for; the period error is
    against the stored RK4 period."""
    from vesiclecore import time_to_solution

    started = []

    def fake_run(parameters, _progress, observers=()):
        started.append((parameters.time_integrator, parameters.stokes_tolerance))
        times = np.linspace(0.0, 57.0, 571)
        angles = 0.4 - (np.pi / 20.2) * (times - 16.0) - (0.4 + np.pi / 2)  # −90° at t = 16
        return {"time_step": 0.02, "steps": 2850, "simulated_time": 57.0, "wall_seconds": 600.0,
                "times": times, "angles": angles, "rate_evaluations": 17000}

    monkeypatch.setattr(time_to_solution, "_run", fake_run)
    report = time_to_solution.measure_tumbling_time_to_solution(
        progress=False, stokes_tolerance=1e-4, stored_reference=_stored_tumbling_report())
    assert started == [("rkc2", 1e-4)]
    summary = report["time_to_solution"]["tumbling"]
    assert summary["reference_period"] == 20.0 and summary["reference_wall_seconds"] == 3000.0
    assert summary["period"] == pytest.approx(20.2, rel=1e-3)
    assert summary["period_relative_error"] == pytest.approx(0.01, rel=0.05)
    assert summary["speedup"] == pytest.approx(5.0)
    assert "stored report" in summary["reference"]


def test_time_to_solution_command_refuses_an_unreadable_reference_with_one_line(tmp_path):
    broken = tmp_path / "report.json"
    broken.write_text("{not json")
    for extra in (["--reference", str(broken)], ["--reference", str(tmp_path / "absent.json")],
                  ["--reference", str(broken), "--case", "tank_treading"]):
        out = subprocess.run([sys.executable, "-m", "vesiclecore.cli", "bench",
                              "--time-to-solution", "--json", *extra],
                             capture_output=True, text=True, timeout=120)
        assert out.returncode == 2, out.stderr
        assert "--reference" in out.stderr and "Traceback" not in out.stderr
        assert out.stdout == ""
