"""OSQP tracking controller: the leg-coordinate PD law as the reference of a per-tick QP.

Each control tick solves the QP of :mod:`afo_opt.controllers.qp_problem`
(variables ``(ddtheta1, ddtheta2, tau1, tau12)``, Pinocchio dynamics as an
equality, torque and torque-rate boxes, the ankle's ground reaction unilateral
and inside the friction cone) and applies its torques.

- ``qp``: both actuators free. With no constraint active it realises the
  commanded leg-frame acceleration ``a_ff + f_PD / m0`` exactly, so the
  leg-length error obeys ``e'' + 2 w e' + w^2 e = 0`` and the ``v_ly`` error
  ``e' + 2 w e = 0``: the poles the paper *assigns* on ``1/(M s^2)`` (eq 16),
  which the paper's PD only approximates (it ignores gravity and the links'
  inertia).
- ``qp-passive``: ``tau12`` is the spring ``K_fix (theta12_0 - theta12)``
  (eq 13-14) as an equality, only ``tau1`` is free: the least-squares best
  ``tau1`` for the same acceleration target. This is the well-posed
  replacement of eq 15's variable gain, whose denominator vanishes whenever
  the velocity is tracked (erratum E2).

Solver use: OSQP is set up **once** per controller with a fixed sparsity
pattern; every tick only writes new values (``P``, ``A``, ``q``, ``l``, ``u``)
into it and solves warm-started from the previous tick. The status is checked
every tick. ``solver`` other than ``"osqp"`` (``"daqp"``, ``"proxqp"``,
``"quadprog"``, ``"clarabel"``, or ``"qpsolvers:osqp"`` for OSQP rebuilt per
call) runs the same QP through :func:`qpsolvers.solve_problem`, for cross-checks.

Fallback (never silent): when the solver does not report *solved* (or returns
a non-finite point, or the state is non-finite), the tick applies
``fallback = "pd"``: the paper PD torque ``J_leg^T f_PD`` (eq 9-12 with E1)
clipped to the torque limit (in ``qp-passive``: the spring for ``tau12`` and the
clipped PD ``tau1``), or ``fallback = "hold"``: the previous tick's torque.
``Command.info["fallback"]`` is 1.0 on such a tick and ``stats()["fallbacks"]``
counts them.
"""

from __future__ import annotations

import math
import time
from typing import Literal

import numpy as np

from ..leg_coords import posture_from_leg
from ..model import LegModel
from .base import Command, Reference
from .qp_problem import N_ROW, N_VAR, ReferenceMode, TickQP

__all__ = [
    "QPController", "QPSolverError", "OSQP_SETTINGS", "qpsolvers_options", "available_qp_solvers",
    "controller_from_scenario",
]

FallbackMode = Literal["pd", "hold"]

#: OSQP settings of the in-place solver: tight tolerances (torques agree with
#: an exact active-set solve to ~1e-8 relative, see the tests) and an iteration
#: cap so that a stalled tick costs at most about a millisecond and falls back
#: (counted) instead of stalling the loop. No polishing: measured, it costs a
#: second factorisation per tick and, with the tiny torque regularisation
#: below its ``delta``, makes the unconstrained solution *less* accurate.
OSQP_SETTINGS = dict(
    eps_abs=1e-8,
    eps_rel=1e-8,
    polishing=False,
    warm_starting=True,
    verbose=False,
    max_iter=4000,
    check_termination=5,
    adaptive_rho_interval=25,  # fixed (0 = chosen from the setup time, which is not reproducible)
)

_OSQP_INFTY = 1e30



class QPSolverError(ValueError):
    """A QP back-end that cannot be used (unknown name, not installed)."""


def available_qp_solvers() -> list[str]:
    """Names accepted by ``solver=``: ``"osqp"`` (in place) and every installed qpsolvers back-end."""
    import qpsolvers

    return ["osqp"] + [f"qpsolvers:{s}" if s == "osqp" else s for s in qpsolvers.available_solvers]


def qpsolvers_options(name: str) -> dict[str, float]:
    """Tolerances passed to a qpsolvers back-end so that it is as exact as the in-place OSQP."""
    return {
        "osqp": dict(eps_abs=1e-8, eps_rel=1e-8, polishing=False, max_iter=4000, verbose=False),
        "proxqp": dict(eps_abs=1e-10, eps_rel=0.0),
        "clarabel": dict(tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10),
    }.get(name, {})


