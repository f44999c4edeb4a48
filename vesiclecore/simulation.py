"""One simulation: initial state, time loop, diagnostics, health checks, checkpoints, run file.

The loop counts integer steps: samples are taken every ``output_interval`` (an integer number of
steps), snapshots every ``snapshot_interval``, so that a resumed run samples exactly the same times
as an uninterrupted one. With ``time_step_control: adaptive`` the steps vary
(:mod:`vesiclecore.step_control`) and each output time is landed on exactly: samples and
snapshots are taken at the same times as with a fixed step. Trouble (NaN/Inf, area or volume
drift, runaway local stretch, a Stokes solve that does not converge) stops the run with
``status = failed``, its reason, time and step, and the last good state in the run file.

Checkpoints go to ``<output>.checkpoint.nc`` (not the run file, which a workflow manager may delete
before rerunning a job): periodically and on SIGTERM/SIGINT. A run whose checkpoint exists and
matches its parameters resumes from it; the checkpoint is removed when the run file is written.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import signal
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vesiclecore import __version__
from vesiclecore._runtime import get_threads, set_threads
from vesiclecore.config import SimulationParameters
from vesiclecore.diagnostics import Sample, measure
from vesiclecore.grid import Grid
from vesiclecore.initial_state import initial_phase_field_of
from vesiclecore.integrator import RK4Stepper, RKC2Stepper
from vesiclecore.io import (
    RunFileError,
    load_state,
    mismatched_parameters,
    run_file_lock,
    utc_now,
    write_run_file,
)
from vesiclecore.model import VesicleModel
from vesiclecore.observers import (
    Checkpointer,
    EverySimulatedTime,
    EverySteps,
    FiniteFields,
    HealthCheck,
    OnSample,
    ProgressReporter,
    SettleTest,
    UnhealthyState,
    tension_instability_hint,
)
from vesiclecore.output_checks import (
    check_existing_output,
    check_output_path,
    describe_write_error,
    estimated_run_file_bytes,
    fallback_paths,
    remove_stale_temporaries,
    write_or_keep,
)
from vesiclecore.provenance import config_hash
from vesiclecore.step_control import AdaptiveTimeStep
from vesiclecore.stokes import StokesConvergenceError

__all__ = ["Simulation", "RunResult", "checkpoint_path", "RunInterrupted"]

log = logging.getLogger(__name__)

#: parameters that may differ between a checkpoint and the run continuing it: they change where
#: and how the work is done or when it stops, not the trajectory
_RESUME_IGNORED = {"threads", "checkpoint_interval", "checkpoint_wall_seconds", "end_time",
                   "settle_criterion"}
_PROGRESS_SECONDS = 10.0
#: the scalar diagnostics of a :class:`Sample`, stored as time series of the same names
SCALAR_SAMPLE_FIELDS = tuple(
    f.name for f in dataclasses.fields(Sample) if f.name not in ("time", "semi_axes")
)


class RunInterrupted(Exception):
    """SIGTERM/SIGINT arrived; a checkpoint was written."""


class _StepInterrupted(Exception):
    """A signal arrived inside a step; the stepper restored the step's start state."""


@dataclass(frozen=True)
class RunResult:
    status: str
    failure_reason: str | None
    steps_taken: int
    time: float
    wall_time_seconds: float
    output_path: Path | None


def checkpoint_path(output_path: str | Path) -> Path:
    """Return the checkpoint file that belongs to a run file."""
    output_path = Path(output_path)
    return output_path.with_name(output_path.name + ".checkpoint.nc")


