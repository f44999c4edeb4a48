"""Analysis of vesicle runs and sweeps: inclination, regimes, shape catalog, extrapolation, figures.

Modules (docs/analysis.md): ``runfile`` (open and validate run files), ``inclination`` (θ(t)),
``timeseries`` (settled windows, oscillation fits), ``regimes`` (classification),
``shape_classes`` (shape measures and classes of relaxed runs), ``summary`` (run → sweep point),
``summary_table`` (points → a table, one row per run, optionally on dask.distributed), ``sweep``
(table → sweep dataset along ``run``, its grid), ``sweep_benchmark`` (aggregation timings),
``catalog`` (equilibrium shapes), ``extrapolation`` (ε → 0), ``theory`` (Keller–Skalak and
small-deformation curves), ``phase_diagram`` and ``plotting`` (figures), ``reference`` (tabulated
equilibrium energies), ``files`` (the atomic writers of the analysis outputs),
``variables`` (names, units, symbols); one run: ``run_view`` (the figure of ``vesicle show``),
``export`` (the ParaView files of ``vesicle export``), ``cli`` (the ``vesicle`` entry point).
"""
