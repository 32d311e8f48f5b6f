"""The leg's Pinocchio model transcribed to CasADi SX symbols (option (b) of issue 4).

PyPI's ``pin`` has no ``pinocchio.casadi``, so the planner gets its dynamics by
running the recursive Newton-Euler algorithm (RNEA) symbolically over the
Pinocchio model's *own* data: ``model.parents``, ``model.jointPlacements``,
``model.inertias`` (their 6x6 spatial matrices), each joint's axis and
``model.gravity``. Nothing is copied from :class:`~afo_opt.params.LegParameters`:
change the Pinocchio model (another mass, a URDF) and the planner follows.

Spatial algebra follows Pinocchio's conventions (motion ``(v, w)``, force
``(f, n)``, linear part first; ``liMi = jointPlacement * joint(q)``; the
universe accelerates at ``-gravity``). From RNEA we get

- inverse dynamics ``T = rnea(q, v, a)`` (joint torques),
- the mass matrix column by column ``M e_j = rnea(q, 0, e_j)`` without gravity
  (the CRBA result), the bias ``h = rnea(q, v, 0)``, and forward dynamics
  ``a = M^-1 (T - h)`` (the ABA result),
- the ground reaction at the ankle, ``F = dp/dt - m g``: the spatial force the
  universe transmits to the root joint, rotated to the world frame (as
  :meth:`afo_opt.model.LegModel.ground_reaction_N`).

``tests/test_dynamics_casadi.py`` checks all of them against ``pin.aba``,
``pin.rnea``, ``pin.crba`` and :class:`~afo_opt.model.LegModel` at seeded
random states to 1e-9.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

from .model import HIP_FRAME, LegModel
from .params import S_ACT

__all__ = ["CasadiLegDynamics", "rnea_sx", "joint_axis"]


def joint_axis(joint: pin.JointModel) -> np.ndarray:
    """Unit rotation axis (in the joint frame) of a revolute joint of the model.

    Raises:
        NotImplementedError: for joints other than revolute (RX, RY, RZ, unaligned).
    """
    name = joint.shortname()
    fixed = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}
    if name in fixed:
        return np.array(fixed[name])
    if name == "JointModelRevoluteUnaligned":
        axis = np.asarray(joint.axis, dtype=float).reshape(3)
        return axis / np.linalg.norm(axis)
    raise NotImplementedError(f"dynamics_casadi: joint type {name} is not supported (revolute joints only)")


def _skew(w):
    return ca.vertcat(
        ca.horzcat(0, -w[2], w[1]),
        ca.horzcat(w[2], 0, -w[0]),
        ca.horzcat(-w[1], w[0], 0),
    )


def _rot_axis(axis: np.ndarray, angle):
    """Rodrigues: rotation by ``angle`` about the unit ``axis`` (symbolic angle, numeric axis)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    c, s = ca.cos(angle), ca.sin(angle)
    # Exact zeros of a coordinate axis stay structural zeros (smaller expressions).
    return ca.DM(np.eye(3)) + s * ca.DM(K) + (1 - c) * ca.DM(K @ K)


class _SE3:
    """A rigid transform ``(R, p)`` acting on spatial motions and forces (Pinocchio's convention)."""

    def __init__(self, R, p):
        self.R, self.p = R, p

    def __mul__(self, other: "_SE3") -> "_SE3":
        return _SE3(ca.mtimes(self.R, other.R), self.p + ca.mtimes(self.R, other.p))

    def act_inv_motion(self, m):
        lin, ang = m[:3], m[3:]
        return ca.vertcat(ca.mtimes(self.R.T, lin - ca.cross(self.p, ang)), ca.mtimes(self.R.T, ang))

    def act_force(self, f):
        lin, ang = ca.mtimes(self.R, f[:3]), ca.mtimes(self.R, f[3:])
        return ca.vertcat(lin, ang + ca.cross(self.p, lin))


def _cross_motion(v, m):
    w, vl = v[3:], v[:3]
    return ca.vertcat(ca.cross(w, m[:3]) + ca.cross(vl, m[3:]), ca.cross(w, m[3:]))


def _cross_force(v, f):
    w, vl = v[3:], v[:3]
    return ca.vertcat(ca.cross(w, f[:3]), ca.cross(w, f[3:]) + ca.cross(vl, f[:3]))


def rnea_sx(model: pin.Model, q, v, a, with_gravity: bool = True):
    """Symbolic RNEA over a Pinocchio model of revolute joints.

    Args:
        model: The Pinocchio model (its placements, inertias, parents, axes, gravity).
        q, v, a: CasADi column vectors of size ``model.nv``.
        with_gravity: Include ``model.gravity`` (False gives ``M a + C v``).

    Returns:
        ``(tau, joint_frames, forces)``: the joint torques (nv x 1), the world
        placement ``oMi`` of every joint and the spatial force ``f_i`` each
        joint transmits to its subtree, in that joint's frame.
    """
    if model.nq != model.nv:
        raise NotImplementedError("dynamics_casadi: only models with nq == nv (revolute joints)")
    nj = model.njoints
    g = np.asarray(model.gravity.vector, dtype=float)
    a0 = ca.DM(-g) if with_gravity else ca.DM.zeros(6)
    oM = [_SE3(ca.DM(np.eye(3)), ca.DM.zeros(3))]
    vel = [ca.DM.zeros(6)]
    acc = [a0]
    liM: list[_SE3 | None] = [None]
    S: list[ca.DM | None] = [None]
    f: list = [ca.DM.zeros(6)]
    for i in range(1, nj):
        axis = joint_axis(model.joints[i])
        iv = model.idx_vs[i]
        parent = model.parents[i]
        place = model.jointPlacements[i]
        Mj = _SE3(_rot_axis(axis, q[iv]), ca.DM.zeros(3))
        Mi = _SE3(ca.DM(place.rotation), ca.DM(place.translation)) * Mj
        Si = ca.DM(np.concatenate([np.zeros(3), axis]))
        vi = Mi.act_inv_motion(vel[parent]) + Si * v[iv]
        ai = Mi.act_inv_motion(acc[parent]) + Si * a[iv] + _cross_motion(vi, Si * v[iv])
        I6 = ca.DM(np.asarray(model.inertias[i].matrix(), dtype=float))
        fi = ca.mtimes(I6, ai) + _cross_force(vi, ca.mtimes(I6, vi))
        liM.append(Mi)
        oM.append(oM[parent] * Mi)
        vel.append(vi)
        acc.append(ai)
        S.append(Si)
        f.append(fi)
    tau = [None] * model.nv
    for i in range(nj - 1, 0, -1):
        tau[model.idx_vs[i]] = ca.dot(S[i], f[i])
        parent = model.parents[i]
        if parent > 0:
            f[parent] = f[parent] + liM[i].act_force(f[i])
    return ca.vertcat(*tau), oM, f


