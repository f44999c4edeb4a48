"""Validation against the literature: measurements, verdicts, tables, figures and the report.

Library code (no Snakemake): ``workflow/scripts/validation_report.py`` calls :func:`build_report`
with the validation config, its plan (runs and bisections) and the run directory, and the package
writes ``docs/validation.md`` and its figures. The five cases (docs/validation.md), one module
each with its measurement, its figure and its report section:

1. ``sphere``: the sphere at rest: E_b = 8πκ, mean curvature −2/R, area and volume kept; order
   of convergence in h;
2. ``equilibrium``: equilibrium shapes (c0 = 0): E_b/(8πκ) against ``analysis.reference`` after
   ε → 0 (``analysis.extrapolation.fit_sharp_interface_limit``), shape classes
   (``analysis.catalog``), the oblate branch also from a discocyte start;
3. ``tank_treading``: tank-treading at λ = 1: θ(τ) against ``analysis.theory`` (Keller–Skalak,
   small deformation), with the box-size (L → ∞) and C_κ scans;
4. ``tumbling``: the tumbling threshold: bisection steps decided by :func:`tumbling_verdict`
   (``keller_skalak``), the bracket and its ε → 0 limit;
5. ``inextensibility``: local stretch and area drift against ε, start-up and steady part.

Shared: ``runs`` (the plan's runs; each run file opened once into a record), ``numerics``
(relative errors, ε → 0 fits), ``text`` (number formats, markdown tables), ``prose`` (the report's
prose, ``templates/*.md``), ``section`` (what a case hands the assembler), ``report``
(:func:`build_report`, the assembler).

Units as in the run files: lengths R, times τ_κ, energies κ, angles rad (the report shows degrees).
In code units the shear rate is γ = C_κ.
"""

from analysis.validation.equilibrium import (
    REFERENCE_SOURCE_SHAPES,
    equilibrium_results,
    plot_equilibrium,
)
from analysis.validation.inextensibility import (
    NO_STEADY_INEXTENSIBILITY,
    inextensibility_results,
    plot_inextensibility,
    steady_inextensibility,
)
from analysis.validation.keller_skalak import (
    fit_keller_skalak_b,
    fit_keller_skalak_threshold,
    tumbling_verdict,
)
from analysis.validation.report import build_report
from analysis.validation.runs import run_record
from analysis.validation.sphere import (
    REFERENCE_SOURCE_SPHERE,
    mean_curvature,
    plot_sphere,
    sphere_results,
)
from analysis.validation.tank_treading import (
    REFERENCE_SOURCE_KS,
    REFERENCE_SOURCE_SD,
    box_size_limit,
    plot_tank_treading,
    tank_treading_results,
)
from analysis.validation.tumbling import plot_tumbling, threshold_width_limit, tumbling_results

__all__ = [
    "fit_keller_skalak_b",
    "fit_keller_skalak_threshold",
    "tumbling_verdict",
    "mean_curvature",
    "run_record",
    "sphere_results",
    "equilibrium_results",
    "tank_treading_results",
    "tumbling_results",
    "threshold_width_limit",
    "box_size_limit",
    "inextensibility_results",
    "steady_inextensibility",
    "build_report",
    # the figures and reference sources, public names of the former single module
    "plot_sphere",
    "plot_equilibrium",
    "plot_tank_treading",
    "plot_tumbling",
    "plot_inextensibility",
    "NO_STEADY_INEXTENSIBILITY",
    "REFERENCE_SOURCE_SPHERE",
    "REFERENCE_SOURCE_SHAPES",
    "REFERENCE_SOURCE_KS",
    "REFERENCE_SOURCE_SD",
]
