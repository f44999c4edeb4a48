"""``vesicle bench``: the cost of a full time step against the machine's floor, in one process.

For each grid size N the benchmark builds a realistic state (prolate τ = 0.9 vesicle in shear,
C_κ = 0.5) and measures, as medians over repeats with min–max:

- the full RK4 step (4 rate evaluations: geometry, both forces, Stokes solve, tension and
  phase-field rates, RK combination), for λ = 1 (direct Stokes) and λ = 2, 5, 10 (GMRES,
  viscosity contrast), as seconds per step and grid-point updates per second, with the GMRES
  iterations per rate evaluation and the step's cost against the λ = 1 step; and the RKC2 step
  of the default integrator with its longer dt, as seconds per unit of simulated time against
  RK4's;
- a breakdown of one rate evaluation by phase (geometry, forces, Stokes FFTs, pointwise updates);
- the floor: the FFT time of the transforms one step needs with the solver's own plans and
  threads, plus the time to stream the bytes a fully fused step must read and write once, at the
  bandwidth of a triad measured over arrays of that size;
- the same rate evaluation written with the NumPy reference twins (N ≤ 48);
- peak memory of the solver's arrays; 1 versus 2 threads at the largest size, the step and the
  phases of a rate evaluation, each timed interleaved in one process (``thread_scaling``);
- with one thread, the RKC2 step with every grid kernel in its serial variant, in its threaded
  one and as dispatched by default (``kernel_variants``, interleaved).
Compile time is measured in a fresh subprocess with an empty and then with a warm Numba cache.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np

from vesiclecore._runtime import get_threads, kernel_variant, set_threads
from vesiclecore.config import SimulationParameters
from vesiclecore.initial_state import initial_phase_field_of
from vesiclecore.integrator import RK4Stepper, RKC2Stepper
from vesiclecore.model import VesicleModel

__all__ = ["run_benchmark", "DEFAULT_SIZES"]

DEFAULT_SIZES = (32, 48, 64, 96, 128)
#: float64 fields a fully fused step must read (φ, σ) and write (φ, σ, u) once per stage
FUSED_STEP_FIELD_PASSES = 4 * (2 + 2 + 3)
#: viscosity ratios λ of the contrast steps; the first is also reported as ``contrast``
CONTRAST_RATIOS = (2.0, 5.0, 10.0)


def _parameters(points: int, viscosity_ratio: float = 1.0, threads: int = 1):
    """τ = 0.9 in shear in a box of side 5.2 R with ε/h = 1.2 (ε = 0.195 at N = 32, 0.049 at 128)."""
    box = 5.2
    return SimulationParameters(
        reduced_volume=0.9, capillary_number=0.5, viscosity_ratio=viscosity_ratio,
        interface_width=1.2 * box / points, grid_points=points, box_length=box, threads=threads,
        time_integrator="rk4",
    )


def _timed(function, repeats):
    function()  # warm caches and plans
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return {"median": statistics.median(samples), "min": min(samples), "max": max(samples)}


def _interleaved(functions: dict, repeats):
    """Median seconds of each function, timed in turn (A, B, A, B, …) after one call each, so
    that a drifting machine affects all alike."""
    for function in functions.values():
        function()
    samples = {name: [] for name in functions}
    for _ in range(repeats):
        for name, function in functions.items():
            start = time.perf_counter()
            function()
            samples[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in samples.items()}


def _kernel_variants(stepper, phi, sigma, dt, repeats):
    """One-thread RKC2 step with every grid kernel serial against the default choice
    (:func:`vesiclecore._runtime.jit_parallel`), interleaved."""
    def step_as(variant):
        def step():
            with kernel_variant(variant):
                stepper.step(phi.copy(), sigma.copy(), dt)
        return step

    def step_default():
        stepper.step(phi.copy(), sigma.copy(), dt)

    medians = _interleaved({"serial": step_as("serial"), "default": step_default,
                            "threaded": step_as("threaded")}, repeats)
    return {"rkc2_step_seconds_all_serial": medians["serial"],
            "rkc2_step_seconds_all_threaded": medians["threaded"],
            "rkc2_step_seconds_default": medians["default"],
            "default_speedup_over_all_serial": medians["serial"] / medians["default"]}


def _state(model, params):
    phi = initial_phase_field_of(params, model.grid.coordinates, inclination=0.4)
    sigma = np.zeros(model.grid.shape)
    return phi, sigma


def _triad_bandwidth(n_points, repeats):
    """Bytes per second of a = b + s c over three float64 arrays of n_points (2 reads, 1 write)."""
    from vesiclecore.integrator import _finish

    a, b, c = (np.random.default_rng(i).random(n_points) for i in range(3))
    d, e, f = (np.random.default_rng(i + 3).random(n_points) for i in range(3))
    timing = _timed(lambda: _finish(a, d, b, e, c, f, 1e-9), repeats)
    return 9 * 8 * n_points / timing["median"]  # _finish: 6 reads + 2 writes + 1 re-read ≈ 9


def _phase_breakdown(model, phi, sigma, repeats):
    dphi, dsigma = np.zeros_like(phi), np.zeros_like(phi)
    model.rates(phi, sigma, dphi, dsigma)
    stokes = model.stokes
    phases = {
        "geometry": lambda: model.geometry(phi),
        "forces": lambda: model.forces(sigma),
        "stokes_ffts": (lambda: [plan.execute() for plan in stokes._forward + stokes._backward]),
        "stokes_solve": lambda: model.solve_flow(phi),
    }
    result = {name: _timed(fn, repeats)["median"] for name, fn in phases.items()}
    total = _timed(lambda: model.rates(phi, sigma, dphi, dsigma), repeats)["median"]
    result["rate_evaluation"] = total
    result["pointwise_updates"] = max(
        0.0, total - result["geometry"] - result["forces"] - result["stokes_solve"]
    )
    return result


def _thread_scaling(points, repeats, threads):
    """The RK4 step and the phases of one rate evaluation (λ = 1) with one thread and with
    ``threads``, each pair timed interleaved (1, n, 1, n, …) so that a drifting machine affects
    both alike. One model per thread count: an FFTW plan keeps the thread count it was made with.
    """
    timings = {}
    for count in (1, threads):
        set_threads(count)
        params = _parameters(points, 1.0, count)
        model = VesicleModel(params, params.grid())
        stepper = RK4Stepper(model)
        phi, sigma = _state(model, params)
        dt = params.resolved_time_step()
        stepper.step(phi, sigma, dt)
        dphi, dsigma = np.zeros_like(phi), np.zeros_like(phi)
        stokes = model.stokes
        timings[count] = {
            "step": lambda s=stepper, f=phi, g=sigma, d=dt: s.step(f, g, d),
            "rate_evaluation": lambda m=model, f=phi, g=sigma, a=dphi, b=dsigma: m.rates(f, g, a, b),
            "geometry": lambda m=model, f=phi: m.geometry(f),
            "forces": lambda m=model, g=sigma: m.forces(g),
            "stokes_ffts": lambda st=stokes: [plan.execute() for plan in st._forward + st._backward],
        }

    def on_threads(count, function):
        def timed():
            set_threads(count)
            function()
        return timed

    result = {"size": points, "interleaved": True, "phase_seconds": {}, "phase_speedup": {}}
    for phase in timings[1]:
        medians = _interleaved({count: on_threads(count, timings[count][phase])
                                for count in (1, threads)}, repeats)
        result["phase_seconds"][phase] = {"1": medians[1], str(threads): medians[threads]}
        result["phase_speedup"][phase] = medians[1] / medians[threads]
    step = result["phase_seconds"]["step"]
    result["step_seconds_1_thread"] = step["1"]
    result[f"step_seconds_{threads}_threads"] = step[str(threads)]
    result["speedup"] = result["phase_speedup"]["step"]
    return result


def _numpy_rates(model, params, phi, sigma):
    """One rate evaluation with the NumPy reference twins (λ = 1)."""
    from vesiclecore.forces import membrane_force_reference
    from vesiclecore.geometry import (
        curvatures_reference,
        normal_field_reference,
        projected_divergence_reference,
        projected_gradient_reference,
    )
    from vesiclecore.operators import laplacian_reference

    h = model.grid.spacing
    grad, absgrad, normal, gate, delta = normal_field_reference(phi, h, params.interface_width)
    mean, gauss = curvatures_reference(normal, h)
    lb = projected_divergence_reference(projected_gradient_reference(mean, normal, h), normal, h)
    grad_sigma, force = membrane_force_reference(sigma, grad, normal, gate, delta, mean, gauss,
                                                 lb, h)
    kz, ky, kx = model.grid.wavenumbers
    k = [kx[None, None, :], ky[None, :, None], kz[:, None, None]]
    spec = [np.fft.rfftn(force[c]) for c in range(3)]
    k2 = k[0] ** 2 + k[1] ** 2 + k[2] ** 2
    k2[0, 0, 0] = 1.0
    kdot = (k[0] * spec[0] + k[1] * spec[1] + k[2] * spec[2]) / k2
    u = np.stack([np.fft.irfftn((spec[c] - k[c] * kdot) / k2, s=phi.shape, axes=(0, 1, 2))
                  for c in range(3)])
    y = model.grid.coordinates[None, :, None]
    v = u.copy()
    v[0] += params.shear_rate * y
    sdiv = projected_divergence_reference(u, normal, h) - params.shear_rate * normal[0] * normal[1]
    dphi = -(v * grad).sum(axis=0) + (phi * (1 - phi**2) + params.interface_width**2 * (
        laplacian_reference(phi, h) + mean * absgrad)) / params.phase_field_relaxation_time
    dsigma = (-(v * grad_sigma).sum(axis=0) + params.resolved_tension_stiffness * gate * sdiv
              + params.tension_diffusivity * laplacian_reference(sigma, h))
    return dphi, dsigma


def _measure_size(points, repeats, threads, numpy_reference, contrast=True):
    set_threads(threads)
    out = {}
    variants = [("uniform", 1.0)]
    if contrast:
        variants += [(f"contrast_{ratio:g}", ratio) for ratio in CONTRAST_RATIOS]
    for label, ratio in variants:
        # a GMRES step costs several uniform steps: fewer repeats on large grids
        variant_repeats = repeats if label == "uniform" or points <= 64 else max(1, repeats // 3)
        params = _parameters(points, ratio, threads)
        dt = params.resolved_time_step()
        tracemalloc.start()
        model = VesicleModel(params, params.grid())
        stepper = RK4Stepper(model)
        phi, sigma = _state(model, params)
        stepper.step(phi, sigma, dt)
        _current, peak_memory = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        ffts_before = model.stokes.fft_count
        iterations_before, evaluations_before = model.stokes.total_iterations, model.evaluations
        step = _timed(lambda s=stepper, f=phi, g=sigma, d=dt: s.step(f, g, d), variant_repeats)
        ffts_per_step = (model.stokes.fft_count - ffts_before) / (variant_repeats + 1)
        entry = {"step_seconds": step, "ffts_per_step": ffts_per_step,
                 "gmres_iterations_last_stage": model.stokes.last_iterations}
        if label != "uniform":
            entry["viscosity_ratio"] = ratio
            entry["gmres_iterations_per_rate_evaluation"] = (
                (model.stokes.total_iterations - iterations_before)
                / (model.evaluations - evaluations_before))
            entry["step_ratio_to_uniform"] = (step["median"]
                                              / out["uniform"]["step_seconds"]["median"])
            out.setdefault("viscosity_contrast", {})[f"{ratio:g}"] = entry
            if ratio == CONTRAST_RATIOS[0]:
                out["contrast"] = entry
            continue
        out[label] = entry
        # the default integrator: one RKC2 step covers dt_rkc2 with s stages
        radius = params.time_step_limits().stiff_spectral_radius
        rkc = RKC2Stepper(model, radius)
        rkc_dt = params.replace(time_integrator="rkc2").resolved_time_step()
        rkc_step = _timed(lambda s=rkc, f=phi, g=sigma, d=rkc_dt: s.step(f, g, d), repeats)
        out["rkc2"] = {"step_seconds": rkc_step, "time_step": rkc_dt,
                       "stages": rkc.stages_for(rkc_dt), "rk4_time_step": dt,
                       "seconds_per_unit_time": rkc_step["median"] / rkc_dt,
                       "rk4_seconds_per_unit_time": step["median"] / dt}
        if threads == 1:
            out["kernel_variants"] = _kernel_variants(rkc, phi, sigma, rkc_dt, repeats)
        out["breakdown_seconds"] = _phase_breakdown(model, phi, sigma, repeats)
        single_fft = _timed(lambda m=model: m.stokes._forward[0].execute(), repeats)["median"]
        inverse_fft = _timed(lambda m=model: m.stokes._backward[0].execute(), repeats)["median"]
        fft_floor = ffts_per_step / 2 * (single_fft + inverse_fft)
        bandwidth = _triad_bandwidth(phi.size, repeats)
        stream_floor = FUSED_STEP_FIELD_PASSES * 8 * phi.size / bandwidth
        out["floor_seconds"] = fft_floor + stream_floor
        out["floor_breakdown"] = {"ffts": fft_floor, "streaming": stream_floor,
                                  "triad_bandwidth_bytes_per_second": bandwidth}
        out["peak_memory_bytes"] = peak_memory
        if numpy_reference:
            reference = _timed(lambda m=model, p=params, f=phi, g=sigma: _numpy_rates(m, p, f, g),
                               max(1, repeats // 2))["median"]
            compiled = out["breakdown_seconds"]["rate_evaluation"]
            out["numpy_rate_evaluation_seconds"] = reference
            out["numpy_reference_speedup"] = reference / compiled
    step_median = out["uniform"]["step_seconds"]["median"]
    out["step_seconds"] = step_median
    out["points_per_second"] = points**3 / step_median
    out["floor_ratio"] = step_median / out["floor_seconds"]
    return out


def _compile_times():
    """Wall time of ``vesicle warmup`` in a subprocess with an empty, then a warm, Numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, VESICLE_CACHE_DIR=cache)
        times = []
        for _ in range(2):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "vesiclecore.cli", "warmup"], env=env,
                           check=True, capture_output=True)
            times.append(time.perf_counter() - start)
    return {"compile_seconds_cold": times[0], "compile_seconds_cached": times[1]}


