"""The settle test of relaxation runs: the distance of E_b from the limit of its approach."""

import math

import numpy as np
import pytest

from vesiclecore.config import SimulationParameters
from vesiclecore.diagnostics import Sample
from vesiclecore.observers import SettleTest, remaining_approach

WINDOW = 1.0


def _approach(t_end, relaxation_time, amplitude=0.1, limit=1.0, dt=0.02):
    times = np.arange(0.0, t_end + 1e-9, dt)
    return times, limit + amplitude * np.exp(-times / relaxation_time)


def test_a_slow_approach_is_not_settled_while_it_still_has_far_to_go():
    # T = 5 windows: at t = 20 the window changes E by 1.6e-4 (a window test at 1e-3 would stop),
    # but E is still 1.8e-3 above its limit
    times, energies = _approach(20.0, relaxation_time=5.0)
    last = energies[times >= times[-1] - WINDOW]
    assert (last.max() - last.min()) / energies[-1] < 1e-3
    left = (energies[-1] - 1.0) / energies[-1]
    assert left > 1e-3
    estimate = remaining_approach(times, energies, WINDOW)
    assert estimate == pytest.approx(left + (last.max() - last.min()) / energies[-1], rel=0.02)
    assert estimate > 1e-3


def test_a_fast_approach_near_its_limit_is_settled():
    times, energies = _approach(6.0, relaxation_time=0.5)
    assert remaining_approach(times, energies, WINDOW) < 1e-4


def test_a_drift_that_does_not_slow_down_is_never_settled():
    times = np.arange(0.0, 10.0, 0.02)
    # a straight line: r = 1 up to round-off, so the tail is unbounded (inf, or huge)
    assert remaining_approach(times, 1.0 + 1e-6 * times, WINDOW) > 1.0
    assert remaining_approach(times, 1.0 + 1e-6 * times**2, WINDOW) == math.inf  # accelerating


def test_noise_at_the_floor_is_judged_by_its_variation():
    times = np.arange(0.0, 10.0, 0.02)
    energies = 2.0 + 1e-6 * np.sin(37.0 * times)  # noise of 1e-6 relative, no trend
    assert remaining_approach(times, energies, WINDOW) < 1e-5
    oscillating = 2.0 + 1e-6 * np.cos(np.pi * times / WINDOW)  # d1 and d2 of opposite signs
    last = oscillating[times >= times[-1] - WINDOW]
    assert remaining_approach(times, oscillating, WINDOW) == pytest.approx(
        (last.max() - last.min()) / oscillating[-1])


class _Run:
    """What the settle test reads of a simulation."""

    def __init__(self, times, energies, **parameters):
        self.parameters = SimulationParameters(capillary_number=0.0, stop_when_settled=True,
                                               settle_window=WINDOW, **parameters)
        self.samples = [Sample(time=float(t), semi_axes=(1.0, 1.0, 1.0), volume=1.0, area=1.0,
                               reduced_volume_measured=0.9, diffuse_volume=1.0, diffuse_area=1.0,
                               bending_energy=float(e), inclination_angle=0.0,
                               max_local_stretch=0.0, membrane_stretch=0.0,
                               tension_mean=0.0, velocity_max=0.0)
                        for t, e in zip(times, energies, strict=True)]
        self.unwrapped = [0.0] * len(self.samples)


def test_the_default_criterion_waits_for_the_approach_the_window_one_does_not():
    times, energies = _approach(20.0, relaxation_time=5.0)
    test = SettleTest()
    assert test(_Run(times, energies)) is None  # settle_criterion = approach, the default
    assert test(_Run(times, energies, settle_criterion="window")) == "settled"
    times, energies = _approach(60.0, relaxation_time=5.0)
    assert test(_Run(times, energies)) == "settled"


def test_an_unknown_criterion_is_refused_with_the_choices():
    with pytest.raises(ValueError, match="settle_criterion.*approach.*window"):
        SimulationParameters(settle_criterion="energy")