@dataclass(frozen=True)
class CasadiLegDynamics:
    """CasADi functions of the leg's dynamics, all derived from one Pinocchio model.

    Every attribute is a ``casadi.Function`` built from SX expressions, so it can
    be called on SX, MX or numbers. ``q = (theta1, theta2)``, ``v = (dtheta1,
    dtheta2)``, joint torques ``T = (T1, T2)``, actuator torques ``tau_act =
    (tau1, tau12)`` with ``T = S_ACT tau_act`` (eq 1-2, ``tau2 = 0``).

    Attributes:
        nv: Number of joints (2 for the Mono-Bi leg).
        forward_dynamics: ``(q, v, T) -> a`` (ABA equivalent).
        forward_dynamics_act: ``(q, v, tau_act) -> a``.
        inverse_dynamics: ``(q, v, a) -> T`` (RNEA).
        mass_matrix: ``q -> M`` (CRBA equivalent, symmetric).
        bias_forces: ``(q, v) -> h`` (``nonLinearEffects``).
        ground_reaction: ``(q, v, a) -> (grf_x, grf_y)``, world frame, N.
        hip_position: ``q -> (x, y)`` of the hip frame, world, m.
        hip_velocity: ``(q, v) -> (dx, dy)``, world, m/s.
    """

    nv: int
    forward_dynamics: ca.Function
    forward_dynamics_act: ca.Function
    inverse_dynamics: ca.Function
    mass_matrix: ca.Function
    bias_forces: ca.Function
    ground_reaction: ca.Function
    hip_position: ca.Function
    hip_velocity: ca.Function

    @classmethod
    def from_model(cls, leg: LegModel | pin.Model, hip_frame: str = HIP_FRAME) -> "CasadiLegDynamics":
        model = leg.model if isinstance(leg, LegModel) else leg
        nv = model.nv
        q, v, a, T = (ca.SX.sym(n, nv) for n in ("q", "v", "a", "T"))
        zero = ca.SX.zeros(nv)
        tau_id, oM, forces = rnea_sx(model, q, v, a)
        h, _, _ = rnea_sx(model, q, v, zero)
        cols = []
        for j in range(nv):
            e = ca.DM.zeros(nv)
            e[j] = 1.0
            cols.append(rnea_sx(model, q, zero, e, with_gravity=False)[0])
        M = ca.horzcat(*cols)
        M = 0.5 * (M + M.T)
        if nv == 2:
            # Closed-form 2x2 inverse: fewer operations than the symbolic QR of ca.solve.
            b = T - h
            det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
            acc = ca.vertcat(M[1, 1] * b[0] - M[0, 1] * b[1], M[0, 0] * b[1] - M[1, 0] * b[0]) / det
        else:
            acc = ca.solve(M, T - h)
        # Ground reaction: the force the universe transmits to each root joint's subtree, in the world.
        grf = ca.SX.zeros(3)
        for i in range(1, model.njoints):
            if model.parents[i] == 0:
                grf += ca.mtimes(oM[i].R, forces[i][:3])
        fid = model.getFrameId(hip_frame)
        frame = model.frames[fid]
        jp = frame.parentJoint if hasattr(frame, "parentJoint") else frame.parent
        hip = oM[jp].p + ca.mtimes(oM[jp].R, ca.DM(frame.placement.translation))
        hip_xy = hip[:2]
        hip_vel = ca.mtimes(ca.jacobian(hip_xy, q), v)
        tau_act = ca.SX.sym("tau_act", 2)
        S = ca.DM(S_ACT)
        fd = ca.Function("forward_dynamics", [q, v, T], [acc], ["q", "v", "T"], ["a"])
        return cls(
            nv=nv,
            forward_dynamics=fd,
            forward_dynamics_act=ca.Function(
                "forward_dynamics_act", [q, v, tau_act], [fd(q, v, ca.mtimes(S, tau_act))], ["q", "v", "tau_act"], ["a"]
            ),
            inverse_dynamics=ca.Function("inverse_dynamics", [q, v, a], [tau_id], ["q", "v", "a"], ["T"]),
            mass_matrix=ca.Function("mass_matrix", [q], [M], ["q"], ["M"]),
            bias_forces=ca.Function("bias_forces", [q, v], [h], ["q", "v"], ["h"]),
            ground_reaction=ca.Function("ground_reaction", [q, v, a], [grf[:2]], ["q", "v", "a"], ["grf"]),
            hip_position=ca.Function("hip_position", [q], [hip_xy], ["q"], ["hip"]),
            hip_velocity=ca.Function("hip_velocity", [q, v], [hip_vel], ["q", "v"], ["dhip"]),
        )
