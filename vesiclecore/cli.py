"""The ``vesicle`` command line.

    vesicle run [--config FILE.yaml] [--<parameter> VALUE ...] --output PATH.nc
                [--no-resume] [--overwrite]
    vesicle warmup [--threads N]    compile (and cache) every kernel on a tiny grid
    vesicle bench [--json]          performance figures (see docs/performance.md)
    vesicle bench --time-to-solution [--case tank_treading|tumbling|both] [--json]
                  [--stokes-tolerance TOL] [--reference REPORT.json]
                                    wall time to a settled angle / two tumbling periods
    vesicle tension-budget RUN.nc [--json] [--inextensible]
                                    the terms of ∂σ/∂t on the membrane at the run's final state;
                                    with --inextensible, the flow of an inextensible membrane

Every parameter of :class:`vesiclecore.config.SimulationParameters` is an option
(``--reduced-volume 0.9``); options override the YAML file. Exit status: 0 completed, 1 the run
failed (the run file, or the fallback file the message names, holds the reason and the state),
2 bad input (refused before the first step), 3 interrupted (a checkpoint was written, or nothing
had been computed yet). Failures print one line ``vesicle: error: <reason>`` on stderr; the
contract is in docs/interfaces.md, "Exit codes and limits".
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import signal
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

from vesiclecore import __version__

__all__ = ["main", "build_parser", "dispatch", "configure_logging"]

EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 1, 2, 3
RUN_EXIT_STATUS = """exit status:
  0  completed (or stopped as settled)
  1  the run failed; the run file (or the fallback file named) holds the reason and the state
  2  bad input, refused before the first step (one line naming the parameter)
  3  interrupted by SIGTERM/SIGINT: rerun the same command to resume from the checkpoint
