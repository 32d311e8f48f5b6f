"""The Pinocchio model of the Mono-Bi leg: the one source of dynamics.

Configuration ``q = (theta1, theta2)`` (absolute shank angle, knee angle
relative to the shank, rad), velocity ``v = (dtheta1, dtheta2)`` (rad/s).
The generalized forces conjugate to ``q`` are the joint torques
``(T1, T2)`` of eq 1-2; see :mod:`afo_opt.params` for the actuation map.

Both joints are revolute about ``z``; each link lies along its joint frame's
``x`` axis; gravity is ``-g`` along ``y``. The hip ``P`` carries the upper
body's point mass and the operational frame ``"hip"``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .params import S_ACT, LegParameters, ParameterError

__all__ = [
    "HIP_FRAME",
    "LegModel",
    "build_model",
    "model_to_urdf",
    "load_urdf",
]

HIP_FRAME = "hip"


def _link_inertia(mass_kg: float, length_m: float, com_frac: float, I_com_kgm2: float) -> pin.Inertia:
    """Planar link inertia about its joint, with ``I_com`` about the link's own centre of mass."""
    lever = np.array([com_frac * length_m, 0.0, 0.0])
    # Only the z inertia matters in the plane; keep x, y tiny but positive so
    # that the inertia stays physically valid for URDF export.
    rot = np.diag([1e-6, I_com_kgm2, I_com_kgm2])
    return pin.Inertia(mass_kg, lever, rot)


def build_model(params: LegParameters) -> pin.Model:
    """Pinocchio model of the leg from its parameters (Table I by default)."""
    model = pin.Model()
    model.name = "mono_bi_leg"
    model.gravity = pin.Motion(np.array([0.0, -params.g_mps2, 0.0]), np.zeros(3))

    ankle = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "ankle")
    model.appendBodyToJoint(
        ankle, _link_inertia(params.m1_kg, params.l1_m, params.com1_frac, params.I1_kgm2), pin.SE3.Identity()
    )
    knee_placement = pin.SE3(np.eye(3), np.array([params.l1_m, 0.0, 0.0]))
    knee = model.addJoint(ankle, pin.JointModelRZ(), knee_placement, "knee")
    model.appendBodyToJoint(
        knee, _link_inertia(params.m2_kg, params.l2_m, params.com2_frac, params.I2_kgm2), pin.SE3.Identity()
    )
    hip_placement = pin.SE3(np.eye(3), np.array([params.l2_m, 0.0, 0.0]))
    # The upper body: a point mass (no rotational inertia) at the hip.
    model.appendBodyToJoint(knee, pin.Inertia(params.m0_kg, np.zeros(3), np.zeros((3, 3))), hip_placement)
    model.addFrame(pin.Frame(HIP_FRAME, knee, hip_placement, pin.FrameType.OP_FRAME))
    return model


@dataclass(frozen=True)
class LegModel:
    """The leg's Pinocchio model with its data, and dynamics in the actuator space.

    A thin wrapper: every quantity comes from Pinocchio. Not thread-safe (it
    owns one ``pin.Data``); make one per thread or process.

    Attributes:
        params: The parameters the model was built from.
        model: The Pinocchio model.
        data: Pinocchio work data for ``model``.
        hip_frame_id: Index of the frame at the hip ``P``.
    """

    params: LegParameters
    model: pin.Model
    data: pin.Data
    hip_frame_id: int

    @classmethod
    def from_params(cls, params: LegParameters | None = None) -> "LegModel":
        params = params or LegParameters()
        model = build_model(params)
        return cls(params, model, model.createData(), model.getFrameId(HIP_FRAME))

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix ``M(q)`` (2x2, kg m^2)."""
        M = pin.crba(self.model, self.data, np.asarray(q, dtype=float))
        return np.triu(M) + np.triu(M, 1).T

    def bias_forces(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Coriolis, centrifugal and gravity torques ``h(q, v)`` (N m), so ``M ddq + h = T``."""
        return pin.nonLinearEffects(self.model, self.data, np.asarray(q, float), np.asarray(v, float)).copy()

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques ``g(q)`` (N m), the static part of :meth:`bias_forces`."""
        return pin.computeGeneralizedGravity(self.model, self.data, np.asarray(q, float)).copy()

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau_act_Nm: np.ndarray) -> np.ndarray:
        """Joint accelerations (rad/s^2) under actuator torques ``(tau1, tau12)`` (N m), by ABA."""
        T = S_ACT @ np.asarray(tau_act_Nm, dtype=float)
        return pin.aba(self.model, self.data, np.asarray(q, float), np.asarray(v, float), T).copy()

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Joint torques ``(T1, T2)`` (N m) that produce accelerations ``a``, by RNEA."""
        return pin.rnea(self.model, self.data, np.asarray(q, float), np.asarray(v, float), np.asarray(a, float)).copy()

    def hip_position_m(self, q: np.ndarray) -> np.ndarray:
        """World position ``(x, y)`` of the hip ``P`` relative to the ankle, in metres."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        return pin.updateFramePlacement(self.model, self.data, self.hip_frame_id).translation[:2].copy()

    def hip_jacobian(self, q: np.ndarray) -> np.ndarray:
        """World-frame linear Jacobian of the hip (2x2): ``(dx, dy) = J (dtheta1, dtheta2)``."""
        J = pin.computeFrameJacobian(
            self.model, self.data, np.asarray(q, float), self.hip_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return J[:2, :].copy()

    def ground_reaction_N(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Force ``(grf_x, grf_y)`` of the ground on the leg at the ankle, world frame, in newtons.

        The ankle is a pin joint fixed to the ground, so the force it must
        transmit is the rate of change of the whole leg's linear momentum minus
        gravity: ``F = d/dt p - m g`` (independent of the torques, which are
        internal to the leg-ground pair only through this force).
        """
        q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
        pin.forwardKinematics(self.model, self.data, q, v, a)
        # RNEA's force at the root joint is the force the parent (ground) exerts on the subtree.
        pin.rnea(self.model, self.data, q, v, a)
        f_local = self.data.f[1]  # spatial force at joint 1, in joint 1's frame
        oMi = self.data.oMi[1]
        f_world = oMi.rotation @ f_local.linear
        return f_world[:2].copy()


