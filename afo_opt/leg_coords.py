"""Kinematics and statics in the leg frame (paper eq 3-8, with erratum E1).

Pure numpy; angles in radians, lengths in metres, the common link length
``l = l1 = l2``.

- ``thetam = theta2 / 2``; leg length ``lm = 2 l cos(thetam)``; leg angle
  ``alpha = theta1 + thetam`` from ``+x``; leg inclination from the vertical
  ``phi1 = pi/2 - alpha`` (positive with the hip ahead of the ankle, eq 25).
- Leg frame: ``x_l`` radial from the ankle to the hip (lengthening
  positive), ``y_l`` tangential and pointing *forward* (clockwise). Erratum
  E1: the paper's eq 3/8 make ``y_l`` point backward; with ``y_l`` forward,
  ``v_ly = -l cos(thetam) (dtheta1 + dtheta12)``.
- The leg Jacobian ``J_leg`` maps the absolute joint rates
  ``(dtheta1, dtheta12)`` to ``(v_lx, v_ly)``; by virtual work its transpose
  maps leg-frame forces ``(f_lx, f_ly)`` at the hip to the actuator torques
  ``(tau1, tau12)`` (eq 5).

Singular postures: ``det J_leg = -l^2 sin(theta2)`` vanishes at a straight knee
(``thetam = 0``: the leg cannot lengthen, ``v_lx`` is always zero and no
torque produces ``f_lx``) and at ``thetam = pi/2`` (the hip on the ankle,
``lm = 0``). Forward maps are defined everywhere; the inverse maps
(:func:`joint_rates_from_leg_velocity`, :func:`leg_force_from_torques`) raise
:class:`SingularPostureError` within ``SINGULAR_TOL`` of ``sin(theta2) = 0``
rather than return huge or NaN values.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "SINGULAR_TOL",
    "SingularPostureError",
    "leg_length_m",
    "leg_angle_rad",
    "leg_inclination_rad",
    "J_leg",
    "J_leg_dot",
    "leg_velocity_mps",
    "joint_rates_from_leg_velocity",
    "torques_from_leg_force",
    "leg_force_from_torques",
    "hip_position_world_m",
    "hip_velocity_world_mps",
    "posture_from_leg",
    "absolute_rates",
    "relative_rates",
]

#: Smallest ``|sin(theta2)|`` for which the inverse maps are evaluated.
SINGULAR_TOL = 1e-6


class SingularPostureError(ValueError):
    """The leg Jacobian is singular (straight knee or folded leg) at this posture."""


def leg_length_m(theta2_rad: float, l_m: float) -> float:
    """Leg length ``lm = 2 l cos(theta2 / 2)``, ankle to hip, in metres."""
    return 2.0 * l_m * math.cos(0.5 * theta2_rad)


def leg_angle_rad(theta1_rad: float, theta2_rad: float) -> float:
    """Leg angle ``alpha = theta1 + theta2 / 2`` from ``+x``, counter-clockwise, in radians."""
    return theta1_rad + 0.5 * theta2_rad


def leg_inclination_rad(theta1_rad: float, theta2_rad: float) -> float:
    """Leg inclination from the vertical ``phi1 = pi/2 - alpha`` (eq 25), positive with the hip ahead."""
    return 0.5 * math.pi - leg_angle_rad(theta1_rad, theta2_rad)


def absolute_rates(dtheta1_radps: float, dtheta2_radps: float) -> tuple[float, float]:
    """Absolute link rates ``(dtheta1, dtheta12)`` from the joint rates ``(dtheta1, dtheta2)``."""
    return dtheta1_radps, dtheta1_radps + dtheta2_radps


def relative_rates(dtheta1_radps: float, dtheta12_radps: float) -> tuple[float, float]:
    """Joint rates ``(dtheta1, dtheta2)`` from the absolute rates ``(dtheta1, dtheta12)``."""
    return dtheta1_radps, dtheta12_radps - dtheta1_radps


def J_leg(theta2_rad: float, l_m: float) -> np.ndarray:
    """Leg Jacobian ``[[l s, -l s], [-l c, -l c]]`` (eq 5 with E1), ``s, c = sin, cos(thetam)``.

    ``(v_lx, v_ly) = J_leg @ (dtheta1, dtheta12)`` in m/s and
    ``(tau1, tau12) = J_leg.T @ (f_lx, f_ly)`` in N m.
    """
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    return np.array([[l_m * s, -l_m * s], [-l_m * c, -l_m * c]])


def J_leg_dot(theta2_rad: float, dtheta1_radps: float, dtheta12_radps: float, l_m: float) -> np.ndarray:
    """Time derivative of :func:`J_leg`, with ``dthetam = (dtheta12 - dtheta1) / 2``."""
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    dthetam = 0.5 * (dtheta12_radps - dtheta1_radps)
    return dthetam * np.array([[l_m * c, -l_m * c], [l_m * s, l_m * s]])


def leg_velocity_mps(
    theta2_rad: float, dtheta1_radps: float, dtheta12_radps: float, l_m: float
) -> tuple[float, float]:
    """Hip velocity in the leg frame ``(v_lx, v_ly)`` (eq 7-8 with E1), in m/s.

    ``v_lx = l sin(thetam) (dtheta1 - dtheta12)`` is the leg's lengthening rate
    and ``v_ly = -l cos(thetam) (dtheta1 + dtheta12)`` the forward tangential
    speed of the hip.
    """
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    return l_m * s * (dtheta1_radps - dtheta12_radps), -l_m * c * (dtheta1_radps + dtheta12_radps)


def _check_regular(theta2_rad: float) -> None:
    if abs(math.sin(theta2_rad)) < SINGULAR_TOL or not math.isfinite(theta2_rad):
        raise SingularPostureError(
            f"theta2 = {theta2_rad!r} rad: the leg Jacobian is singular (straight knee or folded leg)"
        )


def joint_rates_from_leg_velocity(
    theta2_rad: float, v_lx_mps: float, v_ly_mps: float, l_m: float
) -> tuple[float, float]:
    """Absolute rates ``(dtheta1, dtheta12)`` that give the leg-frame velocity (eq 4 with E1).

    Raises:
        SingularPostureError: if ``|sin(theta2)| < SINGULAR_TOL``.
    """
    _check_regular(theta2_rad)
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    a = v_lx_mps / (l_m * s)  # = dtheta1 - dtheta12
    b = -v_ly_mps / (l_m * c)  # = dtheta1 + dtheta12
    return 0.5 * (a + b), 0.5 * (b - a)


def torques_from_leg_force(theta2_rad: float, f_lx_N: float, f_ly_N: float, l_m: float) -> tuple[float, float]:
    """Actuator torques ``(tau1, tau12) = J_leg^T (f_lx, f_ly)`` (eq 5 with E1), in N m."""
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    return l_m * (s * f_lx_N - c * f_ly_N), l_m * (-s * f_lx_N - c * f_ly_N)


def leg_force_from_torques(theta2_rad: float, tau1_Nm: float, tau12_Nm: float, l_m: float) -> tuple[float, float]:
    """Leg-frame force ``(f_lx, f_ly)`` at the hip equivalent to ``(tau1, tau12)`` (eq 6 with E1), in N.

    ``f_lx`` comes from the difference mode ``tau1 - tau12`` and ``f_ly`` from
    the sum mode ``tau1 + tau12``, as the paper notes.

    Raises:
        SingularPostureError: if ``|sin(theta2)| < SINGULAR_TOL``.
    """
    _check_regular(theta2_rad)
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    return (tau1_Nm - tau12_Nm) / (2.0 * l_m * s), -(tau1_Nm + tau12_Nm) / (2.0 * l_m * c)


def hip_position_world_m(theta1_rad: float, theta2_rad: float, l_m: float) -> tuple[float, float]:
    """Hip position ``(x, y)`` relative to the stance ankle, world frame, in metres."""
    theta12 = theta1_rad + theta2_rad
    return l_m * (math.cos(theta1_rad) + math.cos(theta12)), l_m * (math.sin(theta1_rad) + math.sin(theta12))


def hip_velocity_world_mps(
    theta1_rad: float, theta2_rad: float, dtheta1_radps: float, dtheta12_radps: float, l_m: float
) -> tuple[float, float]:
    """Hip velocity ``(dx, dy)`` in the world frame, in m/s."""
    theta12 = theta1_rad + theta2_rad
    return (
        -l_m * (math.sin(theta1_rad) * dtheta1_radps + math.sin(theta12) * dtheta12_radps),
        l_m * (math.cos(theta1_rad) * dtheta1_radps + math.cos(theta12) * dtheta12_radps),
    )


def posture_from_leg(lm_m: float, alpha_rad: float, l_m: float) -> tuple[float, float]:
    """Joint angles ``(theta1, theta2)`` for leg length ``lm`` and leg angle ``alpha``.

    Picks the knee-forward branch (``theta2 > 0``, the paper's).

    Raises:
        ValueError: if ``lm`` is not in ``(0, 2 l]``.
    """
    if not 0.0 < lm_m <= 2.0 * l_m:
        raise ValueError(f"lm = {lm_m!r} m: a leg of links {l_m!r} m reaches only (0, {2 * l_m!r}] m")
    theta2 = 2.0 * math.acos(min(1.0, lm_m / (2.0 * l_m)))
    return alpha_rad - 0.5 * theta2, theta2
