"""The per-tick tracking QP of the ``qp`` / ``qp-passive`` controllers, as plain matrices.

Decision variables ``x = (ddtheta1, ddtheta2, tau1, tau12)``: the joint
accelerations (rad/s^2, ``q = (theta1, theta2)`` as in :mod:`afo_opt.model`)
and the Mono-Bi actuator torques (N m). The QP, in OSQP's form
``min 1/2 x'Px + q'x  s.t.  l <= A x <= u``, is

- dynamics (rows 0-1, equality): ``M(q) ddq - S_ACT tau = -h(q, v)`` (eq 1-2);
- torque box (rows 2-3): ``|tau| <= torque_limit`` intersected with the
  rate box ``|tau - tau_prev| <= rate dt``; in the passive variant row 3 is
  the equality ``tau12 = K_fix (theta12_0 - theta12)`` (eq 13-14);
- ground reaction at the ankle (rows 4-6): ``F = m (J_com ddq + a_com0) - m g``
  (the rate of the leg's linear momentum minus gravity, affine in ``ddq``),
  ``F_y >= 0`` (unilateral) and ``|F_x| <= mu F_y`` (the friction cone, exact
  in the plane as two half-planes);
- objective ``reference_mode = "leg-accel"``: ``w_lx (a_lx - a_lx_des)^2 +
  w_ly (a_ly - a_ly_des)^2 + torque_reg |tau|^2`` with the leg-frame
  acceleration ``a_l = d/dt (v_lx, v_ly) = J_leg (ddtheta1, ddtheta12) +
  J_leg_dot (dtheta1, dtheta12)`` (eq 5, 7-8 with E1) and
  ``a_des = a_ff + f_PD / m0``, ``f_PD`` the paper's eq 9-10 law: the PD law
  is the *reference*, so with no constraint active the errors obey
  ``e'' + 2 w e' + w^2 e = 0`` (leg length) and ``e' + 2 w e = 0`` (``v_ly``);
- objective ``reference_mode = "paper-force"``: ``|tau - tau_ff - J_leg^T f_PD|^2``,
  whose unconstrained optimum is the paper PD torque (eq 11-12 with E1).

The sparsity pattern (16 nonzeros of ``A``, the 10 upper-triangle entries of
``P``) is fixed; :meth:`TickQP.fill` only writes values, so an OSQP solver set
up once can be updated in place every tick.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import pinocchio as pin
import scipy.sparse as sp

from ..gains import pd_gains_from_pole
from ..model import LegModel
from ..params import S_ACT
from .base import ReferenceSample
from .pd import leg_pd_torques

__all__ = ["ReferenceMode", "TickQP", "N_VAR", "N_ROW", "ROW_DYN", "ROW_TAU", "ROW_GRF"]

ReferenceMode = Literal["leg-accel", "paper-force"]

N_VAR = 4
N_ROW = 7
ROW_DYN = slice(0, 2)
ROW_TAU = slice(2, 4)
ROW_GRF = slice(4, 7)

INF = math.inf

# Structural nonzeros of A in CSC (column-major) order: every entry that can
# be nonzero at some tick is kept, even when its value happens to be 0.
_A_PATTERN = np.array(
    [
        [1, 1, 1, 1],  # dynamics row 0: M[0, :], -S[0, :]
        [1, 1, 1, 1],  # dynamics row 1: M[1, :], -S[1, :]
        [0, 0, 1, 0],  # tau1 box
        [0, 0, 0, 1],  # tau12 box (or the spring equality)
        [1, 1, 0, 0],  # F_y >= 0
        [1, 1, 0, 0],  # F_x - mu F_y <= 0
        [1, 1, 0, 0],  # -F_x - mu F_y <= 0
    ],
    dtype=bool,
)
A_COLS, A_ROWS = np.nonzero(_A_PATTERN.T)  # column-major order
P_COLS, P_ROWS = np.nonzero(np.triu(np.ones((N_VAR, N_VAR), dtype=bool)).T)


class TickQP:
    """Preallocated matrices of the tracking QP, refilled each tick by :meth:`fill`.

    Attributes (filled by :meth:`fill`):
        Px_vals, Ax_vals: Values of ``P`` (upper triangle) and ``A`` on their
            fixed patterns, CSC order (what OSQP is updated with); the dense
            ``P`` (4x4) and ``A`` (7x4) are properties built from them.
        qv: Linear term (4).
        l, u: Constraint bounds (7), ``+-inf`` where a row is inactive.
        tau_pd: The paper PD torques ``[tau1, tau12] = J_leg^T f_PD`` (N m); in
            the passive variant ``tau12`` is the spring torque instead.
        a_des, b_l, A_l: (properties) commanded leg-frame acceleration, its
            drift ``J_leg_dot (dtheta1, dtheta12)`` (m/s^2) and ``d a_l / d ddq``.
        tau_lo, tau_hi: The torque box after the rate limit (N m).
    """

    def __init__(
        self,
        model: LegModel,
        *,
        omega_radps: float = 50.0,
        w_lx: float = 1.0,
        w_ly: float = 1.0,
        torque_reg: float = 1e-8,
        torque_limit_Nm: float | None = None,
        torque_rate_limit_Nmps: float | None = None,
        mu: float | None = None,
        unilateral: bool = False,
        passive: tuple[float, float] | None = None,
        reference_mode: ReferenceMode = "leg-accel",
    ) -> None:
        p = model.params
        for name, val in (("w_lx", w_lx), ("w_ly", w_ly)):
            if not (math.isfinite(val) and val > 0.0):
                raise ValueError(f"{name}: tracking weight must be positive and finite, got {val!r}")
        if not (math.isfinite(torque_reg) and torque_reg >= 0.0):
            raise ValueError(f"torque_reg: must be >= 0 and finite, got {torque_reg!r}")
        if torque_limit_Nm is not None and not torque_limit_Nm > 0.0:
            raise ValueError(f"torque_limit_Nm: must be > 0, got {torque_limit_Nm!r}")
        if torque_rate_limit_Nmps is not None and not torque_rate_limit_Nmps > 0.0:
            raise ValueError(f"torque_rate_limit_Nmps: must be > 0, got {torque_rate_limit_Nmps!r}")
        if mu is not None and not mu >= 0.0:
            raise ValueError(f"mu: friction coefficient must be >= 0, got {mu!r}")
        if reference_mode not in ("leg-accel", "paper-force"):
            raise ValueError(f"reference_mode: must be 'leg-accel' or 'paper-force', got {reference_mode!r}")
        if passive is not None:
            K_fix, theta12_0 = passive
            if not (math.isfinite(K_fix) and K_fix >= 0.0 and math.isfinite(theta12_0)):
                raise ValueError(f"passive: need (K_fix >= 0, theta12_0 finite), got {passive!r}")
        self.model = model
        self.pin_model = model.model
        self.pin_data = model.model.createData()  # our own: LegModel.data is shared
        self.l_m = p.l_m
        self.pd_mass_kg = p.m0_kg  # M = m0 of eq 16
        gains = pd_gains_from_pole(omega_radps, self.pd_mass_kg)
        self.gains = gains
        self.omega_radps = float(omega_radps)
        self.Kp, self.Kdx, self.Kdy = gains.Kp_Npm, gains.Kdx_Nspm, gains.Kdy_Nspm
        self.w_lx, self.w_ly = float(w_lx), float(w_ly)
        self.torque_reg = float(torque_reg)
        self.torque_limit_Nm = torque_limit_Nm
        self.torque_rate_limit_Nmps = torque_rate_limit_Nmps
        self.mu = mu
        self.unilateral = bool(unilateral)
        self.passive = passive
        self.reference_mode = reference_mode
        self.total_mass_kg = float(sum(i.mass for i in model.model.inertias))
        self.gravity = tuple(float(g) for g in model.model.gravity.linear[:2])
        self._zero_v = np.zeros(2)

        # Values on the fixed patterns (CSC order), refilled each tick.
        self.Px_vals = np.zeros(P_ROWS.size)
        self.Ax_vals = np.zeros(A_ROWS.size)
        self.qv = np.zeros(N_VAR)
        self.l = np.full(N_ROW, -INF)
        self.u = np.full(N_ROW, INF)
        self._negS = tuple(float(x) for x in (-S_ACT).ravel(order="F"))
        self.tau_pd = [0.0, 0.0]
        self.tau_lo = [-INF, -INF]
        self.tau_hi = [INF, INF]
        self._a_des = (0.0, 0.0)
        self._b_l = (0.0, 0.0)
        self._A_l = (0.0, 0.0, 0.0, 0.0)
        self._grf = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # G00, G01, G10, G11, f0x, f0y
        self.r0_half = 0.0
        self.rate_active = False
        self._rate_tight = [False, False, False, False]
        self.grf_enabled = self.unilateral or self.mu is not None

    # ------------------------------------------------------------------ fill
    def fill(
        self,
        q: np.ndarray,
        v: np.ndarray,
        ref: ReferenceSample,
        tau_prev: np.ndarray | None = None,
        dt_s: float = 0.0,
    ) -> None:
        """Write the QP's values for state ``(q, v)`` and reference ``ref``.

        ``tau_prev`` and ``dt_s`` (the time since the previous tick) enable the
        torque-rate box when a rate limit is set and ``dt_s > 0``. Plain float
        arithmetic, one bulk write per array: this runs every control tick.
        """
        model, data = self.pin_model, self.pin_data
        l = self.l_m
        th2 = float(q[1])
        d1 = float(v[0])
        d2 = float(v[1])
        d12 = d1 + d2
        s = math.sin(0.5 * th2)
        c = math.cos(0.5 * th2)

        # The paper PD force (eq 9-10) and its torques J_leg^T f (eq 5, 11-12 with E1).
        t1_pd, t12_pd, f_x, f_y = leg_pd_torques(th2, d1, d12, l, self.gains, ref.lm_m, ref.v_lx_mps, ref.v_ly_mps)

        # Dynamics rows: M ddq - S tau = -h (crba fills the upper triangle).
        m00, m01, _, m11 = pin.crba(model, data, q).ravel().tolist()
        h0, h1 = pin.nonLinearEffects(model, data, q, v).tolist()

        # Torque box, intersected with the rate box.
        lim = self.torque_limit_Nm
        t_lo = self.tau_lo
        t_hi = self.tau_hi
        if lim is None:
            t_lo[0] = t_lo[1] = -INF
            t_hi[0] = t_hi[1] = INF
        else:
            t_lo[0] = t_lo[1] = -lim
            t_hi[0] = t_hi[1] = lim
        self.rate_active = False
        rate = self.torque_rate_limit_Nmps
        if rate is not None and tau_prev is not None and dt_s > 0.0:
            step = rate * dt_s
            for i in range(2):
                a_lo = max(t_lo[i], tau_prev[i] - step)
                a_hi = min(t_hi[i], tau_prev[i] + step)
                if a_lo > a_hi:  # previous torque outside the limit: go to the nearest feasible value
                    a_lo = a_hi = min(max(tau_prev[i], t_lo[i]), t_hi[i])
                self._rate_tight[2 * i] = a_lo > t_lo[i]
                self._rate_tight[2 * i + 1] = a_hi < t_hi[i]
                t_lo[i], t_hi[i] = a_lo, a_hi
            self.rate_active = True
        if self.passive is not None:
            K_fix, theta12_0 = self.passive
            t12_pd = K_fix * (theta12_0 - (float(q[0]) + th2))  # eq 13-14
            l3 = u3 = t12_pd
        else:
            l3, u3 = t_lo[1], t_hi[1]
        self.tau_pd[0] = t1_pd
        self.tau_pd[1] = t12_pd

        # Ground reaction F = G ddq + f0 (momentum rate minus gravity).
        l4, u5, u6 = -INF, INF, INF
        if self.grf_enabled:
            j00, j01, j10, j11 = pin.jacobianCenterOfMass(model, data, q, False).ravel()[:4].tolist()
            pin.centerOfMass(model, data, q, v, self._zero_v)
            acx, acy = data.acom[0][:2].tolist()
            mt = self.total_mass_kg
            g00, g01, g10, g11 = mt * j00, mt * j01, mt * j10, mt * j11
            f0x = mt * (acx - self.gravity[0])
            f0y = mt * (acy - self.gravity[1])
            if self.unilateral:
                l4 = -f0y
            mu = self.mu
            if mu is None:
                r50, r51, r60, r61 = g00, g01, -g00, -g01
            else:
                r50, r51 = g00 - mu * g10, g01 - mu * g11
                r60, r61 = -g00 - mu * g10, -g01 - mu * g11
                u5 = -(f0x - mu * f0y)
                u6 = f0x + mu * f0y
            self._grf = (g00, g01, g10, g11, f0x, f0y)
        else:
            g10 = g11 = r50 = r51 = r60 = r61 = 0.0

        # Objective.
        if self.reference_mode == "leg-accel":
            # a_l = A_l ddq + b_l, A_l = J_leg [[1, 0], [1, 1]] = [[0, -l s], [-2 l c, -l c]],
            # b_l = J_leg_dot (dtheta1, dtheta12) with dthetam = dtheta2 / 2.
            a01, a10, a11 = -l * s, -2.0 * l * c, -l * c
            b0 = 0.5 * d2 * l * c * (d1 - d12)
            b1 = 0.5 * d2 * l * s * (d1 + d12)
            ax = ref.a_lx_mps2 + f_x / self.pd_mass_kg
            ay = ref.a_ly_mps2 + f_y / self.pd_mass_kg
            self._A_l = (0.0, a01, a10, a11)
            self._b_l = (b0, b1)
            self._a_des = (ax, ay)
            wx, wy = self.w_lx, self.w_ly
            r0, r1 = b0 - ax, b1 - ay
            p00 = wy * a10 * a10
            p01 = wy * a10 * a11
            p11 = wx * a01 * a01 + wy * a11 * a11
            preg = self.torque_reg
            self.qv[:] = (a10 * wy * r1, a01 * wx * r0 + a11 * wy * r1, 0.0, 0.0)
            self.r0_half = 0.5 * (wx * r0 * r0 + wy * r1 * r1)
        else:
            ff = ref.tau_ff_Nm
            t1 = t1_pd + (ff[0] if ff is not None else 0.0)
            # (in the passive variant tau12 is fixed by its equality row anyway)
            t12 = t12_pd + (ff[1] if ff is not None and self.passive is None else 0.0)
            p00 = p01 = p11 = 0.0
            preg = 1.0
            self.qv[:] = (0.0, 0.0, -t1, -t12)
            self.r0_half = 0.5 * (t1 * t1 + t12 * t12)

        self.Px_vals[:] = (p00, p01, p11, 0.0, 0.0, preg, 0.0, 0.0, 0.0, preg)
        nS = self._negS
        self.Ax_vals[:] = (
            m00, m01, g10, r50, r60,  # column ddtheta1: rows 0, 1, 4, 5, 6
            m01, m11, g11, r51, r61,  # column ddtheta2
            nS[0], nS[1], 1.0,  # column tau1: rows 0, 1, 2
            nS[2], nS[3], 1.0,  # column tau12: rows 0, 1, 3
        )  # fmt: skip
        self.l[:] = (-h0, -h1, t_lo[0], l3, l4, -INF, -INF)
        self.u[:] = (-h0, -h1, t_hi[0], u3, INF, u5, u6)

    # ------------------------------------------------------------ accessors
    def Px(self) -> np.ndarray:
        """Upper-triangle values of ``P`` in CSC order (the fixed pattern); do not modify."""
        return self.Px_vals

    def Ax(self) -> np.ndarray:
        """Values of ``A`` on its fixed pattern, CSC order; do not modify."""
        return self.Ax_vals

    @property
    def P(self) -> np.ndarray:
        """Dense symmetric 4x4 Hessian."""
        P = np.zeros((N_VAR, N_VAR))
        P[P_ROWS, P_COLS] = self.Px_vals
        return np.triu(P) + np.triu(P, 1).T

    @property
    def A(self) -> np.ndarray:
        """Dense 7x4 constraint matrix."""
        A = np.zeros((N_ROW, N_VAR))
        A[A_ROWS, A_COLS] = self.Ax_vals
        return A

    @property
    def A_l(self) -> np.ndarray:
        """``d a_l / d ddq`` (2x2)."""
        return np.array(self._A_l).reshape(2, 2)

    @property
    def b_l(self) -> np.ndarray:
        """Drift ``J_leg_dot (dtheta1, dtheta12)`` of the leg acceleration, m/s^2."""
        return np.array(self._b_l)

    @property
    def a_des(self) -> np.ndarray:
        """Commanded leg-frame acceleration ``a_ff + f_PD / m0``, m/s^2."""
        return np.array(self._a_des)

    def P_csc(self) -> sp.csc_matrix:
        """``P`` (upper triangle) as CSC with every pattern entry stored, zeros included."""
        return _csc(self.Px(), P_ROWS, P_COLS, (N_VAR, N_VAR))

    def A_csc(self) -> sp.csc_matrix:
        """``A`` as CSC with every pattern entry stored, zeros included."""
        return _csc(self.Ax(), A_ROWS, A_COLS, (N_ROW, N_VAR))

    def objective(self, x: np.ndarray) -> float:
        """The full objective at ``x``: the weighted tracking error plus regularisation (not halved)."""
        x = np.asarray(x, float)
        return float(x @ self.P @ x + 2.0 * self.qv @ x + 2.0 * self.r0_half)

    def leg_acceleration(self, x: np.ndarray) -> np.ndarray:
        """Leg-frame acceleration ``d/dt (v_lx, v_ly)`` (m/s^2) produced by ``x``."""
        return self.A_l @ np.asarray(x, float)[:2] + self.b_l

    def ground_reaction_N(self, x: np.ndarray) -> np.ndarray:
        """Ankle ground reaction ``(F_x, F_y)`` (N) at ``x`` (needs the GRF rows enabled)."""
        g00, g01, g10, g11, f0x, f0y = self._grf
        return np.array([g00 * x[0] + g01 * x[1] + f0x, g10 * x[0] + g11 * x[1] + f0y])

    def rate_binding(self, tau1_Nm: float, tau12_Nm: float, tol: float) -> bool:
        """Whether a torque sits on a bound that the rate limit (not the torque limit) set this tick."""
        if not self.rate_active:
            return False
        rt, lo, hi = self._rate_tight, self.tau_lo, self.tau_hi
        n = 1 if self.passive is not None else 2
        for i, t in enumerate((tau1_Nm, tau12_Nm)[:n]):
            if (rt[2 * i] and t <= lo[i] + tol) or (rt[2 * i + 1] and t >= hi[i] - tol):
                return True
        return False

    def grf_binding(self, x: np.ndarray, tol_N: float = 1e-6) -> bool:
        """Whether the unilateral or friction constraint is active at ``x``."""
        if not self.grf_enabled:
            return False
        g00, g01, g10, g11, f0x, f0y = self._grf
        x0, x1 = float(x[0]), float(x[1])
        fx = g00 * x0 + g01 * x1 + f0x
        fy = g10 * x0 + g11 * x1 + f0y
        tol = tol_N * (1.0 + abs(fx) + abs(fy))
        if self.unilateral and fy <= tol:
            return True
        return self.mu is not None and abs(fx) >= self.mu * fy - tol

    def constraint_violation(self, x: np.ndarray) -> float:
        """Largest violation of ``l <= A x <= u`` at ``x``."""
        Ax = self.A @ np.asarray(x, float)
        return float(max(0.0, np.max(self.l - Ax), np.max(Ax - self.u)))

    def qpsolvers_problem(self):
        """The same QP as a :class:`qpsolvers.Problem` (``Ax = b``, ``G x <= h``; no infinite rows)."""
        import qpsolvers

        eq = [0, 1] + ([3] if self.passive is not None else [])
        A = self.A
        G_rows, h_vals = [], []
        for i in range(2, N_ROW):
            if i in eq:
                continue
            if math.isfinite(self.u[i]):
                G_rows.append(A[i])
                h_vals.append(self.u[i])
            if math.isfinite(self.l[i]):
                G_rows.append(-A[i])
                h_vals.append(-self.l[i])
        G = np.array(G_rows) if G_rows else None
        h = np.array(h_vals) if h_vals else None
        return qpsolvers.Problem(
            P=self.P, q=self.qv.copy(), G=G, h=h, A=A[eq], b=self.l[eq].copy()
        )


def _csc(values: np.ndarray, rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]) -> sp.csc_matrix:
    indptr = np.zeros(shape[1] + 1, dtype=np.int64)
    np.add.at(indptr, cols + 1, 1)
    indptr = np.cumsum(indptr)
    # Built from (data, indices, indptr) so scipy keeps explicit zeros.
    return sp.csc_matrix((values.astype(float), rows.astype(np.int64), indptr), shape=shape)
