"""Axisymmetric minimisers of the bending energy (analysis.axisymmetric) and the reference table
they generate (analysis/data/equilibrium_shapes_c0.csv)."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.axisymmetric import _stomatocyte_start, initial_coefficients, minimise_shape, neck_radius
from analysis.branch_crossings import find_crossings
from analysis.reference import equilibrium_reference

#: docs/references.md, section 2: (E/(8πκ), aspect ratio) at τ = 0.8, to the digits given there
PUBLISHED = {"prolate": (1.3874, 2.579), "oblate": (1.4525, 0.370)}


@pytest.mark.parametrize("branch", ["prolate", "oblate"])
def test_a_few_modes_reproduce_the_published_energy_and_aspect_ratio(branch):
    """12 modes and 400 arcs (seconds) from the deformed sphere: E/(8πκ) within 1e-4 and the
    aspect ratio within 1e-3 of the published minimisation, the constraints held."""
    shape = minimise_shape(branch, 0.8, initial_coefficients(branch, 0.8, modes=12, points=400),
                           points=400)
    energy, ratio = PUBLISHED[branch]
    assert shape.converged, shape.message
    assert shape.reduced_energy == pytest.approx(energy, abs=1e-4)
    assert shape.height_over_diameter == pytest.approx(ratio, abs=1e-3)


def test_a_start_that_slides_onto_another_branch_is_not_converged():
    """An oblate start at τ = 0.8 minimised as a 'prolate' one ends flatter than wide: the
    minimiser flags it instead of returning an oblate energy as a prolate one."""
    start = initial_coefficients("oblate", 0.8, modes=12, points=400)
    shape = minimise_shape("prolate", 0.8, start, points=400)
    assert not shape.converged and shape.height_over_diameter < 1.0


def test_the_stomatocyte_opens_through_a_neck_a_few_widths_wide():
    """16 modes, 400 arcs (a second): the stomatocyte at τ = 0.6 opens through a neck about 0.2 R
    from the axis (narrower with more modes: 0.15 at the table's 40), and a convex prolate
    shape has none."""
    cup = _stomatocyte_start(0.6, 16, 400)
    assert cup.converged, cup.message
    assert 0.12 < neck_radius(cup, 400) < 0.3
    convex = minimise_shape("prolate", 0.95,
                            initial_coefficients("prolate", 0.95, modes=12, points=400), points=400)
    assert convex.converged and np.isnan(neck_radius(convex, 400))


def test_an_unknown_branch_is_refused_by_name():
    with pytest.raises(ValueError, match=r"branch = 'torus': must be one of prolate, oblate"):
        initial_coefficients("torus", 0.8)


def test_the_table_covers_every_branch_and_its_curves_cross_where_the_literature_says():
    """The committed table (``python -m analysis.axisymmetric``): the sphere row exact, the
    prolate and oblate energies at the published τ to the published digits, stomatocytes below
    τ = 0.7 with energies just under 2 (two nested spheres), and the branches exchange the ground
    state at τ = 0.652 and 0.591 (Seifert, Berndl & Lipowsky 1991) within 0.003."""
    table = equilibrium_reference().set_index("reduced_volume")
    assert table.loc[1.0, "prolate_reduced_energy"] == 1.0 == table.loc[1.0, "oblate_reduced_energy"]
    published = {0.95: (1.0956, 1.1061), 0.9: (1.1896, 1.2179), 0.85: (1.2857, 1.3335),
                 0.8: (1.3874, 1.4525), 0.7: (1.6433, 1.6991), 0.6: (2.0603, 1.9557)}
    for tau, (prolate, oblate) in published.items():
        assert table.loc[tau, "prolate_reduced_energy"] == pytest.approx(prolate, abs=6e-5), tau
        assert table.loc[tau, "oblate_reduced_energy"] == pytest.approx(oblate, abs=6e-5), tau
    stomatocytes = table["stomatocyte_reduced_energy"].dropna()
    assert stomatocytes.index.max() < 0.7 and stomatocytes.index.min() <= 0.5
    assert ((stomatocytes > 1.9) & (stomatocytes < 2.0)).all()

    def branch(name):
        energy = table[f"{name}_reduced_energy"].dropna()
        return energy.index.to_numpy(), energy.to_numpy(), np.zeros(energy.size)

    (prolate_oblate, _), = find_crossings(branch("prolate"), branch("oblate"))
    (oblate_stomatocyte, _), = find_crossings(branch("oblate"), branch("stomatocyte"))
    assert prolate_oblate == pytest.approx(0.652, abs=3e-3)
    assert oblate_stomatocyte == pytest.approx(0.591, abs=3e-3)


def test_a_branch_is_continued_a_little_beyond_its_table_and_no_further():
    """The stomatocytes are tabulated up to τ = 0.65: a run relaxed there whose φ = 0 surface
    measures τ = 0.6502 still has a reference (near the table's last value), one at 0.66 has
    none, and no branch has one above τ = 1."""
    from analysis.reference import EXTRAPOLATION_MARGIN, reference_reduced_energy

    last = equilibrium_reference().dropna(subset=["stomatocyte_reduced_energy"]).iloc[-1]
    assert last["reduced_volume"] == pytest.approx(0.65)
    near = reference_reduced_energy(0.6502, "stomatocyte")
    assert near == pytest.approx(last["stomatocyte_reduced_energy"], abs=1e-3)
    assert np.isnan(reference_reduced_energy(0.65 + 2 * EXTRAPOLATION_MARGIN, "stomatocyte"))
    assert np.isnan(reference_reduced_energy(1.001, "prolate"))
    assert reference_reduced_energy(1.0, "prolate") == pytest.approx(1.0)
