"""The paper's leg-coordinate PD law (eq 9-12, with erratum E1).

In the leg frame (``x_l`` radial, ``y_l`` tangential forward)::

    f_lx = Kp (lm_ref - lm) + Kdx (v_lx_ref - v_lx)        (eq 9)
    f_ly = Kdy (v_ly_ref - v_ly)                           (eq 10)
    (tau1, tau12) = J_leg^T (f_lx, f_ly)                   (eq 5, 11-12)

``J_leg = [[l s, -l s], [-l c, -l c]]`` with ``s, c = sin, cos(theta2/2)``.
Written out this is the paper's eq (11)-(12) with ``v_ly_ref`` replaced by
``-v_ly_ref`` (E1: the paper's ``y_l`` points backward). The gains come from
pole assignment on ``1/(M s^2)`` with ``M = m0`` (eq 16): ``Kp = M omega^2``,
``Kd = 2 M omega``. No gravity compensation: gravity is a disturbance the PD
rejects (about 4 mm of leg-length and 4 % of speed error for the paper leg).

A reference with planned feed-forward torques (``ReferenceSample.tau_ff_Nm``)
has them added to the PD torques; the paper's constant reference has none.
"""

from __future__ import annotations

import math

import numpy as np

from ..gains import PDGains, pd_gains_from_pole
from ..model import LegModel
from .base import Command, Reference

__all__ = ["LegPDController", "leg_pd_torques"]


def leg_pd_torques(
    theta2_rad: float, dtheta1_radps: float, dtheta12_radps: float, l_m: float, gains: PDGains,
    lm_ref_m: float, v_lx_ref_mps: float, v_ly_ref_mps: float,
) -> tuple[float, float, float, float]:
    """``(tau1, tau12, f_lx, f_ly)`` of the leg-coordinate PD (eq 9-12 with E1), N m and N."""
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    lm = 2.0 * l_m * c
    v_lx = l_m * s * (dtheta1_radps - dtheta12_radps)
    v_ly = -l_m * c * (dtheta1_radps + dtheta12_radps)
    f_lx = gains.Kp_Npm * (lm_ref_m - lm) + gains.Kdx_Nspm * (v_lx_ref_mps - v_lx)
    f_ly = gains.Kdy_Nspm * (v_ly_ref_mps - v_ly)
    tau1 = l_m * (s * f_lx - c * f_ly)
    tau12 = l_m * (-s * f_lx - c * f_ly)
    return tau1, tau12, f_lx, f_ly


class LegPDController:
    """Leg-coordinate PD (eq 9-12): no Jacobian inverse, only ``J_leg^T``.

    Args:
        model: The leg (its ``l`` and ``m0``).
        reference: What to track (leg length, leg-frame velocities).
        omega_radps: Double pole of eq 16 (default 50 rad/s, the paper's).
        gains: Explicit gains instead of ``omega`` (optional).
    """

    def __init__(
        self, model: LegModel, reference: Reference, omega_radps: float = 50.0, gains: PDGains | None = None
    ) -> None:
        self.name = "pd"
        self.l_m = model.params.l_m
        self.reference = reference
        self.gains = gains if gains is not None else pd_gains_from_pole(omega_radps, model.params.m0_kg)
        self._ticks = 0

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Nothing to reset: the law is static (the counters run over the controller's lifetime)."""

    def command(self, t_s: float, q: np.ndarray, v: np.ndarray) -> Command:
        ref = self.reference.sample(t_s)
        d1 = float(v[0])
        d12 = float(v[0] + v[1])
        tau1, tau12, f_lx, f_ly = leg_pd_torques(
            float(q[1]), d1, d12, self.l_m, self.gains, ref.lm_m, ref.v_lx_mps, ref.v_ly_mps
        )
        if ref.tau_ff_Nm is not None:
            tau1 += ref.tau_ff_Nm[0]
            tau12 += ref.tau_ff_Nm[1]
        self._ticks += 1
        return Command(tau1, tau12, info={"f_lx_cmd_N": f_lx, "f_ly_cmd_N": f_ly})

    def stats(self) -> dict[str, float]:
        return {"controller_ticks": self._ticks}
