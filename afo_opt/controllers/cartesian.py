"""The conventional counterpart: a world-frame PD on the hip mapped by the ordinary joint Jacobian.

::

    p = hip position (world, from the ankle), r = |p|, e_r = p / r,
    e_t = (e_r_y, -e_r_x)                        (tangential, forward)
    F = Kp (lm_ref - r) e_r + Kd (v_ref_world - dp/dt)      (world frame, N)
    (T1, T2) = J_hip(q)^T F                      (Pinocchio frame Jacobian)
    (tau1, tau12) = (T1 - T2, T2)                (reported Mono-Bi equivalents)

How it differs from the leg-coordinate law (:mod:`afo_opt.controllers.pd`):

- It works in the world frame with the manipulator's joint Jacobian
  ``J_hip`` (position kinematics and a Jacobian per tick), and commands the
  joint torques ``(T1, T2)`` directly, i.e. it assumes a monoarticular knee
  actuator; its ``(tau1, tau12)`` are the exact equivalents (the Mono-Bi map
  is square), given for comparison only.
- ``velocity_reference="horizontal"`` (default, the conventional choice):
  the hip is asked to move horizontally at the walking speed,
  ``v_ref_world = (v_ly_ref, 0)``. On a stance of constant leg length the hip
  moves on a circle, so this reference conflicts with the leg-length term:
  the vertical velocity error (up to ``v sin(phi)``) loads the leg and costs
  leg-length accuracy; the leg-coordinate law has no such conflict because
  its reference is tangential by construction.
- ``velocity_reference="tangential"``: ``v_ref_world = v_ly_ref e_t +
  v_lx_ref e_r``. This is the leg-coordinate PD re-expressed in the world
  frame and gives the same torques to round-off (``J_hip = R(alpha) J_leg
  S^T``): the paper's claim for its law is then the simpler computation
  (``J_leg^T`` only, no world kinematics), not different physics. Tests use
  it as an independent check of the leg-frame statics.
"""

from __future__ import annotations

import math

import numpy as np

from ..gains import PDGains, pd_gains_from_pole
from ..model import LegModel
from ..params import actuators_from_joint_torques
from .base import Command, Reference

__all__ = ["CartesianPDController"]


class CartesianPDController:
    """World-frame hip PD through the joint Jacobian (see the module docstring).

    Args:
        model: The leg (Pinocchio kinematics).
        reference: Leg length and leg-frame speed references.
        omega_radps: Pole of eq 16 (same gains as the leg-coordinate law).
        velocity_reference: ``"horizontal"`` or ``"tangential"``.
        gains: Explicit gains instead of ``omega``.
    """

    #: Commands joint torques (T1, T2) directly: limits and work are per joint motor.
    actuation = "joint"

    def __init__(
        self, model: LegModel, reference: Reference, omega_radps: float = 50.0,
        velocity_reference: str = "horizontal", gains: PDGains | None = None,
    ) -> None:
        if velocity_reference not in ("horizontal", "tangential"):
            raise ValueError(f"velocity_reference: 'horizontal' or 'tangential', got {velocity_reference!r}")
        self.name = "cartesian"
        self.model = model
        self.reference = reference
        self.velocity_reference = velocity_reference
        self.gains = gains if gains is not None else pd_gains_from_pole(omega_radps, model.params.m0_kg)
        self._ticks = 0

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Static law: nothing to reset."""

    def command(self, t_s: float, q: np.ndarray, v: np.ndarray) -> Command:
        ref = self.reference.sample(t_s)
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        p = self.model.hip_position_m(q)
        J = self.model.hip_jacobian(q)
        dp = J @ v
        r = math.hypot(p[0], p[1])
        e_r = p / r
        e_t = np.array([e_r[1], -e_r[0]])
        if self.velocity_reference == "horizontal":
            v_ref = np.array([ref.v_ly_mps, 0.0])
        else:
            v_ref = ref.v_ly_mps * e_t + ref.v_lx_mps * e_r
        F = self.gains.Kp_Npm * (ref.lm_m - r) * e_r + self.gains.Kdy_Nspm * (v_ref - dp)
        T = J.T @ F
        tau1, tau12 = actuators_from_joint_torques(T[0], T[1])
        self._ticks += 1
        return Command(float(tau1), float(tau12), info={"F_x_cmd_N": float(F[0]), "F_y_cmd_N": float(F[1])})

    def stats(self) -> dict[str, float]:
        return {"controller_ticks": self._ticks}