class QPController:
    """The ``qp`` / ``qp-passive`` stance controller (see the module docstring).

    Args:
        model: The leg.
        reference: What to track (:class:`~afo_opt.controllers.base.Reference`).
        omega_radps: Double pole of the PD reference law (eq 16, ``M = m0``).
        torque_limit_Nm: Per-actuator limit ``|tau| <= limit`` (the spring is not limited).
        torque_rate_limit_Nmps: ``|tau - tau_prev| <= rate dt`` between ticks (None: off).
        mu: Friction coefficient of the foot (None: no friction cone).
        unilateral: Require the ankle's normal ground force ``F_y >= 0``.
        w_lx, w_ly: Weights of the radial and tangential acceleration errors, s^4/m^2.
        torque_reg: Torque regularisation weight, 1/(N m)^2 (tiny: it only breaks ties).
        passive: ``(K_fix_Nmprad, theta12_0_rad)`` for ``qp-passive``; None for ``qp``.
        solver: ``"osqp"`` (set up once, updated in place) or a qpsolvers back-end name.
        reference_mode: ``"leg-accel"`` (track ``a_ff + f_PD/m0``) or ``"paper-force"``
            (track the paper PD torque ``J_leg^T f_PD`` plus any planned ``tau_ff``).
        fallback: ``"pd"`` (clipped paper PD) or ``"hold"`` (previous torque).
        retry_solver: A qpsolvers back-end (e.g. ``"daqp"``, active set: exact, and
            exact about infeasibility) that re-solves a tick the main solver did
            not solve, before the fallback; None: fall back at once.
        name: Controller name (default ``qp`` / ``qp-passive``).
    """

    def __init__(
        self,
        model: LegModel,
        reference: Reference,
        *,
        omega_radps: float = 50.0,
        torque_limit_Nm: float | None = None,
        torque_rate_limit_Nmps: float | None = None,
        mu: float | None = None,
        unilateral: bool = False,
        w_lx: float = 1.0,
        w_ly: float = 1.0,
        torque_reg: float = 1e-8,
        passive: tuple[float, float] | None = None,
        solver: str = "osqp",
        reference_mode: ReferenceMode = "leg-accel",
        fallback: FallbackMode = "pd",
        retry_solver: str | None = None,
        name: str | None = None,
    ) -> None:
        if fallback not in ("pd", "hold"):
            raise ValueError(f"fallback: must be 'pd' or 'hold', got {fallback!r}")
        self.qp = TickQP(
            model, omega_radps=omega_radps, w_lx=w_lx, w_ly=w_ly, torque_reg=torque_reg,
            torque_limit_Nm=torque_limit_Nm, torque_rate_limit_Nmps=torque_rate_limit_Nmps, mu=mu,
            unilateral=unilateral, passive=passive, reference_mode=reference_mode,
        )  # fmt: skip
        self.name = name or ("qp-passive" if passive is not None else "qp")
        self.reference = reference
        self.model = model
        self.torque_limit_Nm = torque_limit_Nm
        self.passive = passive
        self.fallback = fallback
        # With the spring, tau12 is not a motor: the simulator never clips it (afo_opt.simulate).
        self.actuation = "passive-spring" if passive is not None else "mono-bi"
        self.solver_name = solver
        self._backend = self._make_backend(solver)
        self._retry = None if retry_solver is None else self._make_backend(retry_solver)
        self._retries = 0
        self._retry_successes = 0
        self._x = np.zeros(N_VAR)
        self._tau = np.zeros(2)
        self._t_last: float | None = None
        self._anchor: tuple[float, np.ndarray] | None = None
        self._ticks = 0
        self._fallbacks = 0
        self._saturations = 0
        self._rate_limited = 0
        self._grf_limited = 0
        self._solve_time_sum = 0.0
        self._solve_time_max = 0.0
        self._iter_sum = 0

    def passive_torque_Nm(self, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
        """The spring's share of ``(tau1, tau12)`` at a state, in N m (zero for ``qp``).

        The simulator re-evaluates it at every integrator stage: a physical spring acts
        continuously, only the motor's ``tau1`` is held over the control period.
        """
        if self.passive is None:
            return 0.0, 0.0
        K_fix, theta12_0 = self.passive
        return 0.0, K_fix * (theta12_0 - float(q[0] + q[1]))

    # --------------------------------------------------------------- set-up
    def _make_backend(self, solver: str):
        # Fill at a representative posture (the reference leg upright, at rest)
        # so that OSQP's one-time scaling sees typical magnitudes.
        lm = self.model.params.lm_ref_m
        q0 = np.array(posture_from_leg(lm, 0.5 * math.pi, self.qp.l_m))
        self.qp.fill(q0, np.zeros(2), self.reference.sample(0.0))
        if solver == "osqp":
            return _OSQPInPlace(self.qp)
        name = solver.split(":", 1)[1] if solver.startswith("qpsolvers:") else solver
        import qpsolvers

        if name not in qpsolvers.available_solvers:
            raise QPSolverError(
                f"qp solver '{solver}': not available (installed: {', '.join(available_qp_solvers())})"
            )
        return _QPSolversPerCall(self.qp, name)

    # ------------------------------------------------------------- protocol
    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Start of a stance: forget the previous torque (no rate box on the first tick); counters run on."""
        self._t_last = None
        self._anchor = None
        self._backend.reset()

    def command(self, t_s: float, q: np.ndarray, v: np.ndarray) -> Command:
        qp = self.qp
        ref = self.reference.sample(t_s)
        # Rate box relative to the torque of the previous distinct tick.
        if self._t_last is not None and t_s > self._t_last:
            self._anchor = (self._t_last, self._tau.copy())
        tau_prev, dt = (None, 0.0) if self._anchor is None else (self._anchor[1], t_s - self._anchor[0])

        finite = math.isfinite(q[0] + q[1] + v[0] + v[1])
        status, iters, elapsed, ok, obj = "non_finite_state", 0, 0.0, False, None
        if finite:
            qp.fill(q, v, ref, tau_prev, dt)
            t0 = time.perf_counter()
            ok, status, iters, obj = self._backend.solve(self._x)
            if not ok and self._retry is not None:
                self._retries += 1
                ok, status2, _, obj = self._retry.solve(self._x)
                self._retry_successes += ok
                status = status2 if ok else f"{status}; retry: {status2}"
            elapsed = time.perf_counter() - t0
        self._ticks += 1
        self._solve_time_sum += elapsed
        self._solve_time_max = max(self._solve_time_max, elapsed)
        self._iter_sum += iters
        x = self._x
        lim = self.torque_limit_Nm
        if ok:
            # ADMM is feasible to its tolerance (~1e-6 N m here): put the torques
            # exactly in their box and the spring exactly on its law.
            lo, hi = qp.tau_lo, qp.tau_hi
            tau1 = min(max(float(x[2]), lo[0]), hi[0])
            tau12 = qp.tau_pd[1] if self.passive is not None else min(max(float(x[3]), lo[1]), hi[1])
            objective = qp.objective(x) if obj is None else 2.0 * (obj + qp.r0_half)
        else:
            self._fallbacks += 1
            objective = math.nan
            if self.fallback == "hold" or not finite:
                tau1, tau12 = float(self._tau[0]), float(self._tau[1])
            else:
                tau1, tau12 = float(qp.tau_pd[0]), float(qp.tau_pd[1])
                if lim is not None:
                    tau1 = min(max(tau1, -lim), lim)
                    if self.passive is None:
                        tau12 = min(max(tau12, -lim), lim)
        saturated = False
        if lim is not None:
            tol = 1e-6 * lim
            saturated = abs(tau1) >= lim - tol or (self.passive is None and abs(tau12) >= lim - tol)
            self._saturations += saturated
        if ok:
            self._rate_limited += bool(qp.rate_binding(tau1, tau12, 1e-6 * (1.0 + abs(tau1) + abs(tau12))))
            self._grf_limited += bool(qp.grf_binding(x))
        self._tau[0], self._tau[1] = tau1, tau12
        self._t_last = t_s
        return Command(
            tau1, tau12, saturated,
            {"status": status, "iterations": float(iters), "objective": objective, "fallback": 0.0 if ok else 1.0},
        )  # fmt: skip

    def stats(self) -> dict[str, float]:
        n = max(self._ticks, 1)
        return {
            "qp_ticks": self._ticks,
            "qp_fallbacks": self._fallbacks,
            "qp_saturations": self._saturations,
            "qp_rate_limited": self._rate_limited,
            "qp_grf_limited": self._grf_limited,
            "qp_retries": self._retries,
            "qp_retry_successes": self._retry_successes,
            "qp_mean_iterations": self._iter_sum / n,
        }

    def timing(self) -> dict[str, float]:
        """Wall-clock solve times in microseconds (kept out of :meth:`stats`, so result files stay reproducible)."""
        return {
            "qp_mean_solve_us": 1e6 * self._solve_time_sum / max(self._ticks, 1),
            "qp_max_solve_us": 1e6 * self._solve_time_max,
        }


# ---------------------------------------------------------------- back-ends
class _OSQPInPlace:
    """One OSQP solver, set up once; each tick writes values and solves warm-started.

    It talks to OSQP's compiled solver object directly when the wrapper exposes
    it (osqp >= 1.0: ``OSQP._solver``): the Python wrapper's ``update`` and
    ``solve`` re-clip bounds and build a namespace of every info field per
    call, which is about half the cost of a tick for a QP this small.
    """

    def __init__(self, qp: TickQP) -> None:
        import osqp

        self.qp = qp
        self._l = np.empty(N_ROW)
        self._u = np.empty(N_ROW)
        self._clip_bounds()
        self.solver = osqp.OSQP()
        self.solver.setup(qp.P_csc(), qp.qv.copy(), qp.A_csc(), self._l.copy(), self._u.copy(), **OSQP_SETTINGS)
        self.SOLVED = osqp.SolverStatus.OSQP_SOLVED
        raw = getattr(self.solver, "_solver", None)
        needed = ("update_data_vec", "update_data_mat", "solve", "info", "solution")
        self.raw = raw if raw is not None and all(hasattr(raw, a) for a in needed) else None

    def _clip_bounds(self) -> None:
        np.maximum(self.qp.l, -_OSQP_INFTY, out=self._l)
        np.minimum(self.qp.u, _OSQP_INFTY, out=self._u)

    def reset(self) -> None:
        # Same start every stance, so that runs are reproducible whatever came before.
        self.solver.warm_start(x=np.zeros(N_VAR), y=np.zeros(N_ROW))

    def solve(self, out: np.ndarray) -> tuple[bool, str, int, float | None]:
        qp = self.qp
        self._clip_bounds()
        Px, Ax = qp.Px(), qp.Ax()
        try:
            if self.raw is not None:
                raw = self.raw
                raw.update_data_vec(q=qp.qv, l=self._l, u=self._u)
                raw.update_data_mat(P_x=Px, P_i=None, A_x=Ax, A_i=None)
                raw.solve()
                info = raw.info
                x = raw.solution.x
            else:  # pragma: no cover - other osqp wrappers
                self.solver.update(Px=Px, Ax=Ax, q=qp.qv, l=self._l, u=self._u)
                res = self.solver.solve(raise_error=False)
                info, x = res.info, res.x
        except (ValueError, RuntimeError) as exc:  # OSQP rejects the data (e.g. l > u)
            return False, f"osqp_error: {exc}", 0, None
        ok = info.status_val == self.SOLVED and math.isfinite(x[0] + x[1] + x[2] + x[3])
        if ok:
            out[:] = x
        return ok, "solved" if ok else str(info.status), int(info.iter), float(info.obj_val)


class _QPSolversPerCall:
    """The same QP through :func:`qpsolvers.solve_problem` (matrices rebuilt every call)."""

    def __init__(self, qp: TickQP, name: str) -> None:
        import qpsolvers

        self.qp = qp
        self.name = name
        self.qpsolvers = qpsolvers
        self.options = qpsolvers_options(name)
        self.sparse = name in qpsolvers.sparse_solvers and name not in qpsolvers.dense_solvers

    def reset(self) -> None:
        pass

    def solve(self, out: np.ndarray) -> tuple[bool, str, int, float | None]:
        problem = self.qp.qpsolvers_problem()
        if self.sparse:
            import scipy.sparse as sp

            problem.P = sp.csc_matrix(problem.P)
            problem.A = sp.csc_matrix(problem.A)
            if problem.G is not None:
                problem.G = sp.csc_matrix(problem.G)
        try:
            sol = self.qpsolvers.solve_problem(problem, solver=self.name, **self.options)
        except Exception as exc:  # a back-end that raises is a failed tick, counted, not a crash
            return False, f"{self.name}_error: {exc}", 0, None
        ok = bool(sol.found) and sol.x is not None and bool(np.all(np.isfinite(sol.x)))
        if ok:
            out[:] = sol.x
        return ok, "solved" if ok else f"{self.name}_failed", 0, None


def controller_from_scenario(model: LegModel, scenario, reference: Reference, *, passive: bool = False) -> QPController:
    """The ``qp`` (or ``qp-passive``) controller of a :class:`~afo_opt.problem_file.Scenario`.

    Reads ``[qp]`` (weights, ``mu``, rate limit, reference mode, solver, fallback),
    ``[stance]`` (``omega_radps``, ``torque_limit_Nm``) and, for ``qp-passive``,
    ``[controller]`` (``K_fix_Nmprad``, ``theta12_0_rad``).
    """
    from ..problem_file import QPSection

    s = getattr(scenario, "qp", None) or QPSection()
    mu = None if math.isinf(s.mu) else s.mu
    spring = (scenario.controller.K_fix_Nmprad, scenario.controller.theta12_0_rad) if passive else None
    return QPController(
        model, reference, omega_radps=scenario.stance.omega_radps, torque_limit_Nm=scenario.stance.torque_limit_Nm,
        torque_rate_limit_Nmps=s.torque_rate_limit_Nmps, mu=mu, unilateral=s.unilateral, w_lx=s.w_lx_s4pm2,
        w_ly=s.w_ly_s4pm2, torque_reg=s.torque_reg, passive=spring, solver=s.solver,
        reference_mode=s.reference_mode, fallback=s.fallback, retry_solver=s.retry_solver,
    )  # fmt: skip
