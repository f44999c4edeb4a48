# The default sweep of vesicle-sweeps (docs/workflow.md: how to run it).
# Validated against workflow/schemas/config.schema.yaml (every key there has a description; unknown
# keys are errors). Parameter names and meanings: docs/interfaces.md. Workflow: docs/workflow.md.
#
# Sized for a 2-core machine: about 4 minutes in all, compilation included. It yields
# results/sweep.nc, the shape catalog results/catalog/ and the figures results/figures/: the three
# equilibrium shapes classified `equilibrium`, and the tank-treading angle of each of them in
# shear next to the Keller–Skalak and small-deformation curves. The resolution is coarse
# (interface width 0.2 R): the numbers show the trends, not converged values (those need the
# ε -> 0 extrapolation of the paper, with ε as a sweep axis; docs/validation.md).

# Named sweeps. Each is a grid (Cartesian product) over any of the four sweep axes
# reduced_volume, capillary_number, viscosity_ratio, interface_width, plus fixed parameters.
# An axis is a number, a list, or a range {start, stop, num, spacing: linear|log} (both ends
# included). Axes not in `grid` come from the sweep's `parameters`, then the top-level
# `parameters`, then the solver's defaults. The grid spacing follows the interface width
# (h = ε / width_to_spacing) unless grid_points is set.
sweeps:
  # Relaxation without flow (capillary_number 0) from a prolate start: the equilibrium shapes of
  # the catalog, and the initial states of the shear sweep below. Each run stops once its bending
  # energy has settled (2.4-3.1 τ_κ, about a minute each on one core).
  equilibrium:
    description: Equilibrium shapes on the prolate branch for three reduced volumes.
    grid:
      reduced_volume: [0.8, 0.9, 0.95]   # 40³, 36³ and 32³ grids (the box follows the shape)
    parameters:
      capillary_number: 0.0    # no flow
      viscosity_ratio: 1.0     # irrelevant at rest; 1 selects the fast direct Stokes solver
      initial_shape: prolate
      tension_source: interface  # holds the area, so τ stays at its target (docs/physics.md)
      end_time: 6.0            # τ_κ at most
      stop_when_settled: true  # stop once E_b is within 1e-3 of the limit it approaches
      settle_window: 1.0
      output_interval: 0.02
      snapshot_interval: 0.5

  # Simple shear at C_κ = 0.5 and λ = 1: tank-treading, the steady inclination angle θ(τ). Each
  # run starts from the equilibrium shape of the same reduced volume (seed_from), so the DAG runs
  # `equilibrium` first, and stops once θ has settled (θ passes a maximum near t = 2.5 and falls
  # by ~2° over the next 4 τ_κ; 1-2 min each on one core). τ = 0.8 is left out: at this width
  # its shear run loses 5 % of its area by t ≈ 3.4 and fails (docs/physics.md, "Tension
  # regularisation at high C_κ").
  shear:
    description: Tank-treading in shear at C_kappa = 0.5, lambda = 1, from the equilibrium shapes.
    grid:
      reduced_volume: [0.9, 0.95]
    parameters:
      capillary_number: 0.5    # shear rate γ = 0.5 / τ_κ
      viscosity_ratio: 1.0
      end_time: 10.0           # τ_κ at most
      stop_when_settled: true  # stop once θ varies by < 1e-3 rad over settle_window
      settle_window: 2.0
      output_interval: 0.02
      snapshot_interval: 1.0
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
  seconds_per_point_per_time: 3.0e-4  # per grid point and τ_κ at h = 1/6 (36³ under shear: 13 s/τ_κ)
  iterative_stokes_factor: 7     # λ ≠ 1: the iterative Stokes solve (36³: 250-300 s/τ_κ)
  runtime_safety_factor: 3.0     # margin on the runtime estimate (shared machines vary 2x)
