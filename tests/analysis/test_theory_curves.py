"""Closed-form theories against the tables of docs/references.md (sections 3 and 4)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analysis import theory

# docs/references.md, section 4: v, θ(λ=1) small deformation, θ(λ=1) KS, λ_c SD, λ_c KS
TABLE = [
    (0.95, 31.0, 32.3, 3.72, 6.95),
    (0.90, 23.7, 27.0, 2.14, 5.27),
    (0.85, 15.9, 23.0, 1.43, 4.54),
    (0.80, None, 19.7, None, 4.11),
    (0.70, None, 14.4, None, 3.61),
]


@pytest.mark.parametrize("v, sd_angle, ks_angle, sd_crit, ks_crit", TABLE)
def test_literature_table(v, sd_angle, ks_angle, sd_crit, ks_crit):
    assert math.degrees(theory.keller_skalak_prolate_angle(v, 1.0)) == pytest.approx(
        ks_angle, abs=0.06)
    assert theory.keller_skalak_prolate_critical_viscosity_ratio(v) == pytest.approx(
        ks_crit, abs=0.006)
    if sd_angle is None:
        assert not theory.small_deformation_valid(v)
        assert math.isnan(theory.small_deformation_critical_viscosity_ratio(v))
    else:
        assert math.degrees(theory.small_deformation_angle(v, 1.0)) == pytest.approx(
            sd_angle, abs=0.06)
        # the table rounds 1.4246 up to 1.43
        assert theory.small_deformation_critical_viscosity_ratio(v) == pytest.approx(
            sd_crit, abs=0.011)


def test_f2_of_a_sphere_is_two_fifths():
    assert theory.keller_skalak_f2(1.3, 1.3, 1.3) == pytest.approx(0.4, rel=1e-9)


@pytest.mark.parametrize(
    "v, prolate, oblate",
    [(0.95, (0.8583, 1.3575), (1.1532, 0.7520)), (0.70, (0.6360, 2.4720), (1.4538, 0.4731))],
)
def test_spheroid_axes_match_physics_table(v, prolate, oblate):
    assert theory.spheroid_semi_axes(v, "prolate") == pytest.approx(prolate, abs=1.5e-4)
    assert theory.spheroid_semi_axes(v, "oblate") == pytest.approx(oblate, abs=1.5e-4)


def test_angle_vanishes_at_the_critical_viscosity_ratio():
    crit = theory.keller_skalak_prolate_critical_viscosity_ratio(0.9)
    assert theory.keller_skalak_prolate_angle(0.9, crit * (1 - 1e-9)) < 1e-3
    assert math.isnan(theory.keller_skalak_prolate_angle(0.9, crit * 1.01))


def test_tumbling_period_matches_the_ode():
    a1, a2, a3, lam = 1.6, 0.8, 0.8, 9.0
    b = theory.keller_skalak_b(a1, a2, a3, lam)
    assert b < 1

    def rate(_t, y):
        return [0.5 * (-1.0 + b * math.cos(2.0 * y[0]))]

    def half_turn(_t, y):
        return y[0] + math.pi  # θ from 0 to −π

    half_turn.terminal = True
    sol = solve_ivp(rate, (0, 1e3), [0.0], events=half_turn, rtol=1e-10, atol=1e-12)
    assert sol.t_events[0][0] == pytest.approx(
        theory.keller_skalak_tumbling_period(a1, a2, a3, lam), rel=1e-6)


def test_bad_reduced_volume_is_refused_with_its_value():
    with pytest.raises(ValueError, match="reduced_volume = 1.2"):
        theory.excess_area(1.2)


def test_vectorize_returns_floats():
    out = theory.vectorize(theory.keller_skalak_prolate_critical_viscosity_ratio)(
        np.array([0.8, 0.9]))
    assert out == pytest.approx([4.105, 5.269], abs=2e-3)