def run_benchmark(sizes=None, repeats=5, threads=None, progress=True, compile_times=True):
    """Return the benchmark report (see module docstring) as a JSON-serialisable dict."""
    sizes = list(sizes or DEFAULT_SIZES)
    threads = threads or min(2, os.cpu_count() or 1)
    report = {"threads": threads, "sizes": {}, "numpy_reference_speedup": {}}
    for points in sizes:
        if progress:
            print(f"bench: N = {points}", file=sys.stderr, flush=True)
        entry = _measure_size(points, repeats, threads, numpy_reference=points <= 48)
        report["sizes"][str(points)] = entry
        if "numpy_reference_speedup" in entry:
            report["numpy_reference_speedup"][str(points)] = entry["numpy_reference_speedup"]
    largest = max(sizes)
    if threads > 1:
        if progress:
            print(f"bench: 1 against {threads} threads at N = {largest}", file=sys.stderr,
                  flush=True)
        report["thread_scaling"] = _thread_scaling(largest, repeats, threads)
    set_threads(threads)
    if len(sizes) >= 2:
        small, large = sorted(sizes)[-2], largest
        ratio = report["sizes"][str(large)]["step_seconds"] / report["sizes"][str(small)]["step_seconds"]
        report["cost_exponent"] = float(np.log(ratio) / np.log(large / small))
    if compile_times:
        report.update(_compile_times())
    report["threads_in_use"] = get_threads()
    return report


if __name__ == "__main__":
    print(json.dumps(run_benchmark(), indent=2))
