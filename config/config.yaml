# The default sweep of vesicle-sweeps (docs/workflow.md: how to run it).
# Validated against workflow/schemas/config.schema.yaml (every key there has a description; unknown
# keys are errors). Parameter names and meanings: docs/interfaces.md. Workflow: docs/workflow.md.
#
# Sized for a 2-core machine: about 10-15 minutes in all. It yields results/sweep.nc, the shape
# catalog results/catalog/ and the phase-diagram figures results/figures/. The resolution is
# coarse (interface width 0.2 R): the numbers show the trends, not converged values (those need the
# ε -> 0 extrapolation of the paper, with ε as a sweep axis).

# Named sweeps. Each is a grid (Cartesian product) over any of the four sweep axes
# reduced_volume, capillary_number, viscosity_ratio, interface_width, plus fixed parameters.
# An axis is a number, a list, or a range {start, stop, num, spacing: linear|log} (both ends
# included). Axes not in `grid` come from the sweep's `parameters`, then the top-level
# `parameters`, then the solver's defaults. The grid spacing follows the interface width
# (h = ε / width_to_spacing) unless grid_points is set.
sweeps:
  # Relaxation without flow (capillary_number 0) from a prolate start: the equilibrium shapes of
  # the catalog, and the initial states of the shear sweep below.
  equilibrium:
    description: Equilibrium shapes on the prolate branch for three reduced volumes.
    grid:
      reduced_volume: [0.8, 0.9, 0.95]   # 40³, 36³ and 32³ grids (the box follows the shape)
    parameters:
      capillary_number: 0.0    # no flow
      viscosity_ratio: 1.0     # irrelevant at rest; 1 selects the fast direct Stokes solver
      initial_shape: prolate
      end_time: 2.0            # τ_κ of relaxation (the slowest shape modes relax in ~1 τ_κ)
      output_interval: 0.02    # 100 samples (the regime analysis needs at least 20)
      snapshot_interval: 0.5

  # Simple shear at one capillary number for a few viscosity ratios (tank-treading at λ = 1,
  # towards tumbling / swinging as λ grows). Each run starts from the equilibrium shape of the
  # same reduced volume (seed_from), so the DAG runs `equilibrium` first. The runs are short, a
  # strain of γ t = 0.4, because λ ≠ 1 needs the iterative Stokes solver (~7x the cost of λ = 1:
  # ~5 min per τ_κ at 36³ on one core): they show the onset, not the regimes; classifying the
  # regimes needs end_time 5-10 (hours on this machine).
  shear_viscosity_ratio:
    description: Shear flow, small sweep in the viscosity ratio from equilibrium shapes.
    grid:
      reduced_volume: [0.9]
      viscosity_ratio: {start: 1.0, stop: 9.0, num: 3}   # 1, 5, 9
    parameters:
      capillary_number: 1.0    # shear rate γ = 1 / τ_κ
      end_time: 0.4            # τ_κ of shear
      output_interval: 0.01    # 40 samples (a multiple of the solver's time step, 1/300)
      snapshot_interval: 0.25
      stokes_tolerance: 1.0e-5 # iterative Stokes solve to 1e-5 (default 1e-8): ~40 % faster
    # Initial state: the final state of the run of `equilibrium` with the same seed_match values.
    seed_from: equilibrium
    seed_match: [reduced_volume, interface_width]
    # Include the runs in results/sweep.nc (default true).
    in_sweep_dataset: true
    # Scheduler resources per run; omit to use the estimate from resource_model below.
    # resources: {mem_mb: 2000, runtime: 30}

# Fixed parameters shared by all sweeps; a sweep's `parameters` and grid override them.
# Omitted keys take the solver's defaults (docs/interfaces.md); null ones are derived by the solver.
parameters:
  interface_width: 0.2       # ε in R: coarse but cheap; grid spacing h = ε / width_to_spacing
  width_to_spacing: 1.2      # ε/h, the paper's ratio
  box_length: null           # L in R; null: the solver fits the box to the initial shape
  grid_points: null          # null: N = L / h rounded up to an FFT-friendly size
  time_step: null            # null: the solver picks dt from its stability limits

# How each simulation job runs.
simulate:
  threads: 1                 # per run; 2 cores -> two runs side by side
  command: null              # null: the `vesicle` entry point of the running Python environment
  timeout_minutes: null      # null: no limit (set below a cluster's time limit, see the schema)
  max_mem_mb: null           # largest mem_mb of one run; null: none (--resources mem_mb= also limits)

# Numba's compiled-kernel cache shared by all jobs; null keeps the solver's default
# (~/.cache/vesicle-sweeps/numba). NUMBA_CACHE_DIR in the environment takes precedence. Either
# way the kernels land in a subdirectory keyed on the solver's sources (docs/performance.md).
numba_cache_dir: null

# Constants of the scheduler's resource estimate per simulation (mem_mb, runtime). The memory is
# the solver's own estimate on the solver's grid (the one it refuses a run above max_memory_gb
# with); the time constants are measured on the project's 2-core machine. Only the scheduler
# (cluster profiles, --resources) uses them.
resource_model:
  memory_safety_factor: 1.2      # mem_mb = 1.2 x the solver's estimate of the peak memory
  startup_seconds: 10            # imports, cache load, FFT planning, output
  seconds_per_point_per_time: 1.0e-3  # per grid point and τ_κ at h = 1/6 (36³ under shear: 42 s/τ_κ)
  iterative_stokes_factor: 7     # λ ≠ 1: the iterative Stokes solve (36³: 250-300 s/τ_κ)
  runtime_safety_factor: 3.0     # margin on the runtime estimate (shared machines vary 2x)
