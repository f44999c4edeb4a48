"""Shape classes of synthetic phase fields: spheroids, triaxial ellipsoids, a cup, a discocyte."""

import math

import numpy as np
import pytest
from synthetic_runs import (
    cup_phi,
    discocyte_phi,
    ellipsoid_phi,
    oblate_axes,
    prolate_axes,
    sphere_distance,
)

from analysis.shape_classes import (
    asphericity,
    classify_shape,
    describe_shape,
    topology,
    triaxiality,
)

N, L, EPS = 32, 4.0, 0.15
H = L / N


@pytest.mark.parametrize(
    "axes, inclination, expected",
    [
        ((1.0, 1.0, 1.0), 0.0, "sphere"),
        (prolate_axes(0.9), 0.6, "prolate"),
        (prolate_axes(0.8), -1.2, "prolate"),
        (oblate_axes(0.9), 0.3, "oblate"),
        (oblate_axes(0.8), 0.0, "oblate"),
        ((1.6, 1.1, 0.6), 0.5, "other"),
        ((1.6, 1.2, 0.6), -0.4, "other"),
    ],
)
def test_ellipsoids(axes, inclination, expected):
    box = 5.0  # room for the long prolate axis
    phi = ellipsoid_phi(N, box, axes, EPS, inclination=inclination, tilt=0.2)
    shape = describe_shape(phi, box / N)
    assert shape.shape_class == expected, shape
    assert shape.convexity > 0.98
    assert shape.asymmetry < 0.05
    if expected == "other":
        assert shape.variant == "triaxial"


def test_mesh_reduced_volume_of_a_spheroid():
    phi = ellipsoid_phi(N, L, prolate_axes(0.9), EPS)
    shape = describe_shape(phi, H)
    assert shape.reduced_volume == pytest.approx(0.9, abs=0.005)
    assert shape.volume == pytest.approx(4 * math.pi / 3, rel=0.015)


def test_cup_is_a_stomatocyte():
    shape = describe_shape(cup_phi(N, L, 0.12), H)
    assert shape.shape_class == "stomatocyte", shape
    assert shape.variant == "cup"
    assert shape.convexity < 0.85


def test_a_cup_whose_neck_closed_and_a_split_vesicle_are_pinched():
    """The open cup is one closed vesicle; the same balls with the inner one sealed inside (the
    neck closed) enclose a pocket of outside fluid, and two balls are two pieces: neither is on
    a branch, whatever their other measures."""
    assert topology(cup_phi(N, L, 0.12)) == (1, 0)
    sealed = describe_shape(cup_phi(N, L, 0.12, outer=1.3, inner=0.6, offset=0.3), H)
    assert (sealed.pieces, sealed.enclosed_pockets) == (1, 1)
    assert (sealed.shape_class, sealed.variant) == ("pinched", "enclosed pocket")
    c = (np.arange(N) + 0.5) * H - L / 2
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    distance = np.minimum(sphere_distance(x, y, z, (-0.9, 0, 0), 0.6),
                          sphere_distance(x, y, z, (0.9, 0, 0), 0.6))
    split = describe_shape(np.tanh(distance / (math.sqrt(2) * 0.12)), H)
    assert (split.pieces, split.enclosed_pockets) == (2, 0)
    assert (split.shape_class, split.variant) == ("pinched", "split")
    # a speck of a few grid points is noise, not a pocket
    speck = ellipsoid_phi(N, L, (1.0, 1.0, 1.0), EPS)
    speck[N // 2, N // 2, N // 2 : N // 2 + 2] = 1.0
    assert topology(speck) == (1, 0)


def test_biconcave_disc_is_an_oblate_discocyte():
    shape = describe_shape(discocyte_phi(N, L, 0.12), H)
    assert (shape.shape_class, shape.variant) == ("oblate", "discocyte"), shape
    assert shape.convexity < 0.98
    assert shape.asymmetry < 0.1


@pytest.mark.parametrize("tau, depth", [(0.8, 0.25), (0.7, 0.25), (0.6, 0.4)])
def test_the_solvers_discocyte_start_is_a_discocyte_at_its_reduced_volume(tau, depth):
    """The solver's biconcave initial shape (vesiclecore.shapes) is what the classifier calls a
    discocyte, at the target τ."""
    from vesiclecore.grid import Grid
    from vesiclecore.initial_state import initial_phase_field

    grid = Grid(40, 5.0)
    phi = initial_phase_field("discocyte", tau, grid.coordinates, 0.125, dimple_depth=depth)
    shape = describe_shape(phi, grid.spacing)
    assert (shape.shape_class, shape.variant) == ("oblate", "discocyte"), shape
    assert shape.reduced_volume == pytest.approx(tau, abs=0.005)
    assert shape.dimple == pytest.approx(depth, abs=0.01)   # the profile's own dimple depth


def test_a_shallow_dimple_is_a_discocyte_though_nearly_convex():
    """A 5 % dimple keeps V/V_hull above the convexity threshold; the dimple measure sees it,
    and a convex oblate spheroid has none (its centre is its thickest point)."""
    from vesiclecore.grid import Grid
    from vesiclecore.initial_state import initial_phase_field

    grid = Grid(48, 4.8)
    phi = initial_phase_field("discocyte", 0.7, grid.coordinates, 0.1, inclination=0.3,
                              dimple_depth=0.05)
    shape = describe_shape(phi, grid.spacing)
    assert shape.convexity > 0.98 and shape.dimple == pytest.approx(0.05, abs=0.005)
    assert shape.variant == "discocyte"
    spheroid = describe_shape(ellipsoid_phi(40, 5.0, oblate_axes(0.6), EPS, inclination=0.3,
                                            tilt=0.2), 5.0 / 40)
    assert spheroid.dimple == 0.0 and spheroid.variant == "convex"


def test_classify_from_semi_axes_alone():
    assert classify_shape((1.5, 0.8, 0.8)) == ("prolate", "unknown convexity")
    assert classify_shape((1.2, 1.2, 0.7), convexity=0.9, asymmetry=0.0) == ("oblate",
                                                                            "discocyte")
    assert classify_shape((1.0, 1.0, 0.98), convexity=0.7, asymmetry=0.4) == ("stomatocyte",
                                                                             "cup")
    assert classify_shape((1.0, 1.0, 0.99), convexity=0.999) == ("sphere", "convex")


def test_the_exact_discocyte_at_tau_085_is_a_discocyte():
    """The exact oblate shape at τ = 0.85 (analysis.axisymmetric) is barely biconcave: its
    dimple, 0.021, keeps its convexity above 0.99, and it is a discocyte; the convex oblate runs
    of the catalog (dimple ≤ 4e-4) are not."""
    oblate_085 = (1.5, 1.5, 0.55)
    assert classify_shape(oblate_085, convexity=0.998, dimple=0.021) == ("oblate", "discocyte")
    assert classify_shape(oblate_085, convexity=0.999, dimple=4e-4) == ("oblate", "convex")


def test_asphericity_and_triaxiality_limits():
    assert asphericity((1, 1, 1)) == pytest.approx(0.0)
    assert asphericity((1, 1e-6, 1e-6)) == pytest.approx(1.0, abs=1e-9)
    assert asphericity((1, 1, 1e-6)) == pytest.approx(0.25, abs=1e-9)
    assert triaxiality((2, 1, 1)) == pytest.approx(1.0)
    assert triaxiality((2, 2, 1)) == pytest.approx(0.0)
    assert np.isnan(triaxiality((1, 1, 1)))