(docs/interfaces.md, "Exit codes and limits")"""


def _parameter_fields():
    from vesiclecore.config import SimulationParameters

    return dataclasses.fields(SimulationParameters)


def _parse_value(text: str):
    """Parse an option value with YAML rules (numbers, true/false, null, [lists]); exponent
    literals without a dot (``2e-3``), which YAML 1.1 leaves as strings, become numbers."""
    value = yaml.safe_load(text)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def build_parser(add_commands: Callable[..., None] | None = None) -> argparse.ArgumentParser:
    """Return the parser of the ``vesicle`` command; ``add_commands(subparsers)``, when given,
    adds further commands after the solver's own (the entry point, analysis.cli, adds the
    commands that need the analysis library this way)."""
    # allow_abbrev=False: an abbreviated option (--reduced-volum) is an error, never a guess
    parser = argparse.ArgumentParser(
        prog="vesicle", allow_abbrev=False,
        description="Phase-field simulations of 3D lipid vesicles (Biben, Kassner & Misbah, "
                    "Phys. Rev. E 71, 041921, 2005) and their analysis.")
    parser.add_argument("--version", action="version", version=f"vesicle-sweeps {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log at DEBUG level")
    commands = parser.add_subparsers(dest="command", required=True)

    run = commands.add_parser(
        "run", help="run one simulation and write its run file", allow_abbrev=False,
        epilog=RUN_EXIT_STATUS, formatter_class=argparse.RawDescriptionHelpFormatter)
    run.add_argument("--config", type=Path, help="YAML file of parameters")
    # type=str: an empty value stays "" (Path would make it ".") and is refused as such
    run.add_argument("--output", "-o", type=str, required=True, help="run file to write (.nc)")
    run.add_argument("--no-resume", action="store_true",
                     help="ignore an existing checkpoint of this run")
    run.add_argument("--overwrite", action="store_true",
                     help="replace an existing file at --output even if it is not a run file of "
                          "these parameters (one of these is recomputed over without it)")
    from vesiclecore.contract import GROUPS, option_help, spec_of

    groups = {name: run.add_argument_group(f"{name} parameters (override the YAML file)")
              for name in GROUPS}
    for f in _parameter_fields():
        flag = "--" + f.name.replace("_", "-")
        if f.type in (bool, "bool"):  # a switch pair: --conserve-volume / --no-conserve-volume
            groups[spec_of(f).group].add_argument(
                flag, dest=f.name, action=argparse.BooleanOptionalAction,
                default=argparse.SUPPRESS, help=option_help(f))
            continue
        groups[spec_of(f).group].add_argument(
            # SUPPRESS: an option given as null or "" reaches the validation as None (refused
            # where the parameter is not nullable), instead of falling back to the default
            flag, dest=f.name, type=_parse_value,
            default=argparse.SUPPRESS, metavar="VALUE", help=option_help(f),
        )

    warmup = commands.add_parser("warmup", help="compile and cache all kernels on a tiny grid",
                                 allow_abbrev=False)
    warmup.add_argument("--threads", type=int, default=None, metavar="N",
                        help="compile for runs of N threads only (the serial variants for N = 1, "
                             "the threaded ones for N > 1); default: both")

    bench = commands.add_parser("bench", help="measure the time step against the machine's floor",
                                allow_abbrev=False)
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument("--sizes", type=lambda s: [int(v) for v in s.split(",")],
                       default=None, help="grid sizes, e.g. 32,48,64,96,128")
    bench.add_argument("--repeats", type=int, default=5)
    bench.add_argument("--threads", type=int, default=None)
    bench.add_argument("--no-compile-times", action="store_true",
                       help="leave out the cold and cached compilation in a subprocess (the "
                       "cold one takes minutes)")
    bench.add_argument("--time-to-solution", action="store_true",
                       help="instead: wall time to a converged tank-treading angle and to two "
                            "tumbling periods, RK4 against RKC2 (docs/performance.md; ~1.5 h)")
    bench.add_argument("--case", choices=("tank_treading", "tumbling", "both"), default="both",
                       help="--time-to-solution: which case (default both): tank-treading "
                            "(λ = 1, ε = 0.1, settled θ) or tumbling (λ = 20, ε = 0.15, period)")
    bench.add_argument("--points", type=int, default=48,
                       help="grid size of --time-to-solution (ε/h as at 48: tank-treading box "
                            "4.8 R, ε = 0.1 at 48; tumbling box 6 R, ε = 0.15 at 48)")
    bench.add_argument("--settle-tolerance", type=float, default=5e-4,
                       help="--time-to-solution: RKC2's settle tolerance on θ (rad)")
    bench.add_argument("--accuracy", type=float, default=0.2,
                       help="--time-to-solution: the accuracy band around θ_ref (degrees)")
    bench.add_argument("--stokes-tolerance", type=float, default=None, metavar="TOL",
                       help="--time-to-solution, tumbling case: RKC2's relative GMRES tolerance "
                            "(default: the solver's; the RK4 reference keeps the default)")
    bench.add_argument("--time-step-control", choices=("fixed", "adaptive"), default=None,
                       help="--time-to-solution: RKC2's time_step_control (default: the "
                            "solver's, fixed); RK4 keeps its fixed step")
    bench.add_argument("--time-step-tolerance", type=float, default=None, metavar="TOL",
                       help="--time-to-solution: RKC2's time_step_tolerance (adaptive steps)")
    bench.add_argument("--rkc2-output-interval", type=float, default=None, metavar="DT",
                       help="--time-to-solution: RKC2's output_interval (τ_κ; an adaptive step "
                            "never passes an output time)")
    bench.add_argument("--reference", type=Path, default=None, metavar="REPORT.json",
                       help="--time-to-solution, tumbling case: take the RK4 reference from this "
                            "earlier report of the same case instead of running it (~1 h)")
    budget = commands.add_parser(
        "tension-budget", allow_abbrev=False,
        help="the terms of the tension equation on the φ = 0 surface at a run's final state: "
             "which one the membrane's residual stretch balances (docs/physics.md)")
    budget.add_argument("run_file", type=Path, metavar="RUN.nc", help="run file to read")
    budget.add_argument("--json", action="store_true", help="print one JSON object")
    budget.add_argument("--inextensible", action="store_true",
                        help="also solve for the tension that makes the membrane exactly "
                             "inextensible at that state and compare the flows "
                             "(vesiclecore.inextensible_tension; minutes at 48³)")
    if add_commands is not None:
        add_commands(commands)
    return parser


def _load_parameters(args):
    from vesiclecore.config import SimulationParameters

    values = {}
    if args.config is not None:
        try:
            text = args.config.read_text(encoding="utf-8")
        except OSError as error:
            raise ValueError(f"--config {args.config}: cannot read ({error.strerror})") from None
        except UnicodeDecodeError as error:
            raise ValueError(f"--config {args.config}: not a YAML text file (byte "
                             f"{error.object[error.start]:#04x} at offset {error.start} is not "
                             "UTF-8)") from None
        try:
            loaded = yaml.safe_load(text) or {}
        except yaml.YAMLError as error:
            raise ValueError(f"--config {args.config}: not valid YAML ({error})") from None
        if not isinstance(loaded, dict):
            raise ValueError(f"--config {args.config}: expected a mapping of parameter names")
        values.update(loaded)
    for f in _parameter_fields():
        if hasattr(args, f.name):  # given on the command line, possibly as null
            values[f.name] = getattr(args, f.name)
    return SimulationParameters.from_mapping(values)


class _StartUpInterrupted(BaseException):
    """SIGTERM/SIGINT before the time loop (BaseException: no library's ``except Exception``
    may swallow it)."""


def _run(args) -> int:
    # From here on a signal is answered with status 3: during the start-up (imports, kernel
    # compilation, FFT planning, the initial shape) by leaving at once, since nothing has been
    # computed; inside Simulation.run by its own handler, which checkpoints.
    starting = True

    def on_signal(signum, _frame):
        if starting:
            raise _StartUpInterrupted(signum)

    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, on_signal)
    try:
        logging.getLogger("vesiclecore.cli").info("setting up the run for %s", args.output)
        from vesiclecore.io import RunFileBusy
        from vesiclecore.output_checks import RunFileNotWritten, check_output_path
        from vesiclecore.simulation import RunInterrupted, Simulation

        check_output_path(args.output)  # the name and directory before the set-up; space in run()
        parameters = _load_parameters(args)
        simulation = Simulation(parameters, args.output)
    except ValueError as error:
        print(f"vesicle: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except _StartUpInterrupted:
        print("vesicle: error: interrupted during start-up, before the first step (nothing to "
              "resume); run the same command again", file=sys.stderr)
        return EXIT_INTERRUPTED
    starting = False
    try:
        result = simulation.run(resume=not args.no_resume, overwrite=args.overwrite)
    except (RunFileBusy, ValueError) as error:  # refused before the first step
        print(f"vesicle: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RunFileNotWritten as error:  # the message names the file that kept the state
        print(f"vesicle: error: {error}", file=sys.stderr)
        return EXIT_FAILED
    except RunInterrupted as error:
        print(f"vesicle: error: {error}; resume by running the same command", file=sys.stderr)
        return EXIT_INTERRUPTED
    if result.status != "completed":
        print(f"vesicle: error: run failed: {result.failure_reason}", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _warmup(threads: int | None = None) -> int:
    import time

    import numba

    from vesiclecore.config import SimulationParameters
    from vesiclecore.simulation import Simulation

    if threads is not None and threads < 1:
        print(f"vesicle: error: --threads = {threads}: must be an integer >= 1", file=sys.stderr)
        return EXIT_BAD_INPUT
    start = time.perf_counter()
    # the kernel variants a run of `threads` threads uses (_runtime.jit_parallel); by default
    # the serial ones and, where more than one thread is possible, the threaded ones too
    if threads is None:
        thread_counts = sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)})
    else:
        thread_counts = [min(2 if threads > 1 else 1, numba.config.NUMBA_NUM_THREADS)]
    cases = [(1.0, "helfrich", "rkc2"), (2.0, "variational", "rk4")]
    for threads in thread_counts:
        for ratio, bending, integrator in cases:
            parameters = SimulationParameters(
                reduced_volume=0.95, capillary_number=0.5, viscosity_ratio=ratio,
                interface_width=0.25, grid_points=24, width_to_spacing=1.0, end_time=0.002,
                output_interval=0.001, bending_force=bending, fftw_planning="estimate",
                time_integrator=integrator, conserve_volume=True, threads=threads,
            )
            Simulation(parameters).run()
    print(f"kernels compiled and cached in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return 0


def _bench(args) -> int:
    if args.time_to_solution:
        from vesiclecore.limits import MAX_GRID_POINTS
        from vesiclecore.time_to_solution import measure_time_to_solution, measure_tumbling_time_to_solution

        if not (8 <= args.points <= MAX_GRID_POINTS and args.points % 2 == 0):
            # ε is scaled with --points, so check it here, where it can be named
            print(f"vesicle: error: --points = {args.points}: grid_points must be an even number "
                  f"in [8, {MAX_GRID_POINTS}]", file=sys.stderr)
            return EXIT_BAD_INPUT
        cases = ("tank_treading", "tumbling") if args.case == "both" else (args.case,)
        stored_reference = None
        if args.reference is not None:
            if "tumbling" not in cases:
                print("vesicle: error: --reference: a stored reference is of the tumbling case; "
                      "use it with --case tumbling or both", file=sys.stderr)
                return EXIT_BAD_INPUT
            try:
                stored_reference = json.loads(args.reference.read_text())
            except (OSError, ValueError) as error:
                print(f"vesicle: error: --reference = {args.reference}: not a readable JSON "
                      f"report ({error})", file=sys.stderr)
                return EXIT_BAD_INPUT
        rkc2_options = {name: value for name, value in (
            ("time_step_control", args.time_step_control),
            ("time_step_tolerance", args.time_step_tolerance),
            ("output_interval", args.rkc2_output_interval)) if value is not None}
        measure = {
            "tank_treading": lambda: measure_time_to_solution(
                points=args.points, interface_width=0.1 * 48 / args.points,
                box_length=4.8, threads=args.threads or 1, progress=not args.json,
                settle_tolerance=args.settle_tolerance, accuracy_degrees=args.accuracy,
                rkc2_options=rkc2_options),
            "tumbling": lambda: measure_tumbling_time_to_solution(
                points=args.points, interface_width=0.15 * 48 / args.points,
                threads=args.threads or 1, progress=not args.json,
                stokes_tolerance=args.stokes_tolerance, stored_reference=stored_reference,
                rkc2_options=rkc2_options),
        }
        report = {"time_to_solution": {}}
        try:
            for case in cases:
                report[case] = measure[case]()
                report["time_to_solution"].update(report[case].pop("time_to_solution"))
        except ValueError as error:
            print(f"vesicle: error: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except RuntimeError as error:
            print(f"vesicle: error: {error}", file=sys.stderr)
            return EXIT_FAILED
        if args.json:
            print(json.dumps(report, indent=2))
        return 0
    from vesiclecore.benchmark import run_benchmark

    report = run_benchmark(sizes=args.sizes, repeats=args.repeats, threads=args.threads,
                           progress=not args.json, compile_times=not args.no_compile_times)
    if args.json:
        print(json.dumps(report, indent=2))
    return 0


def configure_logging(verbose: bool) -> None:
    """Log to stderr at INFO level (DEBUG with ``--verbose``)."""
    logging.basicConfig(
        level=logging.DEBUG if verbose else logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )


def dispatch(args: argparse.Namespace) -> int:
    """Run the solver command that ``args`` (parsed by :func:`build_parser`) names; return the
    exit status."""
    configure_logging(args.verbose)
    if args.command == "run":
        return _run(args)
    if args.command == "warmup":
        return _warmup(args.threads)
    if args.command == "bench":
        return _bench(args)
    if args.command == "tension-budget":
        return _tension_budget(args)
    return EXIT_BAD_INPUT


def _tension_budget(args) -> int:
    """Print the largest and the root-mean-square value on the membrane of every term of ∂σ/∂t at
    the run's final state, in units of T γ (the source of a stretch equal to the shear rate),
    or of T where C_κ = 0; with ``--inextensible`` also the comparison with the inextensible
    tension."""

    import numpy as np

    from vesiclecore.diagnostics import TENSION_BUDGET_STRETCHES, tension_budget
    from vesiclecore.inextensible_tension import INNER_TOLERANCE
    from vesiclecore.io import RunFileError, load_state, parameters_from_attributes
    from vesiclecore.model import VesicleModel

    try:
        dataset, phi, sigma, _u = load_state(args.run_file)
        parameters = parameters_from_attributes(dataset.attrs).replace(fftw_planning="estimate")
        if args.inextensible:  # its linear solve needs exact flows (vesiclecore.inextensible_tension)
            parameters = parameters.replace(stokes_tolerance=min(parameters.stokes_tolerance,
                                                                 INNER_TOLERANCE))
        if not phi.min() < 0.0 < phi.max():
            raise ValueError(f"its final state has no φ = 0 surface (φ in [{phi.min():.3g}, "
                             f"{phi.max():.3g}]): the vesicle is lost, there is no membrane")
    except (OSError, RunFileError, ValueError) as error:
        print(f"vesicle: error: {args.run_file}: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    model = VesicleModel(parameters, parameters.grid())
    terms = tension_budget(phi, sigma, model)
    rate = parameters.shear_rate if parameters.shear_rate > 0.0 else 1.0
    scale = parameters.resolved_tension_stiffness * rate
    report = {"run_file": str(args.run_file), "time": float(dataset["time"].values[-1]),
              "unit": "T*shear_rate" if parameters.shear_rate > 0.0 else "T",
              "vertices": int(terms["total"].size), "terms": {}}
    for name, values in terms.items():
        scaled = np.abs(values) / (rate if name in TENSION_BUDGET_STRETCHES else scale)
        report["terms"][name] = {"max": float(scaled.max()),
                                 "rms": float(np.sqrt(np.mean(scaled**2)))}
    if args.inextensible:
        report["inextensible"] = _inextensible_comparison(dataset, phi, sigma, model)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"{args.run_file} at t = {report['time']:g}: ∂σ/∂t on the φ = 0 surface "
          f"({report['vertices']} vertices), in units of {report['unit']}; the stretches ∇_s·v "
          f"(with the stencil of Appendix C; with the flow's exact, spectral gradient) in units of "
          f"{'the shear rate' if parameters.shear_rate > 0.0 else '1/τ_κ'}")
    for name, values in report["terms"].items():
        print(f"  {name:<20} max {values['max']:.4f}  rms {values['rms']:.4f}")
    if args.inextensible:
        comparison = report["inextensible"]
        print(f"inextensible tension (relative residual {comparison['relative_residual']:.2g}, "
              f"{comparison['stokes_solves']} Stokes solves):")
        for name in ("dynamic", "inextensible"):
            entry = comparison[name]
            print(f"  {name:<13} stretch on φ = 0 max {entry['stretch_max']:.4f} rms "
                  f"{entry['stretch_rms']:.4f}; σ mean {entry['sigma_mean']:.3f} std "
                  f"{entry['sigma_std']:.3f}; dθ/dt {entry['rotation_rate']:+.5f} rad/τ_κ")
        if comparison["angle_shift_estimate_degrees"] is not None:
            print(f"  θ approached at k = {comparison['approach_rate']:.3g}/τ_κ: an inextensible "
                  f"membrane would shift θ by ≈ {comparison['angle_shift_estimate_degrees']:+.2f}°")
        else:
            print("  no approach of θ to fit (no shear, or too short a run): no angle shift")
    return 0


def _inextensible_comparison(dataset, phi, sigma, model) -> dict:
    """vesiclecore.inextensible_tension's comparison at the final state, with the linear-response
    estimate of the angle shift, (dθ/dt with σ* − with σ)/k, k from the run's approach."""
    import math

    from vesiclecore.inextensible_tension import approach_rate, compare_with_inextensible

    comparison = compare_with_inextensible(phi, sigma, model)
    rate = (approach_rate(dataset["time"].values, dataset["inclination_angle_unwrapped"].values)
            if model.parameters.shear_rate > 0.0 else math.nan)  # no angle to shift at rest
    difference = (comparison["inextensible"]["rotation_rate"]
                  - comparison["dynamic"]["rotation_rate"])
    fitted = math.isfinite(rate)
    comparison["approach_rate"] = rate if fitted else None  # null in the JSON when not fitted
    comparison["angle_shift_estimate_degrees"] = (math.degrees(difference / rate)
                                                  if fitted else None)
    return comparison


def main(argv=None) -> int:
    return dispatch(build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
