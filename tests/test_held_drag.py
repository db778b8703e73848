"""The held drag's effect on a vibrating net (studies.held_drag) against closed forms."""
import math

import numpy as np
import pytest

from studies import held_drag as H


@pytest.mark.parametrize("a", [0.3, 0.9, 1.6])
def test_a_slow_mode_is_a_free_body_whose_slip_shrinks_by_one_minus_a(a):
    eig = np.sort(np.linalg.eigvals(H.mode_matrix(a, 1e-6)).real)
    assert eig == pytest.approx(sorted([1.0, 1.0 - a]), abs=1e-5)


@pytest.mark.parametrize("a,theta", [(0.5, 1.0), (0.9, 2.8), (1.6, 4.0), (0.2, 7.5)])
def test_the_update_scales_areas_by_one_minus_a_sin_theta_over_theta(a, theta):
    """Liouville for the held force: the drag alone changes the phase-space area, by the
    velocity it removes over the interval, sin(theta)/theta of the sampled one."""
    assert np.linalg.det(H.mode_matrix(a, theta)) == pytest.approx(1.0 - a * math.sin(theta) / theta, rel=1e-12)


@pytest.mark.parametrize("a", [0.1, 0.9, 1.9])
def test_modes_whose_period_lies_between_one_and_two_intervals_grow_at_any_interval(a):
    for theta in (3.5, 4.5, 6.0):
        assert H.mode_growth_per_tau(a, theta) > 0.0


@pytest.mark.parametrize("theta", [0.5, 1.0, 2.0, 2.8])
def test_below_half_a_period_an_interval_a_mode_is_stable_up_to_theta_over_tan_half_theta(theta):
    """Jury's criterion for the 2x2 update, trace 2 cos(theta) - a s and determinant 1 - a s
    (s = sin(theta)/theta): stable while a s < 1 + cos(theta)."""
    bound = theta / math.tan(theta / 2.0)
    assert H.mode_growth_per_tau(0.97 * bound, theta) < 0.0
    assert H.mode_growth_per_tau(1.03 * bound, theta) > 0.0


def test_an_anchored_chain_stepped_as_yade_does_grows_as_its_worst_mode():
    """Intervals of 9 and 16 steps at tau_p 9.55 steps: the chain's growth is the worst
    mode's within 0.03 / tau_p, and the two intervals' within 0.03 of each other; an
    exchange every step damps every mode."""
    g9, g16 = H.chain_growth_per_tau(9, 9.55, steps=30000), H.chain_growth_per_tau(16, 9.55, steps=30000)
    assert g9 == pytest.approx(H.worst_mode(9 / 9.55, 9.0)[0], abs=0.03)
    assert g16 == pytest.approx(H.worst_mode(16 / 9.55, 16.0)[0], abs=0.03)
    assert abs(g9 - g16) < 0.03
    assert H.chain_growth_per_tau(1, 9.55, steps=30000) < 0.0


@pytest.mark.parametrize("per_step", [2 ** -0.25, 1.0, 2 ** 0.25])
def test_the_response_taken_every_step_damps_every_mode_at_a_long_interval(per_step):
    """``Coupling.drag_response`` "per_step" on the same chain: -b v every step with b within
    a level's half-step (2^(1/4)) of m / tau_p, the rest held over 16 steps: every mode
    decays, at about the rate an exchange every step gives (the slowest mode's)."""
    every_step = H.chain_growth_per_tau(1, 9.55, steps=30000)
    assert every_step < 0
    assert H.chain_growth_per_tau(16, 9.55, per_step=per_step, steps=30000) == pytest.approx(every_step, abs=0.02)