class Simulation:
    """Set up and run one simulation of the phase-field vesicle model."""

    def __init__(self, parameters: SimulationParameters, output_path: str | Path | None = None):
        self.parameters = parameters
        self.output_path = Path(output_path) if output_path is not None else None
        set_threads(parameters.threads)
        seed = None
        if parameters.seed_run is not None:
            seed = self._load_seed(parameters)
            self.grid = Grid(int(seed[0].attrs["grid_points"]), float(seed[0].attrs["box_length"]))
        else:
            self.grid = parameters.grid()
        self.time_step = parameters.resolved_time_step(self.grid.spacing, self.grid.box_length)
        if parameters.seed_run is not None:  # the seed's grid: checked here, not in the parameters
            parameters.check_grid(self.grid.points, self.grid.box_length)
        self.steps_per_output = max(1, round(parameters.output_interval / self.time_step))
        self.steps_per_snapshot = max(
            self.steps_per_output,
            self.steps_per_output * round(parameters.snapshot_interval / parameters.output_interval),
        )
        self.total_steps = max(1, round(parameters.end_time / self.time_step))
        self.model = VesicleModel(parameters, self.grid)
        if parameters.time_integrator == "rkc2":
            radius = parameters.time_step_limits(self.grid.spacing,
                                                 self.grid.box_length).stiff_spectral_radius
            self.stepper = RKC2Stepper(self.model, radius)
        else:
            self.stepper = RK4Stepper(self.model)
        #: the adaptive step (``time_step_control: adaptive``), or None for the fixed one
        self.adaptive_step = (AdaptiveTimeStep(
            self.time_step, parameters.output_interval, parameters.end_time,
            parameters.snapshot_interval, parameters.time_step_tolerance, self.grid.spacing,
            parameters.shear_rate, self.grid.box_length, self.stepper.spectral_radius,
            parameters.extension_time_step_limit)
            if parameters.time_step_control == "adaptive" else None)
        if seed is not None:
            _dataset, phi, sigma, u = seed
            self.phi, self.sigma = phi.copy(), sigma.copy()
            self.model.velocity[...] = u
        else:
            self.phi = initial_phase_field_of(parameters, self.grid.coordinates)
            self.sigma = np.zeros(self.grid.shape)
        self.step_index = 0
        self.samples: list[Sample] = []
        self.unwrapped: list[float] = []
        self.snapshot_times: list[float] = []
        self.snapshots: list[np.ndarray] = []
        self.settled_at: float | None = None
        #: why the run stopped before ``end_time`` (an observer's reason), or None
        self.stop_reason: str | None = None
        #: wall seconds of the earlier segments of a resumed run
        self._earlier_wall_seconds = 0.0
        self._wall_start = _time.perf_counter()
        self._interrupt = False
        #: observers (vesiclecore.observers) run besides the built-in ones, on their schedules
        self.extra_observers: list = []
        self.stepper.interrupt_check = self._raise_if_interrupted
        self.model.stokes.interrupt_check = self._raise_if_interrupted

    # ------------------------------------------------------------------ set-up helpers
    @staticmethod
    def _load_seed(parameters):
        try:
            seed = load_state(parameters.seed_run)
        except RunFileError as error:
            raise ValueError(f"seed_run = {parameters.seed_run!r}: {error}") from None
        attrs = seed[0].attrs
        if attrs.get("status") != "completed":
            raise ValueError(
                f"seed_run = {parameters.seed_run!r}: its status is {attrs.get('status')!r}, "
                "a seed must be a completed run"
            )
        seed_width = float(attrs["interface_width"])
        if not math.isclose(seed_width, parameters.interface_width, rel_tol=1e-9):
            raise ValueError(
                f"seed_run = {parameters.seed_run!r}: its interface_width = {seed_width:g} differs "
                f"from interface_width = {parameters.interface_width:g}"
            )
        for name, value in (("grid_points", parameters.grid_points),
                            ("box_length", parameters.box_length)):
            if value is not None and not math.isclose(float(attrs[name]), float(value)):
                raise ValueError(
                    f"{name} = {value!r}: differs from the seed run's {name} = {attrs[name]}"
                )
        return seed

    @property
    def adaptive(self) -> bool:
        return self.adaptive_step is not None

    @property
    def time(self) -> float:
        if self.adaptive:
            return self.adaptive_step.time
        return self.step_index * self.time_step

    def _sample_due(self) -> bool:
        if self.adaptive:
            return self.adaptive_step.sample_due()
        step = self.step_index
        return step % self.steps_per_output == 0 or step == self.total_steps

    def _at_end(self) -> bool:
        if self.adaptive:
            return self.adaptive_step.at_end()
        return self.step_index >= self.total_steps

    def _snapshot_due(self) -> bool:
        if self.adaptive:
            return self.adaptive_step.snapshot_due()
        return self.step_index % self.steps_per_snapshot == 0

    def _resume_from_checkpoint(self) -> bool:
        """Continue from this run's checkpoint if there is a compatible one."""
        if self.output_path is None:
            return False
        path = checkpoint_path(self.output_path)
        if not path.exists():
            return False
        try:
            dataset, phi, sigma, u = load_state(path)
        except RunFileError as error:
            log.warning("ignoring unusable checkpoint: %s", error)
            return False
        stored = {k: v for k, v in dataset.attrs.items()}
        mine = self._attributes_of_parameters()
        mismatched = mismatched_parameters(stored, mine, _RESUME_IGNORED,
                                           SimulationParameters.defaults())
        if mismatched or int(stored.get("grid_points", -1)) != self.grid.points:
            log.warning("ignoring checkpoint %s: parameters differ (%s); this run replaces it with "
                        "its own checkpoints and removes it once the run file is written", path,
                        ", ".join(mismatched))
            return False
        steps_taken = int(stored["steps_taken"])
        reached = (float(stored["final_time"]) if self.adaptive
                   else steps_taken * self.time_step)
        if (reached > self.parameters.end_time + 1e-12 if self.adaptive
                else steps_taken > self.total_steps):
            raise ValueError(
                f"end_time = {self.parameters.end_time:g}: the checkpoint {path} is already at "
                f"t = {reached:.6g}; give a later end_time to continue it, or "
                "--no-resume to start afresh"
            )
        self.phi, self.sigma = phi.copy(), sigma.copy()
        self.model.velocity[...] = u
        self.step_index = steps_taken
        if self.adaptive:
            self.adaptive_step.resume(reached, stored)
        earlier = float(stored.get("wall_time_seconds", 0.0))
        self._earlier_wall_seconds = earlier if math.isfinite(earlier) else 0.0
        times = dataset["time"].values
        axes = dataset["semi_axes"].values
        # a series that the checkpoint's version did not record yet resumes as NaN
        series = {name: dataset[name].values if name in dataset else np.full(len(times), math.nan)
                  for name in SCALAR_SAMPLE_FIELDS}
        for index, t in enumerate(times):
            values = {name: float(series[name][index]) for name in SCALAR_SAMPLE_FIELDS}
            self.samples.append(Sample(time=float(t), semi_axes=tuple(axes[index]), **values))
        self.unwrapped = [float(v) for v in dataset["inclination_angle_unwrapped"].values]
        self.snapshot_times = [float(v) for v in dataset["snapshot_time"].values]
        self.snapshots = [s.astype(np.float32) for s in dataset["phi"].values]
        log.info("resuming from checkpoint %s at t = %.6g (step %d)", path, self.time,
                 self.step_index)
        return True

    def _warm_start_tension(self) -> None:
        """Relax σ from zero with φ held fixed for ``tension_warm_start`` (pseudo-time, τ_κ).

        The model's φ rate is switched off and the time stepper advances σ alone: the local
        penalty, the area constraint and the flow (shear included) build the tension that the
        initial shape needs, instead of the area the shape loses while σ grows from zero in the
        first steps of the run (docs/physics.md, "Area constraint"); a seeded run starts from
        its seed's σ and relaxes it the same way (under a flow the seed did not have). The run's
        clock and its samples start afterwards; φ is restored bit for bit.
        """
        steps = max(1, math.ceil(self.parameters.tension_warm_start / self.time_step - 1e-9))
        phi = self.phi.copy()
        self.model.phase_field_frozen = True
        try:
            for _ in range(steps):
                self.stepper.step(self.phi, self.sigma, self.time_step)
        finally:
            self.model.phase_field_frozen = False
        self.phi[...] = phi
        log.info("tension warm start: %d steps of dt = %.3g with φ fixed; σ in [%.4g, %.4g]",
                 steps, self.time_step, float(self.sigma.min()), float(self.sigma.max()))

    # ------------------------------------------------------------------ the loop
    def run(self, resume: bool = True, overwrite: bool = False) -> RunResult:
        """Run to ``end_time`` (or until settled / failed) and write the run file.

        With an output path the run holds that file's lock (:func:`vesiclecore.io.run_file_lock`):
        a second process started on the same output is refused with ``RunFileBusy``. Before the
        first step the output is checked, and refused with ``OutputRefused`` (a ValueError): it
        must name a file in a writable directory on a file system with room for the run file and
        one checkpoint beside it (a checkpoint is written on SIGTERM and every
        ``checkpoint_wall_seconds``, and stays until the run file is written), less what an
        existing checkpoint already takes (:func:`vesiclecore.output_checks.check_output_path`); an existing
        file there must be a run file of the same parameters (``end_time`` and the parameters a
        resume ignores aside) unless ``overwrite`` (:func:`vesiclecore.output_checks.check_existing_output`).
        Under the lock, temporaries of the output and its checkpoint left by killed writers are
        removed. When the final write fails, ``RunFileNotWritten`` names the file that kept the
        state instead (:meth:`_write_run_file`).
        """
        if self.output_path is None:
            return self._run(resume)
        checkpoint = checkpoint_path(self.output_path)
        adaptive = self.adaptive_step
        outputs = (adaptive.total_outputs if adaptive
                   else self.total_steps // self.steps_per_output)
        snapshots = (adaptive.total_outputs // adaptive.outputs_per_snapshot if adaptive
                     else self.total_steps // self.steps_per_snapshot)
        run_file_bytes = estimated_run_file_bytes(self.grid.points, snapshots + 2, outputs + 2)
        held = checkpoint.stat().st_size if checkpoint.is_file() else 0
        check_output_path(self.output_path, max(run_file_bytes, 2 * run_file_bytes - held))
        if overwrite:
            if self.output_path.exists():
                log.warning("overwrite: %s is replaced by this run's file", self.output_path)
        else:  # before the lock, so that a refused run leaves nothing behind, not even a lock file
            status = check_existing_output(self.output_path, self._attributes_of_parameters(),
                                           _RESUME_IGNORED | {"end_time"},
                                           SimulationParameters.defaults())
            if status is not None:
                log.info("%s holds a run of the same parameters (status %s): recomputing it",
                         self.output_path, status)
        with run_file_lock(self.output_path):
            removed = remove_stale_temporaries(self.output_path, checkpoint)
            if removed:
                log.info("removed %d stale temporary file(s) of %s left by killed writers",
                         removed, self.output_path)
            return self._run(resume)

    def _observers(self, first_step: int) -> tuple[list, list]:
        """The observers of this run segment (:mod:`vesiclecore.observers`): those of every
        sample (health, then the settle test) and those of every step (finite fields,
        checkpoints, progress). :attr:`extra_observers` are appended to the ones they fit."""
        p = self.parameters
        if p.checkpoint_interval is None:
            checkpoint_schedule = None
        elif self.adaptive:  # the steps vary: the interval is counted in simulated time
            checkpoint_schedule = EverySimulatedTime(p.checkpoint_interval, lambda: self.time)
        else:
            checkpoint_schedule = EverySteps(max(1, round(p.checkpoint_interval / self.time_step)))
        on_sample = [HealthCheck()] + ([SettleTest()] if p.stop_when_settled else [])
        on_step = [FiniteFields(), Checkpointer(checkpoint_schedule, p.checkpoint_wall_seconds),
                   ProgressReporter(_PROGRESS_SECONDS, first_step, self.time)]
        for observer in self.extra_observers:
            (on_sample if isinstance(observer.schedule, OnSample) else on_step).append(observer)
        return on_sample, on_step

    def _run(self, resume: bool) -> RunResult:
        p = self.parameters
        self._wall_start = _time.perf_counter()
        resumed = resume and self._resume_from_checkpoint()
        if not resumed and p.tension_warm_start > 0:  # a checkpoint holds its own σ
            self._warm_start_tension()
        sample_observers, step_observers = self._observers(first_step=self.step_index)
        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGTERM, signal.SIGINT)}
        for sig in previous:
            signal.signal(sig, self._on_signal)
        status, reason = "completed", None
        good = self._copy_state()
        log.info(
            "run: tau=%g C_kappa=%g lambda=%g eps=%g N=%d L=%.4g h=%.4g dt=%.3g steps=%d%s",
            p.reduced_volume, p.capillary_number, p.viscosity_ratio, p.interface_width,
            self.grid.points, self.grid.box_length, self.grid.spacing, self.time_step,
            self.total_steps,
            (f" (adaptive from this dt, tolerance {p.time_step_tolerance:g})" if self.adaptive
             else "") + (" (resumed)" if resumed else ""),
        )
        try:
            while True:
                step = self.step_index
                if self._interrupt and not self._at_end():
                    # before this step's sample: the saved velocity is then the warm start the
                    # uninterrupted run uses next, so a resumed run repeats it bit for bit
                    self.write_checkpoint(interrupted=True)
                    raise RunInterrupted(f"interrupted at t = {self.time:.6g} (step {step})")
                on_sample = self._sample_due()
                already_recorded = bool(self.samples) and math.isclose(
                    self.samples[-1].time, self.time, abs_tol=1e-12)
                if on_sample and not already_recorded:
                    if not self.stepper.rate_ready:  # an adaptive step ends with this rate
                        self.stepper.prepare(self.phi, self.sigma)
                    self._record_sample(step)
                    stop = [why for observer in sample_observers if (why := observer(self))]
                    good = self._copy_state()
                    if stop:  # the settle test, or an extra observer's own stop rule
                        if "settled" in stop:
                            self.settled_at = self.time
                        self.stop_reason = stop[0]
                        log.info("%s at t = %.6g: stopping", stop[0], self.time)
                        break
                if self._at_end():
                    break
                try:
                    if self.adaptive:
                        self.adaptive_step.advance(self.stepper, self.phi, self.sigma, self.model)
                    else:
                        self.stepper.step(self.phi, self.sigma, self.time_step)
                except _StepInterrupted:  # (φ, σ) are back at this step's start
                    self.write_checkpoint(interrupted=True)
                    raise RunInterrupted(f"interrupted at t = {self.time:.6g} (step {step}, "
                                         "within the step)") from None
                self.step_index += 1
                now = _time.perf_counter()
                for observer in step_observers:
                    if observer.schedule.due(self.step_index, now):
                        observer(self)
        except (UnhealthyState, StokesConvergenceError) as error:
            status, reason = "failed", str(error)
            if isinstance(error, StokesConvergenceError):
                reason = f"{error} at t = {self.time:.6g} (step {self.step_index})"
            reason += tension_instability_hint(
                [sample.max_local_stretch for sample in self.samples], p.tension_diffusion_time,
                p.tension_grid_damping)
            log.error("run failed: %s", reason)
            self._restore_state(good)
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        wall = self._wall_seconds()
        if status == "completed" and (not self.snapshot_times or
                                      not math.isclose(self.snapshot_times[-1], self.time)):
            self._record_snapshot()
        path = self._write_run_file(status, reason, wall) if self.output_path else None
        if self.output_path is not None:
            checkpoint_path(self.output_path).unlink(missing_ok=True)
        log.info("run %s after %d steps, t = %.6g, %.1f s wall", status, self.step_index,
                 self.time, wall)
        return RunResult(status, reason, self.step_index, self.time, wall, path)

    # ------------------------------------------------------------------ pieces of the loop
    def _on_signal(self, signum, _frame):
        log.warning("signal %d received: checkpointing before the next stage", signum)
        self._interrupt = True

    def _raise_if_interrupted(self) -> None:
        """The steppers' and the GMRES solve's ``interrupt_check``: a signal abandons the step."""
        if self._interrupt:
            raise _StepInterrupted

    def _wall_seconds(self) -> float:
        """Wall seconds of the whole run, the segments before a resume included."""
        return self._earlier_wall_seconds + (_time.perf_counter() - self._wall_start)

    def _copy_state(self):
        return (self.step_index, self.phi.copy(), self.sigma.copy(), self.model.velocity.copy(),
                len(self.samples), len(self.snapshots),
                self.adaptive_step.state() if self.adaptive else None)

    def _restore_state(self, good):
        step, phi, sigma, u, n_samples, n_snapshots, adaptive = good
        self.step_index = step
        if adaptive is not None:
            self.adaptive_step.restore(adaptive)
        self.phi[...], self.sigma[...] = phi, sigma
        self.model.velocity[...] = u
        del self.samples[n_samples:], self.unwrapped[n_samples:]
        del self.snapshots[n_snapshots:], self.snapshot_times[n_snapshots:]

    def _record_sample(self, step: int) -> None:
        """Measure the state (:func:`vesiclecore.diagnostics.measure`) and append the sample, the
        unwrapped angle and, on the snapshot schedule, a φ snapshot. A phase field that left
        [−1.5, 1.5] or cannot be measured fails the run (the health observers check the rest)."""
        if np.abs(self.phi).max() > 1.5:
            raise UnhealthyState(f"phase field left [-1.5, 1.5] (max |phi| = "
                                 f"{np.abs(self.phi).max():.3g}) at t = {self.time:.6g} "
                                 f"(step {step})")
        try:
            sample = measure(self.time, self.phi, self.sigma, self.model)
        except ValueError as error:
            raise UnhealthyState(f"{error} at t = {self.time:.6g} (step {step})") from None
        theta = sample.inclination_angle
        if self.unwrapped:
            previous = self.unwrapped[-1]
            # θ has period π: take the branch nearest to the previous unwrapped value
            theta = theta + math.pi * round((previous - theta) / math.pi)
        self.samples.append(sample)
        self.unwrapped.append(theta)
        if self._snapshot_due():
            self._record_snapshot()

    def _record_snapshot(self):
        self.snapshot_times.append(self.time)
        self.snapshots.append(self.phi.astype(np.float32))

    # ------------------------------------------------------------------ output
    def _attributes_of_parameters(self):
        values = self.parameters.to_dict()
        values["grid_points"] = self.grid.points
        values["box_length"] = self.grid.box_length
        values["time_step"] = self.time_step
        values["tension_stiffness"] = self.parameters.resolved_tension_stiffness
        return values

    def _write(self, path, status, reason, wall):
        series = {name: [getattr(s, name) for s in self.samples] for name in SCALAR_SAMPLE_FIELDS}
        series["inclination_angle_unwrapped"] = self.unwrapped
        attributes = {
            "status": status,
            "failure_reason": reason,
            "steps_taken": self.step_index,
            "final_time": self.time,
            "settled_time": self.settled_at,
            "grid_spacing": self.grid.spacing,
            "wall_time_seconds": wall,
            # the run file's name is the run's id (results/runs/<run_id>.nc in the workflow)
            "run_id": self.output_path.stem if self.output_path is not None else None,
            # the thread count is given on the command line and changes no result
            "config_hash": config_hash({key: value for key, value in self.parameters.to_dict().items()
                                        if key != "threads"}),
            "threads": get_threads(),
            "fftw_planning": self.model.stokes.planning,
            "stokes_method": "direct" if self.model._direct else "gmres-relaxation",
            "time_integrator_description": self._integrator_description(),
            # the adaptive step's state, which a resumed run continues from
            **(self.adaptive_step.checkpoint_attributes() if self.adaptive else {}),
            "created": utc_now(),
            "history": f"{utc_now()}: vesicle run (vesicle-sweeps {__version__})",
        }
        return write_run_file(
            path,
            parameters=self._attributes_of_parameters(),
            grid=self.grid,
            series=series,
            times=[s.time for s in self.samples],
            semi_axes=np.array([s.semi_axes for s in self.samples]).reshape(-1, 3),
            snapshot_times=self.snapshot_times,
            snapshots=self.snapshots,
            phi_final=self.phi,
            sigma_final=self.sigma,
            u_final=self.model.velocity,
            attributes=attributes,
        )

    def _integrator_description(self) -> str:
        if self.parameters.time_integrator == "rk4":
            scheme = "classical RK4"
        elif self.adaptive:
            scheme = self.adaptive_step.describe()
        else:
            scheme = f"RKC2 with {self.stepper.stages_for(self.time_step)} stages"
        return scheme + ", quasi-static Stokes flow per stage"

    def _write_run_file(self, status, reason, wall):
        """Write the run file; when that fails (a full disk, an I/O error, a permission), write the
        state to the first fallback that works (``<output>.unsaved-<pid>.nc``, the checkpoint, the
        system's temporary directory) and raise ``RunFileNotWritten`` naming the output, the
        cause and that file (:func:`vesiclecore.output_checks.write_or_keep`)."""
        return write_or_keep(
            lambda path: self._write(path, status, reason, wall), self.output_path,
            fallback_paths(self.output_path, checkpoint_path(self.output_path)),
            estimated_run_file_bytes(self.grid.points, len(self.snapshots), len(self.samples)))

    def write_checkpoint(self, interrupted: bool = False):
        """Write ``<output>.checkpoint.nc``. A periodic checkpoint that cannot be written (a full
        disk) is skipped with a warning: the previous one stays and the run goes on. The one
        written on a signal must keep the state: when the checkpoint cannot be written it goes to
        a fallback file, and ``RunFileNotWritten`` names it (:func:`vesiclecore.output_checks.write_or_keep`).
        """
        if self.output_path is None:
            return
        path = checkpoint_path(self.output_path)

        def write(target):
            return self._write(target, "running", None, self._wall_seconds())

        if interrupted:
            fallbacks = [p for p in fallback_paths(self.output_path, path) if p != path]
            write_or_keep(write, path, fallbacks,
                          estimated_run_file_bytes(self.grid.points, len(self.snapshots),
                                                   len(self.samples)))
        else:
            try:
                write(path)
            except (OSError, RuntimeError) as error:
                log.warning("checkpoint %s not written (%s): the previous one is kept and the run "
                            "goes on", path, describe_write_error(error, path))
                return
        log.info("checkpoint written at t = %.6g (step %d): %s", self.time, self.step_index, path)
