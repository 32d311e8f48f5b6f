"""Leg-frame kinematics and statics (eq 3-8) with erratum E1, proven independently."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afo_opt import leg_coords as lc
from afo_opt.model import LegModel

L = 0.4
angles1 = st.floats(0.3, 2.8)
knees = st.floats(0.05, 3.0)  # away from the straight knee (0) and the folded leg (pi)
rates = st.floats(-6.0, 6.0)
forces = st.floats(-2000.0, 2000.0)


def leg_frame_axes(alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors: x_l radial (ankle to hip), y_l tangential forward (clockwise), CONVENTIONS.md."""
    return np.array([math.cos(alpha), math.sin(alpha)]), np.array([math.sin(alpha), -math.cos(alpha)])


@settings(max_examples=200, deadline=None)
@given(angles1, knees, rates, rates)
def test_leg_velocity_is_the_world_hip_velocity_in_the_leg_frame(theta1, theta2, d1, d12):
    """eq 7-8 with E1 against the Pinocchio hip Jacobian projected on the leg axes."""
    leg = _leg()
    q = np.array([theta1, theta2])
    v_world = leg.hip_jacobian(q) @ np.array([d1, d12 - d1])
    ex, ey = leg_frame_axes(lc.leg_angle_rad(theta1, theta2))
    v_lx, v_ly = lc.leg_velocity_mps(theta2, d1, d12, L)
    assert v_lx == pytest.approx(ex @ v_world, abs=1e-10)
    assert v_ly == pytest.approx(ey @ v_world, abs=1e-10)
    np.testing.assert_allclose(lc.J_leg(theta2, L) @ [d1, d12], [v_lx, v_ly], atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(angles1, knees)
def test_leg_length_is_the_hip_distance(theta1, theta2):
    p = _leg().hip_position_m(np.array([theta1, theta2]))
    assert lc.leg_length_m(theta2, L) == pytest.approx(float(np.hypot(*p)), abs=1e-12)
    assert lc.leg_angle_rad(theta1, theta2) == pytest.approx(math.atan2(p[1], p[0]) % (2 * math.pi), abs=1e-12)
    np.testing.assert_allclose(lc.hip_position_world_m(theta1, theta2, L), p, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(knees, rates, rates, rates)
def test_J_leg_and_its_derivative_against_finite_differences(theta2, d1, d12, _unused):
    h = 1e-6
    # v_lx = d lm / dt: the first row of J_leg is the gradient of lm in (theta1, theta12).
    def lm_abs(t1, t12):
        return lc.leg_length_m(t12 - t1, L)

    grad_lm = [(lm_abs(h, theta2) - lm_abs(-h, theta2)) / (2 * h), (lm_abs(0, theta2 + h) - lm_abs(0, theta2 - h)) / (2 * h)]
    np.testing.assert_allclose(lc.J_leg(theta2, L)[0], grad_lm, atol=1e-8)
    # d/dt J_leg along the motion: theta2 changes at dtheta12 - dtheta1.
    dtheta2 = d12 - d1
    fd = (lc.J_leg(theta2 + h * dtheta2, L) - lc.J_leg(theta2 - h * dtheta2, L)) / (2 * h)
    np.testing.assert_allclose(lc.J_leg_dot(theta2, d1, d12, L), fd, atol=1e-7)


@settings(max_examples=200, deadline=None)
@given(knees, rates, rates)
def test_eq4_inverts_eq3(theta2, d1, d12):
    v = lc.leg_velocity_mps(theta2, d1, d12, L)
    back = lc.joint_rates_from_leg_velocity(theta2, *v, L)
    np.testing.assert_allclose(back, [d1, d12], atol=1e-9 * (1 + abs(d1) + abs(d12)) / abs(math.sin(theta2)))


@settings(max_examples=200, deadline=None)
@given(knees, forces, forces)
def test_eq6_inverts_eq5_and_matches_J_transpose(theta2, fx, fy):
    tau = lc.torques_from_leg_force(theta2, fx, fy, L)
    np.testing.assert_allclose(tau, lc.J_leg(theta2, L).T @ [fx, fy], atol=1e-9)
    f = lc.leg_force_from_torques(theta2, *tau, L)
    np.testing.assert_allclose(f, [fx, fy], atol=1e-7 / abs(math.sin(theta2)))


@settings(max_examples=200, deadline=None)
@given(knees, rates, rates, forces, forces)
def test_power_duality(theta2, d1, d12, fx, fy):
    """f_l . v_l == tau . dtheta in the absolute coordinates (theta1, theta12)."""
    v = lc.leg_velocity_mps(theta2, d1, d12, L)
    tau = lc.torques_from_leg_force(theta2, fx, fy, L)
    assert fx * v[0] + fy * v[1] == pytest.approx(tau[0] * d1 + tau[1] * d12, rel=1e-9, abs=1e-7)


def test_statics_match_the_world_jacobian_transpose():
    """tau = J_world^T F with F the leg-frame force in world axes, mapped to (tau1, tau12)."""
    leg = _leg()
    rng = np.random.default_rng(4)
    for _ in range(50):
        q = np.array([rng.uniform(0.5, 2.5), rng.uniform(0.1, 2.5)])
        f = rng.uniform(-500, 500, size=2)
        ex, ey = leg_frame_axes(lc.leg_angle_rad(*q))
        T = leg.hip_jacobian(q).T @ (f[0] * ex + f[1] * ey)  # joint torques (T1, T2)
        np.testing.assert_allclose(lc.torques_from_leg_force(q[1], *f, L), [T[0] - T[1], T[1]], atol=1e-9)


def test_erratum_E1_forward_is_positive_v_ly():
    """At the paper's posture, a hip moving forward (+x) has v_ly > 0; the paper's eq 8 sign gives < 0."""
    theta1, theta2 = 1.8, 0.4
    d = -1.0 / (2 * L * math.cos(0.2))  # stance-1.0 start rates: hip forward at 1 m/s
    vx, vy = lc.hip_velocity_world_mps(theta1, theta2, d, d, L)
    assert vx > 0.9
    assert lc.leg_velocity_mps(theta2, d, d, L)[1] == pytest.approx(1.0)
    paper_eq8 = L * math.cos(0.2) * (d + d)
    assert paper_eq8 == pytest.approx(-1.0)


def test_posture_from_leg_inverts_length_and_angle():
    for lm in (0.3, 0.6, 0.78, 0.799):
        for alpha in (1.2, 1.5708, 2.0):
            t1, t2 = lc.posture_from_leg(lm, alpha, L)
            assert t2 > 0
            assert lc.leg_length_m(t2, L) == pytest.approx(lm, abs=1e-12)
            assert lc.leg_angle_rad(t1, t2) == pytest.approx(alpha, abs=1e-12)
    with pytest.raises(ValueError, match="reaches only"):
        lc.posture_from_leg(0.81, 1.5, L)


@pytest.mark.parametrize("theta2", [0.0, 1e-9, -1e-8, math.pi])
def test_singular_postures_raise_instead_of_nan(theta2):
    with pytest.raises(lc.SingularPostureError, match="singular"):
        lc.joint_rates_from_leg_velocity(theta2, 0.1, 1.0, L)
    with pytest.raises(lc.SingularPostureError):
        lc.leg_force_from_torques(theta2, 10.0, 5.0, L)
    # Forward maps stay defined: at a straight knee no torque makes f_lx and v_lx is zero.
    J = lc.J_leg(theta2, L)
    assert np.all(np.isfinite(J))
    assert abs(np.linalg.det(J)) < 1e-6


def test_det_J_leg_is_minus_l2_sin_theta2():
    for theta2 in np.linspace(0.1, 3.0, 17):
        assert np.linalg.det(lc.J_leg(theta2, L)) == pytest.approx(-(L**2) * math.sin(theta2), abs=1e-12)


_LEG: LegModel | None = None


def _leg() -> LegModel:
    global _LEG
    if _LEG is None:
        _LEG = LegModel.from_params()
    return _LEG
