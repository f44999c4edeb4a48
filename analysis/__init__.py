"""Analysis of vesicle runs and sweeps: inclination, regimes, shape catalog, extrapolation, figures.

Modules (docs/analysis.md): ``runfile`` (open and validate run files), ``inclination`` (θ(t)),
``timeseries`` (settled windows, oscillation fits), ``regimes`` (classification), ``shapes`` (shape
measures and classes), ``summary`` (run → sweep point), ``sweep`` (points → sweep dataset),
``catalog`` (equilibrium shapes), ``extrapolation`` (ε → 0), ``theory`` (Keller–Skalak and
small-deformation curves), ``phase_diagram`` and ``plotting`` (figures), ``reference`` (tabulated
equilibrium energies), ``io`` (atomic writes), ``variables`` (names, units, symbols).
"""