def model_to_urdf(params: LegParameters) -> str:
    """The same leg as a URDF document (text), loadable by :func:`load_urdf`."""

    def link(name: str, mass: float, com_x: float, izz: float) -> str:
        return (
            f'  <link name="{name}">\n    <inertial>\n      <origin xyz="{com_x!r} 0 0" rpy="0 0 0"/>\n'
            f'      <mass value="{mass!r}"/>\n'
            f'      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="{izz!r}" iyz="0" izz="{izz!r}"/>\n'
            "    </inertial>\n  </link>\n"
        )

    p = params
    return (
        '<?xml version="1.0"?>\n<robot name="mono_bi_leg">\n'
        '  <link name="ground"/>\n'
        + link("shank", p.m1_kg, p.com1_frac * p.l1_m, p.I1_kgm2)
        + link("thigh", p.m2_kg, p.com2_frac * p.l2_m, p.I2_kgm2)
        + link("upper_body", p.m0_kg, 0.0, 0.0)
        + '  <joint name="ankle" type="revolute">\n    <parent link="ground"/>\n    <child link="shank"/>\n'
        '    <origin xyz="0 0 0" rpy="0 0 0"/>\n    <axis xyz="0 0 1"/>\n'
        '    <limit lower="-6.3" upper="6.3" effort="1000" velocity="100"/>\n  </joint>\n'
        '  <joint name="knee" type="revolute">\n    <parent link="shank"/>\n    <child link="thigh"/>\n'
        f'    <origin xyz="{p.l1_m!r} 0 0" rpy="0 0 0"/>\n    <axis xyz="0 0 1"/>\n'
        '    <limit lower="-6.3" upper="6.3" effort="1000" velocity="100"/>\n  </joint>\n'
        f'  <joint name="{HIP_FRAME}" type="fixed">\n    <parent link="thigh"/>\n    <child link="upper_body"/>\n'
        f'    <origin xyz="{p.l2_m!r} 0 0" rpy="0 0 0"/>\n  </joint>\n'
        "</robot>\n"
    )


def load_urdf(path: str | Path, g_mps2: float = 9.8) -> pin.Model:
    """Load a user's URDF of the same structure (two revolute z joints, a ``hip`` frame).

    Gravity is set along ``-y`` (URDF has no gravity). A file of another
    structure is a :class:`ParameterError` naming what is missing.
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"{path}: no such URDF file")
    model = pin.buildModelFromUrdf(str(path))
    if model.nq != 2 or model.nv != 2:
        raise ParameterError(f"{path}: expected 2 revolute joints (ankle, knee), found nq={model.nq}")
    if not model.existFrame(HIP_FRAME):
        raise ParameterError(f"{path}: no frame named '{HIP_FRAME}' at the hip")
    model.gravity = pin.Motion(np.array([0.0, -g_mps2, 0.0]), np.zeros(3))
    return model
