# The equilibrium shape catalog: every branch relaxed across the reduced volume, at three interface
# widths for the ε -> 0 extrapolation (docs/validation.md, docs/physics.md "Initial shapes").
#
#   snakemake --cores all --configfile config/catalog.yaml results/catalog
#   snakemake --cores all --configfile config/catalog.yaml results/summaries/<run_id>.nc ...
#                                             # a part of it (ids: the same command with -n)
#
# Branches (one sweep each, the branch is the run's initial_shape):
#   prolate      τ = 0.6-0.95 from the prolate spheroid (0.65 for the crossing at 0.652);
#   oblate       τ = 0.9, 0.95 from the oblate spheroid (convex there);
#   discocyte    τ = 0.55-0.85 from the biconcave disc, the oblate branch below τ ≈ 0.88, where a
#                relaxation from the spheroid needs ≈ 25 τ_κ to form the dimples (0.55 so that
#                it overlaps the stomatocytes around their crossing at 0.591);
#   stomatocyte  τ = 0.5-0.65 from the cup, the ground state below τ ≈ 0.59 (Seifert, Berndl &
#                Lipowsky 1991, who find the prolate/oblate crossing at 0.652 and the
#                oblate/stomatocyte one at 0.591), at ε = 0.1, 0.075, 0.05: its neck (0.13-0.21 R
#                from the axis) closes where it is only a few ε wide (at ε = 0.15 the runs fail;
#                at 0.1 the invagination is sealed off and the run is classified `pinched`).
# Every branch is relaxed at ε = 0.15, 0.1, 0.075 and 0.05 (the stomatocytes from 0.1): the
# discocytes' thin centre needs ε ≲ 0.05, and three widths did not decide the ε law of the
# prolate branch (docs/catalog.md). Four points also at ε = 0.035 (144³, ≈ 1-2 h each): the
# stomatocytes at τ = 0.55, whose only other width is 0.05, and 0.6, and the discocytes at
# τ = 0.55 and 0.7, whose energies at 0.1 and 0.15 lie outside the asymptotic range of the ε² law.
# The branches share their (τ, ε) points, which the sweep dataset (one point per parameter set of
# the four sweep axes) cannot tell apart, so the catalog (results/catalog/, every run without
# flow, labelled by branch) is this config's product and results/sweep.nc is not made.
# Each run relaxes until its bending energy is within 1e-3 of the limit of its approach
# (settle_criterion: approach; docs/physics.md, "Settled relaxations") and at most end_time. The
# area constraint and the volume multiplier hold the area and volume that the initial shape's
# φ = 0 surface has on its grid, so the measured τ stays at the nominal one over the whole run
# (docs/physics.md, "Area constraint").
#
# Cost on one core at ε = 0.1: 1-5 min for the runs that settle early (τ ≥ 0.8, the discocytes),
# ≈ 3 min per τ_κ for the prolate shapes below τ = 0.75, which now run to t = 10 (≈ 30 min each);
# the grids grow as ε⁻³ (ε = 0.075: 2.4 times the points of ε = 0.1, ε = 0.05: 8 times), and
# the discocytes need τ_φ = 1 and up to 6 τ_κ. At ε = 0.05 a run takes ≈ 30-60 min (the
# stomatocyte at τ = 0.65: 34 min to t = 7), the slow prolate shapes below τ = 0.75 several
# hours. The whole catalog is ≈ 40 core-hours.

sweeps:
  prolate:
    description: The prolate branch, tau = 0.6-0.95.
    grid:
      reduced_volume: [0.6, 0.65, 0.7, 0.8, 0.85, 0.9, 0.95]
      interface_width: [0.15, 0.1, 0.075, 0.05]   # four widths decide the ε law (docs/catalog.md)
    parameters:
      initial_shape: prolate
      end_time: 10.0   # below τ = 0.75 the shapes still drift at t = 4 (docs/physics.md, "Settled relaxations")
    in_sweep_dataset: false

  oblate:
    description: The convex oblate branch, tau = 0.9 and 0.95.
    grid:
      reduced_volume: [0.9, 0.95]
      interface_width: [0.15, 0.1, 0.075, 0.05]
    parameters:
      initial_shape: oblate
      end_time: 4.0
    in_sweep_dataset: false

  discocyte:
    description: The biconcave oblate branch, tau = 0.55-0.85, from the discocyte.
    grid:
      reduced_volume: [0.55, 0.6, 0.65, 0.7, 0.8, 0.85]
      interface_width: [0.15, 0.1, 0.075, 0.05]   # the thin centre needs ε ≲ 0.05 (docs/catalog.md)
    parameters:
      initial_shape: discocyte
      end_time: 6.0
      phase_field_relaxation_time: 1.0   # the thin centre survives (docs/physics.md)
    in_sweep_dataset: false

  stomatocyte:
    description: The stomatocyte branch, tau = 0.5-0.65, from the cup.
    grid:
      reduced_volume: [0.5, 0.55, 0.6, 0.65]
      interface_width: [0.1, 0.075, 0.05]   # the neck needs ε ≲ r_neck/4 (docs/physics.md, "Initial shapes")
    parameters:
      initial_shape: stomatocyte
      end_time: 8.0    # still relaxing at t = 4 (docs/physics.md, "Settled relaxations")
    in_sweep_dataset: false

  discocyte_fine:
    description: The discocytes at tau = 0.55 and 0.7 at a width below 0.05, a third width in their asymptotic range.
    grid:
      reduced_volume: [0.55, 0.7]
      interface_width: [0.035]   # its rate dE/d(eps^2) doubles from 0.075-0.1 to 0.05-0.075 (docs/catalog.md)
    parameters:
      initial_shape: discocyte
      end_time: 6.0
      phase_field_relaxation_time: 1.0
    in_sweep_dataset: false

  stomatocyte_fine:
    description: The stomatocytes at tau = 0.55 and 0.6 at a width below 0.05, for the oblate/stomatocyte crossing after eps -> 0.
    grid:
      reduced_volume: [0.55, 0.6]
      interface_width: [0.035]   # the neck (0.13 R at τ = 0.55) splits at 0.075 and closes at 0.1
    parameters:
      initial_shape: stomatocyte
      end_time: 8.0
    in_sweep_dataset: false

parameters:
  capillary_number: 0.0
  viscosity_ratio: 1.0
  width_to_spacing: 1.2
  tension_source_weight: profile
  area_relaxation_time: 0.02
  tension_warm_start: 0.05    # σ built on the initial shape before t = 0: τ_meas stays at τ (docs/physics.md)
  conserve_volume: true       # without it the cup loses 5 % of its volume per τ_κ, the prolate shapes gain (docs/physics.md)
  constraint_surface: level_set   # the area and volume of the φ = 0 surface held, not the diffuse ones (docs/physics.md, "Area constraint")
  stop_when_settled: true
  settle_window: 1.0
  output_interval: 0.02
  snapshot_interval: 0.5
  max_area_drift: 0.25        # a far-from-equilibrium start (the cup) changes its area while σ builds
  max_volume_drift: 0.25

simulate:
  threads: 1
