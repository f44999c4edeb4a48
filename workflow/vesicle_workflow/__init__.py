"""The workflow's library: from a sweep or validation config to its runs, and the solver's jobs.

Snakemake's rules (``workflow/rules/*.smk``) call the planning modules while they parse the
workflow, the adapters (``workflow/scripts/``) the job modules while their jobs run; the tests
import both like any other package. No module imports Snakemake, and nothing here knows any
physics: a run is a set of solver parameters (docs/interfaces.md), checked by the solver's own
parameter contract (:mod:`vesiclecore.config`, which loads NumPy and SciPy but not Numba).

Planning, from the bottom up:

- :mod:`~vesicle_workflow.runids`: parameter values in canonical form, grid axes and run ids.
- :mod:`~vesicle_workflow.plans`: the solver's check of every run, and its grid (``RunPlan``).
- :mod:`~vesicle_workflow.seeding`: which run of a seed sweep starts each run of a seeded sweep.
- :mod:`~vesicle_workflow.runtable`: the run table of a sweep config.
- :mod:`~vesicle_workflow.resources`: memory and wall-time requests of the scheduler.
- :mod:`~vesicle_workflow.config_messages`: one line per schema violation of a config.
- :mod:`~vesicle_workflow.validation_plan`: the runs and bisections of a validation config.

Jobs:

- :mod:`~vesicle_workflow.solver_process`: the solver as a child process, and the outcome record.
- :mod:`~vesicle_workflow.warmup`: the compiled-kernel cache, warmed once per solver fingerprint.
"""
