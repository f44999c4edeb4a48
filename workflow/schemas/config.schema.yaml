$schema: "https://json-schema.org/draft/2020-12/schema"
title: vesicle-sweeps workflow configuration
description: >
  Named parameter sweeps of the phase-field vesicle solver. Validated by workflow/rules/common.smk
  before any job is planned; unknown keys are errors (additionalProperties: false) so that a typo
  never silently falls back to a default. Parameter names and meanings: docs/interfaces.md.
type: object
additionalProperties: false
required: [sweeps]

properties:
  sweeps:
    description: >
      Named sweeps. Each is a grid over any of the four sweep axes plus fixed parameters. The same
      parameter point requested by two sweeps is simulated once.
    type: object
    minProperties: 1
    propertyNames:
      pattern: "^[A-Za-z][A-Za-z0-9_]*$"
    additionalProperties:
      $ref: "#/$defs/sweep"

  parameters:
    description: >
      Fixed solver parameters shared by every sweep (a sweep's own `parameters` and its grid
      override them). Only the four sweep axes have defaults here (the solver's), because every
      run needs a point in the sweep; any other parameter left out takes the solver's own
      default, which the solver records in the run file.
    default: {}
    allOf:
      - $ref: "#/$defs/parameters"
    # Only the defaults live here; types, bounds and descriptions are in $defs/parameters.
    properties:
      reduced_volume: {default: 0.9}
      capillary_number: {default: 0.0}
      viscosity_ratio: {default: 1.0}
      interface_width: {default: 0.1}

  reports:
    description: >
      Where the reports asked for by name are written: a path without suffix, the report being
      <path>.md and its figures the directory <path>. A second config of the same study with
      other numerics (e.g. config/threshold_order4.yaml) writes its own report this way.
    type: object
    additionalProperties: false
    default: {}
    properties:
      threshold:
        description: The threshold report (rule threshold_report).
        type: string
        pattern: "^[^ ]+$"
        default: docs/threshold
      phase_diagram:
        description: The regime-map report (rule phase_diagram_report).
        type: string
        pattern: "^[^ ]+$"
        default: docs/phase_diagram
      tension:
        description: The tension report (rule tension_report).
        type: string
        pattern: "^[^ ]+$"
        default: docs/tension_extension

  simulate:
    description: How each simulation job runs.
    type: object
    additionalProperties: false
    default: {}
    properties:
      threads:
        description: >
          Threads per simulation (Numba and FFTW). On a small machine several 1-thread runs in
          parallel use the cores better than one multi-threaded run (docs/performance.md).
        type: integer
        minimum: 1
        default: 1
      command:
        description: >
          Solver command line prefix; null runs the `vesicle` entry point installed next to the
          Python interpreter that runs Snakemake (or the one on PATH).
        type: [string, "null"]
        default: null
      timeout_minutes:
        description: >
          Stop a simulation after this many minutes and record it as failed (the sweep goes on).
          null: no limit. On a cluster set it below the partition's time limit, because a job the
          scheduler kills leaves no record and its point is then missing from the sweep.
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      max_mem_mb:
        description: >
          Largest mem_mb (MB) one simulation may request. A run whose mem_mb (the solver's
          estimate of its peak memory times resource_model.memory_safety_factor, or its sweep's
          resources.mem_mb) is larger stops the workflow when it is planned, with the run, its
          grid and its memory named. Snakemake's `--resources mem_mb=...`, when given, is such a
          limit too (both apply). null: no limit of the workflow's own; the solver still refuses a
          run above its parameter max_memory_gb. On a cluster, set it to the memory of the
          largest node a job can get.
        type: [integer, "null"]
        minimum: 1
        default: null

  numba_cache_dir:
    description: >
      Directory of Numba's compiled-kernel cache shared by all jobs (NUMBA_CACHE_DIR). null keeps
      the solver's default ($VESICLE_CACHE_DIR/numba, i.e. ~/.cache/vesicle-sweeps/numba, shared
      by every working directory). An environment variable NUMBA_CACHE_DIR set by the user takes
      precedence. The kernels go to a subdirectory keyed on a digest of the solver's sources.
    type: [string, "null"]
    default: null

  resource_model:
    description: >
      Constants of the per-simulation resource estimate (mem_mb, runtime in minutes) that the
      scheduler sees. The memory is the solver's own estimate of the run's peak memory on the
      solver's grid (vesiclecore.config.SimulationParameters.estimated_memory_bytes); the runtime
      constants are measured with the solver on the project's 2-core machine. A sweep's
      `resources` overrides the estimate.
    type: object
    additionalProperties: false
    default: {}
    properties:
      memory_safety_factor:
        description: >
          Factor on the solver's estimate of the peak memory (measured peak RSS plus buffers):
          a scheduler kills a job that exceeds its mem_mb, so the request keeps a margin.
        type: number
        minimum: 1
        default: 1.2
      startup_seconds:
        description: Imports, cache loading, FFT planning and output, per run.
        type: number
        minimum: 0
        default: 10
      seconds_per_point_per_time:
        description: >
          Wall time per grid point and unit of simulated time (τ_κ) on one thread, with the
          direct Stokes solver, at grid spacing h = 1/6 R (scaled like 1/h for other grids).
        type: number
        exclusiveMinimum: 0
        default: 1.0e-3
      iterative_stokes_factor:
        description: >
          Cost of a time step with the iterative Stokes solver (viscosity_ratio ≠ 1) relative to
          the direct one.
        type: number
        minimum: 1
        default: 7
      runtime_safety_factor:
        description: Factor on the estimated runtime (scheduler limits must not kill good runs).
        type: number
        minimum: 1
        default: 3.0

