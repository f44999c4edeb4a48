"""The ``vesicle`` entry point: the solver's commands and the per-run views of the analysis.

    vesicle run | warmup | bench | tension-budget ...   the solver (vesiclecore.cli, unchanged)
    vesicle show RUN.nc [-o FIGURE.png]      the figure of one run (analysis.run_view)
    vesicle export RUN.nc OUT_DIR            the run as ParaView files (analysis.export)
    vesicle animate RUN.nc -o MOVIE.gif      the membrane in time beside θ(t) (analysis.animation)

The solver's package never imports the analysis library, so the commands that need it live here,
one layer up: this parser is the solver's parser (:func:`vesiclecore.cli.build_parser`) with
``show``, ``export`` and ``animate`` added, and every solver command is handed to
:func:`vesiclecore.cli.dispatch` as it was parsed. ``python -m vesiclecore.cli`` still runs the
solver's commands alone. ``show``, ``export`` and ``animate`` exit with 0 on success and 2, after one line
``vesicle: error: <file>: <what is wrong>`` on stderr, for a run file that is missing, unreadable
or not a run file, or an output that cannot be written.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from vesiclecore import cli as solver_cli

__all__ = ["main", "build_parser"]

EXIT_BAD_INPUT = solver_cli.EXIT_BAD_INPUT

_log = logging.getLogger("analysis.cli")


def _add_commands(commands) -> None:
    show = commands.add_parser(
        "show", allow_abbrev=False,
        help="draw one run: θ(t) with its settled window and the theories, E_b(t), area and "
             "volume drift, semi-axes and the membrane at a few snapshots")
    show.add_argument("run_file", type=Path, metavar="RUN.nc", help="run file to draw")
    show.add_argument("--output", "-o", type=Path, default=None, metavar="FIGURE.png",
                      help="figure to write (.png, .svg or .pdf; default <run name>.png in the "
                           "current directory)")
    show.add_argument("--dpi", type=int, default=100, help="resolution of a PNG (default 100)")

    export = commands.add_parser(
        "export", allow_abbrev=False,
        help="write the run for ParaView: the φ = 0 surface of every snapshot (.vtp, listed in "
             "surface.pvd) and the final fields φ, σ, u on the grid (.vti)")
    export.add_argument("run_file", type=Path, metavar="RUN.nc", help="run file to export")
    export.add_argument("out_dir", type=Path, metavar="OUT_DIR",
                        help="directory to write into (created if needed)")

    animate = commands.add_parser(
        "animate", allow_abbrev=False,
        help="write an animation of one run: the φ = 0 surface at every snapshot beside θ(t)")
    animate.add_argument("run_file", type=Path, metavar="RUN.nc", help="run file to animate")
    animate.add_argument("--output", "-o", type=Path, default=None, metavar="MOVIE.gif",
                         help="animation to write (.gif, or .mp4 when ffmpeg is installed; "
                              "default <run name>.gif in the current directory)")
    animate.add_argument("--fps", type=float, default=6.0,
                         help="frames (snapshots) per second (default 6)")
    animate.add_argument("--dpi", type=int, default=80, help="resolution (default 80)")


def build_parser() -> argparse.ArgumentParser:
    """Return the parser of every ``vesicle`` command."""
    parser = solver_cli.build_parser(add_commands=_add_commands)
    parser.description = "Run vesicle simulations and look at their run files."
    return parser


def _refuse(message: str) -> int:
    print(f"vesicle: error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _show(args) -> int:
    from analysis.run_view import draw_run_file, save_run_view
    from analysis.runfile import RunFileError

    output = args.output or Path(args.run_file.stem + ".png")
    if output.suffix.lower() not in {".png", ".svg", ".pdf"}:
        return _refuse(f"--output = {output}: the format comes from the suffix: give .png, .svg "
                       "or .pdf")
    if args.dpi <= 0:
        return _refuse(f"--dpi = {args.dpi}: must be a positive number of dots per inch")
    try:
        figure = draw_run_file(args.run_file)
    except RunFileError as error:
        return _refuse(" ".join(str(error).split()))
    try:
        save_run_view(figure, output, dpi=args.dpi)
    except OSError as error:
        return _refuse(f"--output = {output}: cannot be written ({error.strerror or error})")
    _log.info("wrote %s", output)
    return 0


def _export(args) -> int:
    from analysis.export import export_run_file
    from analysis.runfile import RunFileError

    if args.out_dir.exists() and not args.out_dir.is_dir():
        return _refuse(f"OUT_DIR = {args.out_dir}: exists and is not a directory")
    try:
        exported = export_run_file(args.run_file, args.out_dir)
    except RunFileError as error:
        return _refuse(" ".join(str(error).split()))
    except OSError as error:
        return _refuse(f"OUT_DIR = {args.out_dir}: cannot be written ({error.strerror or error})")
    _log.info("wrote %d surfaces listed in %s, %s and %s", len(exported.surfaces),
              exported.collection, exported.final_surface, exported.fields)
    return 0


def _animate(args) -> int:
    from analysis.animation import AnimationError, animate_run_file
    from analysis.runfile import RunFileError

    output = args.output or Path(args.run_file.stem + ".gif")
    try:
        animate_run_file(args.run_file, output, fps=args.fps, dpi=args.dpi)
    except (AnimationError, RunFileError) as error:
        return _refuse(" ".join(str(error).split()))
    except OSError as error:
        return _refuse(f"--output = {output}: cannot be written ({error.strerror or error})")
    _log.info("wrote %s", output)
    return 0


_COMMANDS = {"show": _show, "export": _export, "animate": _animate}


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    command = _COMMANDS.get(args.command)
    if command is None:
        return solver_cli.dispatch(args)
    solver_cli.configure_logging(args.verbose)
    return command(args)


if __name__ == "__main__":
    sys.exit(main())
