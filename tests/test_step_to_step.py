"""Section V: step map (eq 17-18, E3), fixed point (E5), leg change (eq 21-24, E4), eq 25-28."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from afo_opt import leg_coords as lc
from afo_opt.gains import step_gains_from_poles
from afo_opt.step_to_step import (
    PendulumState,
    fixed_point,
    foot_placement_rad,
    leg_change,
    leg_from_pendulum,
    pendulum_from_leg,
    pendulum_rate_radps,
    step_matrices,
)

L = 0.4


def test_E3_step_matrix_is_the_exponential_of_the_linear_pendulum():
    b, T = pendulum_rate_radps(9.8, 0.78), 0.67
    A, B = step_matrices(b, T)
    np.testing.assert_allclose(A, expm(np.array([[0.0, 1.0], [b * b, 0.0]]) * T), rtol=1e-12)
    np.testing.assert_allclose(B, A[:, 0])  # u_D shifts the angle before the flight of the step


def test_E5_fixed_point_is_a_periodic_symmetric_step():
    b, T, phi_r = pendulum_rate_radps(9.8, 0.78), 0.67, 0.86
    phi_end, dphi_star = fixed_point(phi_r, b, T)
    A, B = step_matrices(b, T)
    nxt = A @ np.array([phi_end, dphi_star]) - B * phi_r
    np.testing.assert_allclose(nxt, [phi_end, dphi_star], atol=1e-12)
    h = step_gains_from_poles(0.2, 0.4, b, T)
    assert foot_placement_rad(phi_end, dphi_star, phi_r, dphi_star, h) == pytest.approx(phi_r)


def test_E5_paper_form_of_eq19_does_not_vanish_on_the_nominal_gait():
    """Printed eq 19 with v = v_ref adds h2 * dphi_star != 0 at the fixed point: the erratum."""
    b, T, phi_r = pendulum_rate_radps(9.8, 0.78), 0.67, 0.86
    _, dphi_star = fixed_point(phi_r, b, T)
    h = step_gains_from_poles(0.2, 0.4, b, T)
    printed = h.h1 * 0 + h.h2 * (dphi_star - 0.0) + phi_r
    assert abs(printed - phi_r) > 0.01


def test_closed_loop_step_map_converges_to_the_fixed_point():
    b, T, phi_r = pendulum_rate_radps(9.8, 0.78), 0.67, 0.86
    fp = np.array(fixed_point(phi_r, b, T))
    h = step_gains_from_poles(0.3, 0.5, b, T)
    A, B = step_matrices(b, T)
    x = fp + np.array([0.05, -0.3])
    for _ in range(30):
        x = A @ x - B * foot_placement_rad(x[0], x[1], phi_r, fp[1], h)
    np.testing.assert_allclose(x, fp, atol=1e-6)


def _world_hip(state: PendulumState, foot_x: float) -> tuple[np.ndarray, np.ndarray]:
    x, y = state.hip_relative_m()
    return np.array([foot_x + x, y]), np.array(state.hip_velocity_mps())


def test_E4_leg_change_keeps_hip_position_and_velocity():
    rng = np.random.default_rng(3)
    for _ in range(200):
        end = PendulumState(rng.uniform(0.6, 0.8), rng.uniform(0.1, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.5, 2.5))
        u = rng.uniform(0.2, 0.9)
        new = leg_change(end, u)
        p_end, v_end = _world_hip(end, 0.0)
        new_foot_x = p_end[0] - new.hip_relative_m()[0]
        p_new, v_new = _world_hip(new, new_foot_x)
        np.testing.assert_allclose(p_new, p_end, atol=1e-12)
        np.testing.assert_allclose(v_new, v_end, atol=1e-12)
        assert new.phi1_rad == pytest.approx(end.phi1_rad - u)  # eq 21
        assert new_foot_x > 0  # the new foot lands ahead of the old one
        # The printed eq 24 (dphi1_st in place of dphi1_end) breaks velocity continuity.
        printed = end.dr_mps * math.cos(u) - end.r_m * new.dphi1_radps * math.sin(u)
        assert abs(printed - new.dr_mps) > 1e-6


def test_eq25_28_roundtrip_and_hip_velocity():
    rng = np.random.default_rng(5)
    for _ in range(100):
        th1, th2 = rng.uniform(1.0, 2.2), rng.uniform(0.2, 1.5)
        d1, d2 = rng.uniform(-3, 3, size=2)
        s = pendulum_from_leg(th1, th2, d1, d2, L)
        np.testing.assert_allclose(leg_from_pendulum(s, L), [th1, th2, d1, d2], atol=1e-10)
        np.testing.assert_allclose(s.hip_relative_m(), lc.hip_position_world_m(th1, th2, L), atol=1e-12)
        np.testing.assert_allclose(s.hip_velocity_mps(), lc.hip_velocity_world_mps(th1, th2, d1, d1 + d2, L), atol=1e-12)
        v_lx, v_ly = lc.leg_velocity_mps(th2, d1, d1 + d2, L)
        assert s.dr_mps == pytest.approx(v_lx)  # eq 28
        assert s.r_m * s.dphi1_radps == pytest.approx(v_ly)  # forward tangential speed (E1)


def test_linear_pendulum_matches_the_nonlinear_one_for_small_angles():
    """eq 17 is the linearisation of the rigid inverted pendulum phi'' = (g/r) sin(phi)."""
    b = pendulum_rate_radps(9.8, 0.78)
    T = 0.3
    x0 = [0.01, 0.02]
    sol = solve_ivp(lambda _t, x: [x[1], 9.8 / 0.78 * math.sin(x[0])], (0, T), x0, rtol=1e-12, atol=1e-14)
    A, _ = step_matrices(b, T)
    np.testing.assert_allclose(sol.y[:, -1], A @ x0, rtol=1e-3)


def test_unreachable_leg_change_is_an_error():
    with pytest.raises(ValueError, match="reach"):
        leg_from_pendulum(PendulumState(0.81, 0.0, 0.0, 0.0), L)
    with pytest.raises(ValueError, match="above the ground"):
        leg_change(PendulumState(0.78, 0.3, 0.0, 1.0), 2.0)