$defs:
  sweep:
    type: object
    additionalProperties: false
    properties:
      description:
        description: What the sweep is for (free text, shown nowhere else).
        type: string
      grid:
        description: >
          Axes to sweep: each a number, a list of numbers, or a range {start, stop, num[, spacing]}
          (both ends included). The grid is the Cartesian product of the axes given.
        type: object
        additionalProperties: false
        properties:
          reduced_volume:
            description: Reduced volume τ in (0, 1].
            oneOf:
              - &reduced_volume {type: number, exclusiveMinimum: 0, maximum: 1}
              - {type: array, minItems: 1, items: *reduced_volume}
              - allOf:
                  - $ref: "#/$defs/range"
                  - properties: {start: *reduced_volume, stop: *reduced_volume}
          capillary_number:
            description: Capillary number C_κ ≥ 0 (0 = no flow, equilibrium shapes).
            oneOf:
              - &capillary_number {type: number, minimum: 0}
              - {type: array, minItems: 1, items: *capillary_number}
              - allOf:
                  - $ref: "#/$defs/range"
                  - properties: {start: *capillary_number, stop: *capillary_number}
          viscosity_ratio:
            description: Viscosity ratio λ = η_in/η_out > 0.
            oneOf:
              - &viscosity_ratio {type: number, exclusiveMinimum: 0}
              - {type: array, minItems: 1, items: *viscosity_ratio}
              - allOf:
                  - $ref: "#/$defs/range"
                  - properties: {start: *viscosity_ratio, stop: *viscosity_ratio}
          interface_width:
            description: >
              Interface width ε in R > 0. The grid spacing follows it (h = ε / width_to_spacing)
              unless grid_points is set.
            oneOf:
              - &interface_width {type: number, exclusiveMinimum: 0, maximum: 0.5}
              - {type: array, minItems: 1, items: *interface_width}
              - allOf:
                  - $ref: "#/$defs/range"
                  - properties: {start: *interface_width, stop: *interface_width}
      parameters:
        description: Fixed parameters of this sweep; override the top-level `parameters`.
        $ref: "#/$defs/parameters"
      seed_from:
        description: >
          Name of a sweep whose runs provide the initial state (seed_run) of this sweep's runs:
          the seed of a run is the run of that sweep with the same `seed_match` values. The seed
          run is an ordinary dependency in the DAG.
        type: [string, "null"]
      seed_match:
        description: Parameters a seed run must share with the run it seeds.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [reduced_volume, capillary_number, viscosity_ratio, interface_width,
                 initial_shape, spontaneous_curvature, tension_stiffness]
      in_sweep_dataset:
        description: >
          Whether this sweep's runs are entries of results/sweep.nc (one per run along `run`;
          its figures put the runs on the grid of the four axes, so two sweeps that put different
          runs at the same point cannot both be in it).
        type: boolean
        default: true
      resources:
        description: Scheduler resources per simulation, overriding the estimate.
        type: object
        additionalProperties: false
        properties:
          mem_mb: {description: Memory in MB., type: integer, minimum: 1}
          runtime: {description: Wall time in minutes., type: integer, minimum: 1}

  range:
    description: Evenly spaced values from start to stop, both included.
    type: object
    additionalProperties: false
    required: [start, stop, num]
    properties:
      start: {type: number}
      stop: {type: number}
      num: {description: Number of values., type: integer, minimum: 1, maximum: 1000}
      spacing:
        description: linear (numpy.linspace, the default) or log (numpy.geomspace).
        enum: [linear, log]

  parameters:
    description: Solver parameters (docs/interfaces.md), same names as in the run files; generated by `python
      -m vesiclecore.config schema`.
    type: object
    additionalProperties: false
    properties:
      reduced_volume:
        description: target reduced volume τ of the initial shape
        type: number
        exclusiveMinimum: 0
        maximum: 1
      initial_shape:
        description: initial shape with V = 4π/3 and the target τ (docs/physics.md, "Initial shapes")
        enum:
        - prolate
        - oblate
        - sphere
        - ellipsoid
        - discocyte
        - stomatocyte
      initial_axis_ratios:
        description: b/a and c/a of an `ellipsoid` initial shape
        type:
        - array
        - 'null'
        minItems: 2
        maxItems: 2
        items:
          type: number
          exclusiveMinimum: 0
      initial_dimple_depth:
        description: 1 − centre/rim thickness of a `discocyte`
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
      initial_inclination:
        description: rotation of the initial shape about z, from +x towards +y [rad]
        type: number
      seed_run:
        description: start from this run file's final state (its grid too)
        type:
        - string
        - 'null'
      tension_stiffness:
        description: 'T, the penalty rate of local area change; null: max(500, C_κ/C_T) [κ/R²]'
        type:
        - number
        - 'null'
        exclusiveMinimum: 0
      tension_capillary_number:
        description: C_T = η_out γ R/T, used when tension_stiffness is null
        type: number
        exclusiveMinimum: 0
      tension_diffusion_time:
        description: R²/D_σ; about 1 is needed for C_κ ≳ 2 (docs/physics.md, "Tension regularisation at
          high C_κ") [τ_κ]
        type: number
        exclusiveMinimum: 0
      tension_grid_damping:
        description: 'rate at which σ''s grid-scale modes are damped by −D(−∇²)^m σ, D = rate/Λ^m with Λ
          = 16/(3h²) the largest eigenvalue of the discrete Laplacian and m = tension_grid_damping_order
          (2: the hyperdiffusion ∇⁴); smooth tension is left alone (D q^(2m) ≪ rate for qh ≪ 1); 0: none,
          the paper (docs/physics.md, "Tension regularisation at high C_κ") [1/τ_κ]'
        type: number
        minimum: 0
      tension_grid_damping_order:
        description: 'm of the grid damping −rate·(−∇²/Λ)^m σ: 2 is the hyperdiffusion ∇⁴ (the default);
          3 (∇⁶) and 4 (∇⁸) damp the 2h modes at the same rate and σ''s profile across the membrane (a scale
          ≈ ε) less, which otherwise sets the membrane''s residual stretch (docs/physics.md, "Tension regularisation
          at high C_κ")'
        type: integer
        minimum: 2
        maximum: 4
      tension_normal_relaxation_time:
        description: 'τ_n of the normal relaxation ∇·(f D_n n̂ n̂·∇σ), D_n = ε²/τ_n, which makes σ uniform
          along the normals across the shell in ≈ τ_n; measured to stretch the membrane more, not less,
          since each level set''s source then rebuilds its own tension; null: off, the paper (docs/physics.md,
          "What sets the membrane''s stretch") [τ_κ]'
        type:
        - number
        - 'null'
        exclusiveMinimum: 0
      tension_extension_strain:
        description: 'γ τ_e of the extension of the membrane''s σ off φ = 0: σ at every point of the gate
          relaxes towards σ at its foot point on φ = 0 along n̂, + f (σ(x₀) − σ)/τ_e with τ_e = strain/γ,
          so that the shell carries the membrane''s tension instead of growing its own; needs capillary_number
          > 0; null: off, the paper (docs/physics.md, "Extending the membrane''s tension off φ = 0")'
        type:
        - number
        - 'null'
        exclusiveMinimum: 0
      tension_source:
        description: 'what stretches the membrane in the σ equation: the flow (∇_s·v, Eq. 12) or the interface''s
          motion (the flow plus the phase-field relaxation; docs/physics.md, "Tension source")'
        enum:
        - flow
        - interface
      tension_source_weight:
        description: 'where the σ source acts: on every level set inside the gate, T f ∇_s·v (Eq. 12), or
          with the force''s profile, T f (1 − φ²) ∇_s·v (docs/physics.md, "Tension source weight")'
        enum:
        - gate
        - profile
      tension_source_extension:
        description: 'whose stretch drives σ: none, every level set''s own (Eq. 12); normal, the membrane''s,
          read at each level set''s foot point on φ = 0 along n̂ (docs/physics.md, "Tension regularisation
          at high C_κ")'
        enum:
        - none
        - normal
      tension_stretch_gradient:
        description: 'the gradient of the flow in the source''s stretch ∇_s·v: stencil, the isotropic stencil
          of Appendix C; spectral, the exact gradient of the flow''s Fourier series, which also sees its
          grid-scale part (nine more transforms per rate evaluation; docs/physics.md, "The stretch that
          the stencil does not see")'
        enum:
        - stencil
        - spectral
      area_relaxation_time:
        description: 'τ_A of the global area constraint in the σ source, T f (A_d − A_d⁰)/(A_d⁰ τ_A), which
          returns the diffuse area to that of the initial shape at the target τ; null: off, the paper''s
          σ (docs/physics.md, "Area constraint") [τ_κ]'
        type:
        - number
        - 'null'
        exclusiveMinimum: 0
      tension_warm_start:
        description: 'pseudo-time over which σ is relaxed with φ held fixed before t = 0, so that the run
          starts with the tension of its initial state (a seed run''s σ is relaxed the same way; a resumed
          run keeps its checkpoint''s); 0: off, σ starts at zero as in the paper, or at the seed''s (docs/physics.md,
          "Area constraint") [τ_κ]'
        type: number
        minimum: 0
      spontaneous_curvature:
        description: spontaneous curvature c0 [1/R]
        type: number
      phase_field_relaxation_time:
        description: τ_φ = 1/ε_φ of the phase-field relaxation (Eq. C11) [τ_κ]
        type: number
        exclusiveMinimum: 0
      conserve_volume:
        description: add the volume Lagrange multiplier to the φ equation
        type: boolean
      constraint_surface:
        description: 'what the area constraint (and with conserve_volume the volume multiplier) holds: the
          diffuse integrals ½∫|∇φ| and ∫(1 − φ)/2 at their initial values, or the area and volume of the
          φ = 0 surface that the run measures, through diffuse targets that follow the measured offset between
          the two at every step; level_set needs area_relaxation_time (docs/physics.md, "Area constraint")'
        enum:
        - diffuse
        - level_set
      bending_force:
        description: Helfrich form (Eq. 8) or variational form (Eq. A13)
        enum:
        - helfrich
        - variational
      capillary_number:
        description: C_κ = η_out γ R³/κ; the shear rate γ in code units
        type: number
        minimum: 0
      viscosity_ratio:
        description: λ = η_in/η_out
        type: number
        exclusiveMinimum: 0
      viscosity_width_ratio:
        description: 'width of the viscosity transition over the membrane''s: η = η_ref + η'' tanh(artanh(φ)/w);
          1 is the paper''s η linear in φ (docs/physics.md, "Viscosity profile")'
        type: number
        exclusiveMinimum: 0
        maximum: 1
      suratman_number:
        description: Su = ε_v κ/(η_out² R), the paper's inertia; recorded only (the flow is solved at Su
          → 0)
        type: number
        exclusiveMinimum: 0
      stokes_solver:
        description: direct (λ = 1 only), relaxation (GMRES) or auto
        enum:
        - auto
        - direct
        - relaxation
      stokes_tolerance:
        description: 'relative residual ‖b − A u‖/‖u₁‖ of the GMRES (viscosity-contrast) solve (docs/physics.md,
          "Flow: quasi-static Stokes")'
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.01
      interface_width:
        description: interface width ε [R]
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
      grid_points:
        description: 'N per side; null: from box_length and width_to_spacing, rounded up to an FFT-friendly
          size'
        type:
        - integer
        - 'null'
        minimum: 8
        maximum: 512
        multipleOf: 2
      width_to_spacing:
        description: ε/h when the grid is derived
        type: number
        minimum: 0.8
        maximum: 10
      box_length:
        description: 'box side L; null: fitted to the initial shape [R]'
        type:
        - number
        - 'null'
        exclusiveMinimum: 0
      fftw_planning:
        description: FFTW planner effort (wisdom is cached)
        enum:
        - measure
        - estimate
        - patient
      time_integrator:
        description: RKC2 (stages from the stiffness) or the paper's RK4 (docs/physics.md, "Time integration")
        enum:
        - rk4
        - rkc2
      time_step:
        description: 'dt; null: chosen from the stability limits [τ_κ]'
        type:
        - number
        - 'null'
        exclusiveMinimum: 0
      rkc_max_time_step:
        description: accuracy bound of RKC2's automatic dt (docs/physics.md, "Time integration") [τ_κ]
        type: number
        exclusiveMinimum: 0
      check_time_step:
        description: refuse a time_step beyond the integrator's stable range
        type: boolean
      time_step_control:
        description: 'fixed: one dt for the whole run (time_step, or the automatic one); adaptive: RKC2''s
          dt chosen after every step from its local error estimate (time_step_tolerance) and the advection
          speeds the run measures, the first step being time_step or the automatic one; a step never passes
          the next output time (docs/physics.md, "Adaptive time step")'
        enum:
        - fixed
        - adaptive
      time_step_tolerance:
        description: 'local error allowed per adaptive step: the largest RKC2 error estimate over the grid,
          absolute for φ and relative to max(1, max |σ|) for σ'
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
      end_time:
        description: simulated time [τ_κ]
        type: number
        exclusiveMinimum: 0
      output_interval:
        description: time between time-series samples [τ_κ]
        type: number
        exclusiveMinimum: 0
      snapshot_interval:
        description: time between φ snapshots [τ_κ]
        type: number
        exclusiveMinimum: 0
      stop_when_settled:
        description: stop once θ (shear) or E_b (relaxation) has settled
        type: boolean
      settle_tolerance:
        description: variation allowed over settle_window (rad of θ), or the relative distance of E_b from
          its limit (relaxation, settle_criterion)
        type: number
        exclusiveMinimum: 0
      settle_window:
        description: window of the settle test [τ_κ]
        type: number
        exclusiveMinimum: 0
      settle_criterion:
        description: 'relaxation runs: approach (the distance of E_b from the limit of its geometric approach
          over the last two windows) or window (E_b''s variation over the last window); docs/physics.md,
          "Settled relaxations"'
        enum:
        - approach
        - window
      max_area_drift:
        description: relative drift of the φ = 0 area that fails the run
        type: number
        exclusiveMinimum: 0
      max_volume_drift:
        description: relative drift of the φ = 0 volume that fails the run
        type: number
        exclusiveMinimum: 0
      max_local_stretch_limit:
        description: max local stretch |∇_s·v| that fails the run [1/τ_κ]
        type: number
        exclusiveMinimum: 0
      checkpoint_interval:
        description: 'simulated time between checkpoints (`<output>.checkpoint.nc`); null: none but the
          wall-time ones [τ_κ]'
        type:
        - number
        - 'null'
        exclusiveMinimum: 0
      checkpoint_wall_seconds:
        description: wall seconds between checkpoints [s]
        type: number
        exclusiveMinimum: 0
      max_memory_gb:
        description: refuse a run whose estimated peak memory exceeds this (docs/interfaces.md, "Exit codes
          and limits") [GB]
        type: number
        exclusiveMinimum: 0
