# The equilibrium case of the validation (section 2 of the report) read from the shape catalog,
# on its own: it runs nothing, so the report is rebuilt in seconds whenever catalog runs finish.
# Not a sweep config: read by workflow/rules/validate.smk only.
#
#   snakemake --cores 1 --configfile config/catalog.yaml catalog_so_far    # the finished runs
#   VESICLE_VALIDATION_CONFIG=config/validation_equilibrium.yaml snakemake --cores 1 validate
#
# `catalog_so_far` builds the catalog from the catalog runs that have finished and lists the
# others in not_run.csv, which the report names; `catalog: results/catalog` instead reads the
# complete catalog (rule `catalog`, every run of config/catalog.yaml finished).

name: equilibrium
title: Equilibrium shapes from the shape catalog
description: >-
  Every branch of the shape catalog (config/catalog.yaml): prolate, convex oblate, discocyte
  and stomatocyte, at up to four interface widths (ε = 0.15, 0.1, 0.075, 0.05 at ε/h = 1.2),
  each relaxed until its energy is within 10⁻³ of the limit of its approach; the ε → 0 limits by
  the ε² law, and the branch crossings.
report: docs/validation_equilibrium.md
figures: docs/validation_equilibrium

cases:
  equilibrium:
    catalog: results/catalog_so_far
    tolerance: 0.01                 # on the prolate and oblate branches, τ = 0.6-0.95
