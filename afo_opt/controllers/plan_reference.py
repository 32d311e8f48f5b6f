"""A planned stance as the reference of a tracking controller (``afo-opt simulate --plan``).

:class:`PlanReference` turns the samples of a plan (:class:`afo_opt.planning.Plan`,
or anything whose ``sample(t_s)`` has ``q``, ``v``, ``a``, ``tau``) into the
leg-frame :class:`~afo_opt.controllers.base.ReferenceSample` the controllers
track: leg length ``lm = 2 l cos(theta2/2)``, velocity ``(v_lx, v_ly)``
(eq 7-8 with E1) and the feed-forward acceleration
``d/dt (v_lx, v_ly) = J_leg (ddtheta1, ddtheta12) + J_leg_dot (dtheta1, dtheta12)``,
plus the planned torques as ``tau_ff_Nm``. Because ``v_lx_ref = d lm_ref/dt``
and ``a_lx_ref = d v_lx_ref/dt`` exactly, the QP's leg-length error still obeys
``e'' + 2 w e' + w^2 e = 0`` along a moving plan.
"""

from __future__ import annotations

import math

from .base import ReferenceSample

__all__ = ["PlanReference"]


class PlanReference:
    """Reference protocol adapter of a plan (times from the stance start; the plan clamps them).

    Args:
        plan: Object with ``sample(t_s)`` returning ``q`` (theta1, theta2), ``v``
            (dtheta1, dtheta2, relative), ``a`` (ddtheta1, ddtheta2) and ``tau`` (tau1, tau12).
        l_m: Link length ``l``; default ``plan.params.l_m``.
    """

    def __init__(self, plan, l_m: float | None = None) -> None:
        self.plan = plan
        self.l_m = float(l_m if l_m is not None else plan.params.l_m)

    def sample(self, t_s: float) -> ReferenceSample:
        p = self.plan.sample(t_s)
        l = self.l_m
        th2 = float(p.q[1])
        d1, d2 = float(p.v[0]), float(p.v[1])
        a1, a2 = float(p.a[0]), float(p.a[1])
        d12, a12 = d1 + d2, a1 + a2
        s, c = math.sin(0.5 * th2), math.cos(0.5 * th2)
        dthm = 0.5 * d2
        # J_leg (a1, a12) + J_leg_dot (d1, d12), written out (afo_opt.leg_coords).
        a_lx = l * s * (a1 - a12) + dthm * l * c * (d1 - d12)
        a_ly = -l * c * (a1 + a12) + dthm * l * s * (d1 + d12)
        return ReferenceSample(
            lm_m=2.0 * l * c,
            v_lx_mps=l * s * (d1 - d12),
            v_ly_mps=-l * c * (d1 + d12),
            a_lx_mps2=a_lx,
            a_ly_mps2=a_ly,
            tau_ff_Nm=(float(p.tau[0]), float(p.tau[1])),
        )
