"""Simulation parameters: one frozen dataclass, validated at construction.

Units (docs/physics.md): lengths in R (radius of the sphere of equal volume), viscosities in η_out,
energies in κ, times in τ_κ = η_out R³/κ. Every error names the parameter, its value and what is
allowed. The library never reads YAML itself: :meth:`SimulationParameters.from_mapping` takes a
plain mapping (from a YAML file, a workflow's ``params:`` or a notebook) and rejects unknown keys.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from vesiclecore import limits
from vesiclecore.contract import check_field, contract_main, parameter
from vesiclecore.grid import Grid, fft_friendly_size
from vesiclecore.limits import MAX_GRID_POINTS
from vesiclecore.parameter_rules import check_parameter_combinations
from vesiclecore.shapes import (
    DEFAULT_DIMPLE_DEPTH,
    INITIAL_SHAPES,
    initial_extents,
)
from vesiclecore.stability import (  # noqa: F401  (TimeStepLimits, rkc2_stages_for: re-exported)
    LAPLACIAN_MAX_EIGENVALUE_FACTOR,
    RKC_EXTENSION_STEP_RATIO,
    RKC_MAX_ADVECTION_NUMBER,
    TIME_STEP_SAFETY,
    TimeStepLimits,
    advection_speeds,
    rkc2_stages_for,
    rkc2_time_step,
    time_step_limits,
)

__all__ = ["SimulationParameters", "TimeStepLimits", "time_step_limits", "interface_half_width"]

STOKES_SOLVERS = ("auto", "direct", "relaxation")
BENDING_FORCES = ("helfrich", "variational")
TENSION_SOURCES = ("flow", "interface")
TENSION_SOURCE_WEIGHTS = ("gate", "profile")
TENSION_SOURCE_EXTENSIONS = ("none", "normal")
#: How the σ source differentiates the flow for its stretch ∇_s·v (:mod:`vesiclecore.spectral_stretch`).
TENSION_STRETCH_GRADIENTS = ("stencil", "spectral")
#: Which surface's area and volume the global constraints hold (:meth:`VesicleModel.follow_level_set`).
CONSTRAINT_SURFACES = ("diffuse", "level_set")
#: How a relaxation run (C_κ = 0) decides that E_b has settled (:class:`vesiclecore.observers.SettleTest`).
SETTLE_CRITERIA = ("approach", "window")
FFTW_PLANNING = ("measure", "estimate", "patient")
TIME_INTEGRATORS = ("rk4", "rkc2")
#: How the time step is chosen over a run (:mod:`vesiclecore.step_control`).
TIME_STEP_CONTROLS = ("fixed", "adaptive")
#: T (κ/R²) of relaxation runs and the floor of the T derived from C_T under shear
DEFAULT_TENSION_STIFFNESS = 500.0
#: smallest accepted ε/h: below it the tanh profile is not resolved and the curvature is wrong
MIN_WIDTH_TO_SPACING = 0.8
def interface_half_width(interface_width: float) -> float:
    """Return the half-thickness 3.5 √2 ε of the interface zone (|φ| < 0.998, δ_shape > 2e-3 of
    its maximum): a box must hold the shape plus this zone on both sides, or the periodic images
    of the membrane interact."""
    return 3.5 * math.sqrt(2.0) * interface_width


@dataclass(frozen=True)
class SimulationParameters:
    """All inputs of one simulation (names as in docs/interfaces.md).

    Sweep axes: ``reduced_volume`` τ ∈ (0, 1], ``capillary_number`` C_κ ≥ 0 (shear rate γ = C_κ),
    ``viscosity_ratio`` λ = η_in/η_out > 0, ``interface_width`` ε > 0 (R). ``suratman_number`` is
    the paper's inertia of its velocity relaxation; it is recorded in the run file only, since the
    flow is solved in the quasi-static limit Su → 0 (docs/physics.md).
    """

    # ---- shape
    reduced_volume: float = parameter(
        0.9, "1", "shape", "target reduced volume τ of the initial shape", exclusive_minimum=0,
        maximum=1, hint="1 is a sphere; no closed surface has a larger reduced volume")
    initial_shape: str = parameter(
        "prolate", "", "shape", "initial shape with V = 4π/3 and the target τ (docs/physics.md, "
        "\"Initial shapes\")", choices=INITIAL_SHAPES)
    initial_axis_ratios: tuple[float, float] | None = parameter(
        None, "1", "shape", "b/a and c/a of an `ellipsoid` initial shape")
    initial_dimple_depth: float = parameter(
        DEFAULT_DIMPLE_DEPTH, "1", "shape", "1 − centre/rim thickness of a `discocyte`",
        exclusive_minimum=0, exclusive_maximum=1)
    initial_inclination: float = parameter(
        0.0, "rad", "shape", "rotation of the initial shape about z, from +x towards +y")
    seed_run: str | None = parameter(
        None, "", "shape", "start from this run file's final state (its grid too)")
    # ---- membrane
    tension_stiffness: float | None = parameter(
        None, "κ/R²", "membrane", "T, the penalty rate of local area change; null: "
        "max(500, C_κ/C_T)", exclusive_minimum=0)
    tension_capillary_number: float = parameter(
        1e-3, "1", "membrane", "C_T = η_out γ R/T, used when tension_stiffness is null",
        exclusive_minimum=0)
    tension_diffusion_time: float = parameter(
        400.0, "τ_κ", "membrane", "R²/D_σ; about 1 is needed for C_κ ≳ 2 (docs/physics.md, "
        "\"Tension regularisation at high C_κ\")", exclusive_minimum=0)
    tension_grid_damping: float = parameter(
        0.0, "1/τ_κ", "membrane", "rate at which σ's grid-scale modes are damped by "
        "−D(−∇²)^m σ, D = rate/Λ^m with Λ = 16/(3h²) the largest eigenvalue of the discrete "
        "Laplacian and m = tension_grid_damping_order (2: the hyperdiffusion ∇⁴); smooth "
        "tension is left alone (D q^(2m) ≪ rate for qh ≪ 1); 0: none, the paper "
        "(docs/physics.md, \"Tension regularisation at high C_κ\")", minimum=0)
    tension_grid_damping_order: int = parameter(
        2, "1", "membrane", "m of the grid damping −rate·(−∇²/Λ)^m σ: 2 is the hyperdiffusion "
        "∇⁴ (the default); 3 (∇⁶) and 4 (∇⁸) damp the 2h modes at the same rate and σ's "
        "profile across the membrane (a scale ≈ ε) less, which otherwise sets the membrane's "
        "residual stretch (docs/physics.md, \"Tension regularisation at high C_κ\")",
        minimum=2, maximum=4)
    tension_normal_relaxation_time: float | None = parameter(
        None, "τ_κ", "membrane", "τ_n of the normal relaxation ∇·(f D_n n̂ n̂·∇σ), D_n = ε²/τ_n, "
        "which makes σ uniform along the normals across the shell in ≈ τ_n; measured to stretch "
        "the membrane more, not less, since each level set's source then rebuilds its own "
        "tension; null: off, the paper (docs/physics.md, \"What sets the membrane's stretch\")",
        exclusive_minimum=0)
    tension_extension_strain: float | None = parameter(
        None, "1", "membrane", "γ τ_e of the extension of the membrane's σ off φ = 0: σ at every "
        "point of the gate relaxes towards σ at its foot point on φ = 0 along n̂, "
        "+ f (σ(x₀) − σ)/τ_e with τ_e = strain/γ, so that the shell carries the membrane's "
        "tension instead of growing its own; needs capillary_number > 0; null: off, the paper "
        "(docs/physics.md, \"Extending the membrane's tension off φ = 0\")",
        exclusive_minimum=0)
    tension_source: str = parameter(
        "flow", "", "membrane", "what stretches the membrane in the σ equation: the flow "
        "(∇_s·v, Eq. 12) or the interface's motion (the flow plus the phase-field relaxation; "
        "docs/physics.md, \"Tension source\")", choices=TENSION_SOURCES)
    tension_source_weight: str = parameter(
        "gate", "", "membrane", "where the σ source acts: on every level set inside the gate, "
        "T f ∇_s·v (Eq. 12), or with the force's profile, T f (1 − φ²) ∇_s·v (docs/physics.md, "
        "\"Tension source weight\")", choices=TENSION_SOURCE_WEIGHTS)
    tension_source_extension: str = parameter(
        "none", "", "membrane", "whose stretch drives σ: none, every level set's own (Eq. 12); "
        "normal, the membrane's, read at each level set's foot point on φ = 0 along n̂ "
        "(docs/physics.md, \"Tension regularisation at high C_κ\")",
        choices=TENSION_SOURCE_EXTENSIONS)
    tension_stretch_gradient: str = parameter(
        "stencil", "", "membrane", "the gradient of the flow in the source's stretch ∇_s·v: "
        "stencil, the isotropic stencil of Appendix C; spectral, the exact gradient of the flow's "
        "Fourier series, which also sees its grid-scale part (nine more transforms per rate "
        "evaluation; docs/physics.md, \"The stretch that the stencil does not see\")",
        choices=TENSION_STRETCH_GRADIENTS)
    area_relaxation_time: float | None = parameter(
        None, "τ_κ", "membrane", "τ_A of the global area constraint in the σ source, T f (A_d − "
        "A_d⁰)/(A_d⁰ τ_A), which returns the diffuse area to that of the initial shape at the "
        "target τ; null: off, the paper's σ (docs/physics.md, \"Area constraint\")",
        exclusive_minimum=0)
    tension_warm_start: float = parameter(
        0.0, "τ_κ", "membrane", "pseudo-time over which σ is relaxed with φ held fixed before "
        "t = 0, so that the run starts with the tension of its initial state (a seed run's σ is "
        "relaxed the same way; a resumed run keeps its checkpoint's); 0: off, σ starts at zero "
        "as in the paper, or at the seed's (docs/physics.md, \"Area constraint\")", minimum=0)
    spontaneous_curvature: float = parameter(0.0, "1/R", "membrane", "spontaneous curvature c0")
    phase_field_relaxation_time: float = parameter(
        0.2, "τ_κ", "membrane", "τ_φ = 1/ε_φ of the phase-field relaxation (Eq. C11)",
        exclusive_minimum=0)
    conserve_volume: bool = parameter(
        False, "", "membrane", "add the volume Lagrange multiplier to the φ equation")
    constraint_surface: str = parameter(
        "diffuse", "", "membrane", "what the area constraint (and with conserve_volume the "
        "volume multiplier) holds: the diffuse integrals ½∫|∇φ| and ∫(1 − φ)/2 at their "
        "initial values, or the area and volume of the φ = 0 surface that the run measures, "
        "through diffuse targets that follow the measured offset between the two at every "
        "step; level_set needs area_relaxation_time (docs/physics.md, \"Area constraint\")",
        choices=CONSTRAINT_SURFACES)
    bending_force: str = parameter(
        "helfrich", "", "membrane", "Helfrich form (Eq. 8) or variational form (Eq. A13)",
        choices=BENDING_FORCES)
    # ---- flow
    capillary_number: float = parameter(
        0.0, "1", "flow", "C_κ = η_out γ R³/κ; the shear rate γ in code units", minimum=0)
    viscosity_ratio: float = parameter(
        1.0, "1", "flow", "λ = η_in/η_out", exclusive_minimum=0)
    viscosity_width_ratio: float = parameter(
        1.0, "1", "flow", "width of the viscosity transition over the membrane's: η = η_ref + "
        "η' tanh(artanh(φ)/w); 1 is the paper's η linear in φ (docs/physics.md, \"Viscosity "
        "profile\")", exclusive_minimum=0, maximum=1)
    suratman_number: float = parameter(
        0.01, "1", "flow", "Su = ε_v κ/(η_out² R), the paper's inertia; recorded only (the flow "
        "is solved at Su → 0)", exclusive_minimum=0)
    stokes_solver: str = parameter(
        "auto", "", "flow", "direct (λ = 1 only), relaxation (GMRES) or auto",
        choices=STOKES_SOLVERS)
    stokes_tolerance: float = parameter(
        1e-5, "1", "flow", "relative residual ‖b − A u‖/‖u₁‖ of the GMRES (viscosity-contrast) "
        "solve (docs/physics.md, \"Flow: quasi-static Stokes\")",
        exclusive_minimum=0, exclusive_maximum=1e-2)
    # ---- discretisation
    interface_width: float = parameter(
        0.1, "R", "discretisation", "interface width ε", exclusive_minimum=0, maximum=0.5,
        hint="wider interfaces do not describe a membrane")
    grid_points: int | None = parameter(
        None, "1", "discretisation", "N per side; null: from box_length and width_to_spacing, "
        "rounded up to an FFT-friendly size", minimum=8, maximum=MAX_GRID_POINTS, even=True)
    width_to_spacing: float = parameter(
        1.2, "1", "discretisation", "ε/h when the grid is derived", minimum=MIN_WIDTH_TO_SPACING,
        maximum=10)
    box_length: float | None = parameter(
        None, "R", "discretisation", "box side L; null: fitted to the initial shape",
        exclusive_minimum=0)
    fftw_planning: str = parameter(
        "measure", "", "discretisation", "FFTW planner effort (wisdom is cached)",
        choices=FFTW_PLANNING)
    # ---- integrator
    time_integrator: str = parameter(
        "rkc2", "", "integrator", "RKC2 (stages from the stiffness) or the paper's RK4 "
        "(docs/physics.md, \"Time integration\")", choices=TIME_INTEGRATORS)
    time_step: float | None = parameter(
        None, "τ_κ", "integrator", "dt; null: chosen from the stability limits",
        exclusive_minimum=0)
    rkc_max_time_step: float = parameter(
        0.02, "τ_κ", "integrator", "accuracy bound of RKC2's automatic dt (docs/physics.md, "
        "\"Time integration\")", exclusive_minimum=0)
    check_time_step: bool = parameter(
        True, "", "integrator", "refuse a time_step beyond the integrator's stable range")
    time_step_control: str = parameter(
        "fixed", "", "integrator", "fixed: one dt for the whole run (time_step, or the automatic "
        "one); adaptive: RKC2's dt chosen after every step from its local error estimate "
        "(time_step_tolerance) and the advection speeds the run measures, the first step being "
        "time_step or the automatic one; a step never passes the next output time "
        "(docs/physics.md, \"Adaptive time step\")", choices=TIME_STEP_CONTROLS)
    time_step_tolerance: float = parameter(
        1e-4, "1", "integrator", "local error allowed per adaptive step: the largest RKC2 "
        "error estimate over the grid, absolute for φ and relative to max(1, max |σ|) for σ",
        exclusive_minimum=0, maximum=0.1)
    # ---- run control
    end_time: float = parameter(1.0, "τ_κ", "run control", "simulated time",
                                exclusive_minimum=0)
    output_interval: float = parameter(
        0.01, "τ_κ", "run control", "time between time-series samples", exclusive_minimum=0)
    snapshot_interval: float = parameter(
        0.25, "τ_κ", "run control", "time between φ snapshots", exclusive_minimum=0)
    stop_when_settled: bool = parameter(
        False, "", "run control", "stop once θ (shear) or E_b (relaxation) has settled")
    settle_tolerance: float = parameter(
        1e-3, "1", "run control", "variation allowed over settle_window (rad of θ), or the relative "
        "distance of E_b from its limit (relaxation, settle_criterion)", exclusive_minimum=0)
    settle_window: float = parameter(
        2.0, "τ_κ", "run control", "window of the settle test", exclusive_minimum=0)
    settle_criterion: str = parameter(
        "approach", "", "run control", "relaxation runs: approach (the distance of E_b from the "
        "limit of its geometric approach over the last two windows) or window (E_b's variation "
        "over the last window); docs/physics.md, \"Settled relaxations\"",
        choices=SETTLE_CRITERIA)
    max_area_drift: float = parameter(
        0.05, "1", "run control", "relative drift of the φ = 0 area that fails the run",
        exclusive_minimum=0)
    max_volume_drift: float = parameter(
        0.05, "1", "run control", "relative drift of the φ = 0 volume that fails the run",
        exclusive_minimum=0)
    max_local_stretch_limit: float = parameter(
        1e3, "1/τ_κ", "run control", "max local stretch |∇_s·v| that fails the run",
        exclusive_minimum=0)
    checkpoint_interval: float | None = parameter(
        None, "τ_κ", "run control", "simulated time between checkpoints "
        "(`<output>.checkpoint.nc`); null: none but the wall-time ones", exclusive_minimum=0)
    checkpoint_wall_seconds: float = parameter(
        600.0, "s", "run control", "wall seconds between checkpoints", exclusive_minimum=0)
    threads: int = parameter(1, "1", "run control", "Numba and FFTW threads (in a sweep: "
                             "simulate.threads)", minimum=1, in_sweep_config=False)
    max_memory_gb: float = parameter(
        16.0, "GB", "run control", "refuse a run whose estimated peak memory exceeds this "
        "(docs/interfaces.md, \"Exit codes and limits\")", exclusive_minimum=0)

    # ------------------------------------------------------------------ validation
    def __post_init__(self):
        """Check every field against its declaration (:mod:`vesiclecore.contract`), then the
        rules that join several fields (:mod:`vesiclecore.parameter_rules`) and the grid the
        parameters derive."""
        for field in dataclasses.fields(self):
            check_field(field, getattr(self, field.name))
        check_parameter_combinations(self)
        if self.seed_run is None:
            self._check_grid()

    def _check_grid(self):
        """Check that the grid resolves the interface, the box holds the initial shape and the
        run fits its limits (:meth:`check_cost`)."""
        self._check_grid_size()
        h = self.grid_spacing
        ratio = self.interface_width / h
        if ratio < MIN_WIDTH_TO_SPACING - 1e-12:
            raise ValueError(
                f"interface_width = {self.interface_width!r}: under-resolved by grid spacing "
                f"h = {h:.4g} (eps/h = {ratio:.3g}, must be >= {MIN_WIDTH_TO_SPACING}); "
                "refine grid_points or widen the interface"
            )
        needed = self.minimum_box_length()
        if self.resolved_box_length < needed - 1e-12:
            raise ValueError(
                f"box_length = {self.resolved_box_length:.4g}: too small for the initial "
                f"{self.initial_shape} (longest axis {2 * self.initial_semi_axes().max():.4g} R "
                f"plus the interface zone); must be >= {needed:.4g}"
            )
        if self.time_step is not None and self.check_time_step:
            self.check_time_step_against(self.time_step_limits(), self.grid_spacing,
                                         self.resolved_box_length)
        self.check_cost(self.resolved_grid_points, self.resolved_box_length)

    def _check_grid_size(self):
        """Refuse a derived grid beyond MAX_GRID_POINTS before anything is allocated."""
        n = self.resolved_grid_points
        if n > MAX_GRID_POINTS:
            raise ValueError(
                f"grid_points = {n} (derived from interface_width = {self.interface_width:g}, "
                f"width_to_spacing = {self.width_to_spacing:g} and box_length = "
                f"{self.resolved_box_length:.4g}): must be <= {MAX_GRID_POINTS} per side; widen "
                "the interface, lower width_to_spacing or give a smaller box_length"
            )

    def estimated_memory_bytes(self, grid_points: int | None = None) -> float:
        """Peak memory of the run (bytes) on an N³ grid (default: the resolved one)
        (:func:`vesiclecore.limits.estimated_memory_bytes`)."""
        n = self.resolved_grid_points if grid_points is None else int(grid_points)
        return limits.estimated_memory_bytes(n, self.snapshot_count, self.uses_direct_stokes,
                                             self.option_field_count)

    @property
    def option_field_count(self) -> int:
        """Scalar fields the model's options add (vesiclecore.model): ψ and ∇ψ of a sharpened
        viscosity profile (λ ≠ 1 only), the two Laplacians of the grid damping of σ, the flux and
        its divergence of the normal relaxation of σ, the stretch at the foot points of the source's
        extension, σ at the foot points of the tension's extension, the velocity, strain and their
        half spectra of the exact stretch (vesiclecore.spectral_stretch)."""
        sharpened = not self.uses_direct_stokes and self.viscosity_width_ratio != 1.0
        return (4 * sharpened + 2 * (self.tension_grid_damping > 0.0)
                + 4 * (self.tension_normal_relaxation_time is not None)
                + (self.tension_source_extension == "normal")
                + (self.tension_extension_strain is not None)
                + 12 * (self.tension_stretch_gradient == "spectral"))

    @property
    def snapshot_count(self) -> int:
        """Number of φ snapshots a run to ``end_time`` stores (the first, every interval, the last)."""
        return int(math.floor(self.end_time / self.snapshot_interval + 1e-9)) + 2

    def check_grid(self, grid_points: int, box_length: float) -> None:
        """Check a run on a grid the parameters do not fix themselves (the grid of a ``seed_run``):
        a given time step against the integrator's stable range, then the cost limits
        (:meth:`check_cost`)."""
        spacing = box_length / grid_points
        if self.time_step is not None and self.check_time_step:
            self.check_time_step_against(self.time_step_limits(spacing, box_length), spacing,
                                         box_length)
        self.check_cost(grid_points, box_length)

    def check_cost(self, grid_points: int, box_length: float) -> None:
        """Refuse a run beyond the limits of one run — memory (``max_memory_gb``), time steps,
        samples, RKC2 stages per step — before anything is computed
        (:func:`vesiclecore.limits.check_cost`)."""
        limits.check_cost(self, grid_points, box_length)

    def check_time_step_against(self, limit: TimeStepLimits, spacing: float, box_length: float):
        """Refuse a time step outside the stable range of the chosen integrator."""
        if self.time_integrator == "rkc2":
            _membrane, edge_speed = advection_speeds(self.shear_rate, box_length,
                                                     self.membrane_extent)
            bound = RKC_MAX_ADVECTION_NUMBER * spacing / edge_speed
            if self.time_step > bound:
                raise ValueError(
                    f"time_step = {self.time_step!r}: beyond the advection limit of RKC2 on this "
                    f"grid (must be <= {bound:.3g} = {RKC_MAX_ADVECTION_NUMBER} h/|v| at the box "
                    "edge); leave time_step unset to choose it automatically"
                )
            if self.time_step > self.extension_time_step_limit:
                raise ValueError(
                    f"time_step = {self.time_step!r}: beyond the stable range of RKC2 with "
                    f"tension_extension_strain = {self.tension_extension_strain!r} (must be <= "
                    f"{self.extension_time_step_limit:.3g} = {RKC_EXTENSION_STEP_RATIO:g} τ_e, "
                    f"τ_e = {1.0 / self.tension_extension_rate:.3g}); leave time_step unset or "
                    "raise tension_extension_strain"
                )
        else:
            if self.time_step > limit.tightest:
                raise ValueError(
                    f"time_step = {self.time_step!r}: beyond the stable range of RK4 on this grid "
                    f"(must be <= {limit.tightest:.3g}, limited by {limit.limiting_process}); "
                    "leave time_step unset to choose it automatically"
                )

    # ------------------------------------------------------------------ derived quantities
    def initial_semi_axes(self):
        """Half-extents (x, y, z) of the initial shape with V = 4π/3 before its rotation: the
        semi-axes of an ellipsoid, (R, max |y|, R) of a discocyte (:mod:`vesiclecore.shapes`)."""
        return initial_extents(self.initial_shape, self.reduced_volume, self.initial_axis_ratios,
                               self.initial_dimple_depth)

    @property
    def membrane_extent(self) -> float:
        """Largest half-extent of the initial shape (R): where the membrane meets the fastest
        imposed flow (:func:`vesiclecore.stability.rkc2_time_step`)."""
        return float(self.initial_semi_axes().max())

    def minimum_box_length(self) -> float:
        """Smallest box that holds the initial shape and its interface zone on both sides."""
        return 2.0 * float(self.initial_semi_axes().max()) + 2.0 * interface_half_width(
            self.interface_width
        )

    @property
    def resolved_box_length(self) -> float:
        """Box side L in R: given, or N h with N the FFT-friendly size that holds the shape."""
        if self.box_length is not None:
            return float(self.box_length)
        h = self.interface_width / self.width_to_spacing
        if self.grid_points is not None:
            return self.grid_points * h
        target = max(4.0, self.minimum_box_length() + 0.5)
        return fft_friendly_size(math.ceil(target / h)) * h

    @property
    def resolved_grid_points(self) -> int:
        if self.grid_points is not None:
            return int(self.grid_points)
        h = self.interface_width / self.width_to_spacing
        return fft_friendly_size(math.ceil(self.resolved_box_length / h - 1e-9))

    @property
    def grid_spacing(self) -> float:
        return self.resolved_box_length / self.resolved_grid_points

    def grid(self) -> Grid:
        return Grid(self.resolved_grid_points, self.resolved_box_length)

    def time_step_limits(self, spacing: float | None = None, box_length: float | None = None):
        return time_step_limits(
            spacing if spacing is not None else self.grid_spacing,
            self.resolved_tension_stiffness,
            self.viscosity_ratio,
            self.interface_width,
            self.phase_field_relaxation_time,
            box_length if box_length is not None else self.resolved_box_length,
            self.capillary_number,
            self.tension_grid_damping + self.tension_normal_relaxation_rate(
                spacing if spacing is not None else self.grid_spacing)
            + 2.0 * self.tension_extension_rate,
        )

    def resolved_time_step(self, spacing: float | None = None, box_length: float | None = None):
        """dt in τ_κ: given, or a safety fraction of the tightest stability estimate; rounded
        down so that an integer number of steps fits into ``output_interval``."""
        if self.time_step is not None:
            return float(self.time_step)
        limits = self.time_step_limits(spacing, box_length)
        if self.time_integrator == "rkc2":
            # stiffness is absorbed by the stage count; dt follows advection and accuracy
            dt = rkc2_time_step(spacing if spacing is not None else self.grid_spacing,
                                self.shear_rate, box_length or self.resolved_box_length,
                                self.membrane_extent, self.rkc_largest_time_step)
        else:
            dt = TIME_STEP_SAFETY * limits.tightest
        steps = math.ceil(self.output_interval / dt)
        return self.output_interval / steps

    @property
    def resolved_tension_stiffness(self) -> float:
        """T in κ/R²: given, or from C_T = η_out γ R/T (``tension_capillary_number``), never below
        the relaxation default 500 (docs/physics.md: T = 500 is what C_T = 1e-3 gives at C_κ = 0.5)."""
        if self.tension_stiffness is not None:
            return float(self.tension_stiffness)
        return max(DEFAULT_TENSION_STIFFNESS, self.capillary_number / self.tension_capillary_number)

    @property
    def shear_rate(self) -> float:
        """γ in 1/τ_κ (C_κ = η_out γ R³/κ with R = η_out = κ = 1)."""
        return float(self.capillary_number)

    @property
    def tension_diffusivity(self) -> float:
        """D_σ = R²/τ_σ in R²/τ_κ (Eq. C13 regularisation)."""
        return 1.0 / self.tension_diffusion_time

    @property
    def tension_normal_diffusivity(self) -> float:
        """D_n = ε²/τ_n (R²/τ_κ) of ``tension_normal_relaxation_time``; 0 when it is off."""
        if self.tension_normal_relaxation_time is None:
            return 0.0
        return self.interface_width**2 / self.tension_normal_relaxation_time

    @property
    def extension_time_step_limit(self) -> float:
        """RKC_EXTENSION_STEP_RATIO τ_e (τ_κ): the largest stable RKC2 dt with the tension's
        extension, whose decay rates are complex; inf when it is off."""
        if self.tension_extension_strain is None:
            return math.inf
        return RKC_EXTENSION_STEP_RATIO / self.tension_extension_rate

    @property
    def rkc_largest_time_step(self) -> float:
        """The largest automatic dt (τ_κ) of fixed-step RKC2: ``rkc_max_time_step``, and
        :attr:`extension_time_step_limit`."""
        return min(self.rkc_max_time_step, self.extension_time_step_limit)

    @property
    def tension_extension_rate(self) -> float:
        """1/τ_e = γ/``tension_extension_strain`` (1/τ_κ) of the extension of σ off φ = 0; 0 when
        it is off. The extension's decay rates lie in a disc of radius 1/τ_e about −1/τ_e (the
        foot-point interpolation has weights in [0, 1] that sum to one), so 2/τ_e bounds them."""
        if self.tension_extension_strain is None:
            return 0.0
        return self.shear_rate / self.tension_extension_strain

    def tension_normal_relaxation_rate(self, spacing: float) -> float:
        """Bound of the largest decay rate (1/τ_κ) of the normal relaxation on a grid of spacing
        h: D_n Λ with Λ = 16/(3h²), the Laplacian's largest eigenvalue (the operator is the
        Laplacian's normal part, weighted by f ≤ 1)."""
        return self.tension_normal_diffusivity * LAPLACIAN_MAX_EIGENVALUE_FACTOR / spacing**2

    def tension_hyperdiffusivity(self, spacing: float) -> float:
        """D = rate/Λ^m (R^(2m)/τ_κ) of ``tension_grid_damping`` of order m
        (``tension_grid_damping_order``) on a grid of spacing h, with Λ = 16/(3h²) the largest
        eigenvalue of the 19-point Laplacian: the damping −D(−∇²)^m σ decays the grid's
        largest-eigenvalue mode at the rate itself."""
        order = self.tension_grid_damping_order
        return (self.tension_grid_damping / LAPLACIAN_MAX_EIGENVALUE_FACTOR**order
                * spacing**(2 * order))

    @property
    def uses_direct_stokes(self) -> bool:
        return self.stokes_solver == "direct" or (
            self.stokes_solver == "auto" and self.viscosity_ratio == 1.0
        )

    # ------------------------------------------------------------------ conversion
    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """Every parameter's default value, as :meth:`to_dict` writes it."""
        return {f.name: list(f.default) if isinstance(f.default, tuple) else f.default
                for f in dataclasses.fields(cls)}

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any]) -> SimulationParameters:
        """Build parameters from a mapping; unknown keys are errors (with a suggestion)."""
        if not isinstance(mapping, Mapping):
            raise ValueError(f"parameters: expected a mapping of names to values, got {mapping!r}")
        names = cls.field_names()
        values = {}
        for key, value in mapping.items():
            if key not in names:
                close = difflib.get_close_matches(str(key), names, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise ValueError(f"{key}: unknown parameter{hint} (known: {', '.join(names)})")
            values[key] = _coerce(key, value)
        return cls(**values)

    def to_dict(self) -> dict[str, Any]:
        """Return the parameters as plain values (None for unset ones)."""
        out = {}
        for name in self.field_names():
            value = getattr(self, name)
            out[name] = list(value) if isinstance(value, tuple) else value
        return out

    def replace(self, **changes) -> SimulationParameters:
        return dataclasses.replace(self, **changes)


_FLOAT_FIELDS = {
    f.name
    for f in dataclasses.fields(SimulationParameters)
    if f.type in ("float", "float | None")
}


def _coerce(key, value):
    """Accept ints for floats (YAML writes 1 for 1.0), exponent literals such as ``1e-5`` that
    YAML 1.1 reads as strings, and lists for the axis-ratio pair."""
    if key in _FLOAT_FIELDS and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if key in _FLOAT_FIELDS and isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value  # refused with a clear message by the validation
    if key == "initial_axis_ratios" and isinstance(value, list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        return tuple(float(v) for v in value)  # anything else is refused by the validation
    if key == "grid_points" and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


if __name__ == "__main__":  # python -m vesiclecore.config schema|table
    sys.exit(contract_main(SimulationParameters, sys.argv[1:]))
