"""Section V: the inverted-pendulum step-to-step model and the leg-change maps (eq 17-28).

Pure math. The pendulum state is ``(phi1, dphi1)``: the leg inclination from
the vertical (rad, positive with the hip ahead of the foot) and its rate
(rad/s). ``b = sqrt(g / (r + l))`` with ``r`` the foot-to-waist length and
``l`` the waist-to-upper-body-COM length (``l = 0`` for the Mono-Bi leg).

Step map (eq 18, with E3 for the continuous model eq 17): with
``phi_D[k]`` the state at the *end* of step ``k`` (just before the leg
change), ``phi_D[k+1] = A phi_D[k] - B u_D[k]`` where ``u_D`` is the angle
between the legs at touch-down.

Foot placement (eq 19 with erratum E5): the feedback acts on deviations from
the periodic gait's fixed point ``(phi_r / 2, dphi_star)`` with ``u_D = phi_r``
there::

    u_D = phi_r + h1 (phi_end - phi_r / 2) + h2 (dphi_end - dphi_star)

Leg change (eq 21-24 with E4): the hip's position and velocity are continuous;
the new leg's length keeps the hip height (eq 22) and the velocity is
re-expressed in the new leg's polar frame (eq 23-24).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .gains import StepGains
from .leg_coords import SingularPostureError

__all__ = [
    "PendulumState",
    "pendulum_rate_radps",
    "step_matrices",
    "fixed_point",
    "foot_placement_rad",
    "leg_change",
    "pendulum_from_leg",
    "leg_from_pendulum",
]


@dataclass(frozen=True)
class PendulumState:
    """Polar state of the hip about the stance foot.

    Attributes:
        r_m: Foot-to-hip length ``r``, in metres.
        phi1_rad: Leg inclination from the vertical, positive with the hip ahead, in radians.
        dr_mps: Lengthening rate ``dr/dt``, in m/s.
        dphi1_radps: Inclination rate, in rad/s.
    """

    r_m: float
    phi1_rad: float
    dr_mps: float
    dphi1_radps: float

    def hip_relative_m(self) -> tuple[float, float]:
        """Hip position ``(x, y)`` relative to the stance foot, world frame, in metres."""
        return self.r_m * math.sin(self.phi1_rad), self.r_m * math.cos(self.phi1_rad)

    def hip_velocity_mps(self) -> tuple[float, float]:
        """Hip velocity ``(dx, dy)`` in the world frame, in m/s."""
        s, c = math.sin(self.phi1_rad), math.cos(self.phi1_rad)
        return (
            self.dr_mps * s + self.r_m * self.dphi1_radps * c,
            self.dr_mps * c - self.r_m * self.dphi1_radps * s,
        )


def pendulum_rate_radps(g_mps2: float, r_m: float, l_m: float = 0.0) -> float:
    """``b = sqrt(g / (r + l))`` of eq 17-18, in 1/s."""
    if r_m + l_m <= 0.0 or g_mps2 <= 0.0:
        raise ValueError(f"b needs g > 0 and r + l > 0, got g={g_mps2!r}, r+l={r_m + l_m!r}")
    return math.sqrt(g_mps2 / (r_m + l_m))


def step_matrices(b_radps: float, T_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the step map (eq 18): ``phi_D[k+1] = A phi_D[k] - B u_D[k]``."""
    ch, sh = math.cosh(b_radps * T_s), math.sinh(b_radps * T_s)
    A = np.array([[ch, sh / b_radps], [b_radps * sh, ch]])
    return A, np.array([ch, b_radps * sh])


def fixed_point(phi_r_rad: float, b_radps: float, T_s: float) -> tuple[float, float]:
    """End-of-step state ``(phi_r / 2, dphi_star)`` of the symmetric periodic gait (E5).

    The step starts at ``-phi_r / 2`` and ends at ``+phi_r / 2`` with the same
    rate: ``dphi_star = b phi_r sinh(bT) / (2 (cosh(bT) - 1))``.
    """
    ch, sh = math.cosh(b_radps * T_s), math.sinh(b_radps * T_s)
    return 0.5 * phi_r_rad, b_radps * phi_r_rad * sh / (2.0 * (ch - 1.0))


def foot_placement_rad(
    phi_end_rad: float, dphi_end_radps: float, phi_r_rad: float, dphi_star_radps: float, gains: StepGains
) -> float:
    """Inter-leg angle ``u_D`` at touch-down (eq 19 in the deviation form of E5), in radians."""
    return phi_r_rad + gains.h1 * (phi_end_rad - 0.5 * phi_r_rad) + gains.h2 * (dphi_end_radps - dphi_star_radps)


def leg_change(end: PendulumState, u_D_rad: float) -> PendulumState:
    """State on the new stance leg from the state at the end of the old one (eq 21-24, E4)."""
    phi_st = end.phi1_rad - u_D_rad
    cos_st = math.cos(phi_st)
    if cos_st <= 0.0:
        raise ValueError(f"leg change: new leg inclination {phi_st!r} rad is not above the ground")
    r_st = end.r_m * math.cos(end.phi1_rad) / cos_st
    su, cu = math.sin(u_D_rad), math.cos(u_D_rad)
    dphi_st = (end.dr_mps * su + end.r_m * end.dphi1_radps * cu) / r_st
    dr_st = end.dr_mps * cu - end.r_m * end.dphi1_radps * su
    return PendulumState(r_m=r_st, phi1_rad=phi_st, dr_mps=dr_st, dphi1_radps=dphi_st)


def pendulum_from_leg(
    theta1_rad: float, theta2_rad: float, dtheta1_radps: float, dtheta2_radps: float, l_m: float
) -> PendulumState:
    """Pendulum state from the Mono-Bi state (eq 25-28).

    ``phi1 = pi/2 - theta1 - thetam``, ``r = lm``,
    ``dphi1 = -dtheta1 - dthetam`` and ``dr = v_lx = -l sin(thetam) dtheta2``.
    """
    thetam = 0.5 * theta2_rad
    dthetam = 0.5 * dtheta2_radps
    return PendulumState(
        r_m=2.0 * l_m * math.cos(thetam),
        phi1_rad=0.5 * math.pi - theta1_rad - thetam,
        dr_mps=-2.0 * l_m * math.sin(thetam) * dthetam,
        dphi1_radps=-dtheta1_radps - dthetam,
    )


def leg_from_pendulum(state: PendulumState, l_m: float) -> tuple[float, float, float, float]:
    """Mono-Bi state ``(theta1, theta2, dtheta1, dtheta2)`` from a pendulum state (eq 25-28 inverted).

    Picks the knee-forward branch ``theta2 > 0``.

    Raises:
        ValueError: if the leg cannot reach ``r`` (``r >= 2 l`` or ``r <= 0``).
        SingularPostureError: if the knee would be straight (no finite ``dtheta2`` gives ``dr``).
    """
    if not 0.0 < state.r_m < 2.0 * l_m:
        raise ValueError(f"leg change: the new leg would need length {state.r_m!r} m, reach is {2 * l_m!r} m")
    thetam = math.acos(state.r_m / (2.0 * l_m))
    s = math.sin(thetam)
    if s < 1e-9:
        raise SingularPostureError("leg change: straight knee on the new leg")
    dthetam = -state.dr_mps / (2.0 * l_m * s)
    alpha = 0.5 * math.pi - state.phi1_rad
    dalpha = -state.dphi1_radps
    return alpha - thetam, 2.0 * thetam, dalpha - dthetam, 2.0 * dthetam
