"""Stance simulation: Pinocchio forward dynamics, a sampled controller and events.

The leg's state ``x = (theta1, theta2, dtheta1, dtheta2)`` is integrated with
the articulated-body algorithm (:meth:`LegModel.forward_dynamics`, ``aba``).
The controller is sampled at a fixed control rate and its command held
constant over each control period (zero-order hold); inside the period the
dynamics are integrated by ``substeps`` fixed-step classical Runge-Kutta (RK4)
steps. Events are checked after every substep and located inside it by
bisection on the substep length (same held torque), so the kick-out time is
accurate to ``EVENT_TOL_S`` rather than to a control period.

Events (the run stops at the first one, the data up to it is kept):

- ``kicked_out`` (success): the leg angle ``alpha = theta1 + theta2/2`` falls
  to ``alpha_end`` (default ``pi - alpha0``, the mirror of the touch-down
  posture; CONVENTIONS.md).
- ``leg_collapse``: the leg length ``lm`` falls below ``min_leg_length_m``.
- ``knee_singular``: the knee straightens or folds (``theta2`` leaves
  ``(KNEE_MARGIN_RAD, pi - KNEE_MARGIN_RAD)``) where the leg coordinates are
  singular (eq 5-6).
- ``hip_below_floor``: the hip's height falls below ``floor_m``.
- ``non_finite_state``: the integrated state is not finite.
- ``non_finite_torque``: the controller returned a non-finite torque.
- ``controller_error``: the controller raised (its message is kept).
- ``max_duration``: no kick-out within ``max_duration_s``.

Every failure leaves ``success=False`` and a one-line ``message``. Nothing is
printed; pass ``progress`` (a callable of the elapsed simulated time) to
follow a long run.

Actuation (:data:`afo_opt.controllers.base.ACTUATIONS`): torque limits clip
``(tau1, tau12)``, except the spring of a ``"passive-spring"`` controller
(never clipped) and a ``"joint"`` controller's commands, clipped as joint
torques ``(T1, T2)``.

Passive elements: a ``"passive-spring"`` controller with a method ``passive_torque_Nm(q, v)``
(the biarticular spring) has that part of its command re-evaluated at
every integrator stage, as a physical spring acts continuously; its
``command`` still returns the total torque at the sample instant, and only the
rest (the motor part) is held over the control period.

Controller counters: the simulator reads ``controller.stats()`` at the end of
each stance and of the run; controllers should count over their lifetime
(``reset`` does not clear the counters), so the run's last read is the total.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pinocchio as pin

from . import leg_coords as lc
from .controllers.base import Controller, Reference, controller_actuation
from .model import LegModel
from .params import S_ACT
from .results import TIME_SERIES_COLUMNS, time_series_columns, write_csv_atomic, write_json_atomic

__all__ = [
    "DEFAULT_SUBSTEPS",
    "MAX_STEP_S",
    "EVENT_TOL_S",
    "KNEE_MARGIN_RAD",
    "STATUSES",
    "Trajectory",
    "StanceRun",
    "integrate_stance",
    "simulate_stance",
    "build_trajectory",
    "rk4_step",
    "substeps_for",
]

#: Longest RK4 step when ``substeps`` is not given, in seconds. Inside a control
#: period the torque is held, so the integrator only resolves the open-loop leg
#: (rates of a few rad/s) and the spring (about 8 rad/s): 1 ms steps agree with
#: 0.5 ms steps to about 1e-9 (tests/test_simulate.py) and with 0.125 ms ones to 1e-8.
MAX_STEP_S = 1e-3

#: Default ``substeps``: the fewest RK4 steps of at most :data:`MAX_STEP_S` per control period.
DEFAULT_SUBSTEPS = None


def substeps_for(control_rate_Hz: float, substeps: int | None = None) -> int:
    """RK4 steps per control period: ``substeps`` if given, else enough for steps of at most ``MAX_STEP_S``."""
    if substeps is not None:
        if int(substeps) < 1:
            raise ValueError(f"substeps: must be >= 1, got {substeps!r}")
        return int(substeps)
    return max(1, math.ceil(1.0 / (control_rate_Hz * MAX_STEP_S) - 1e-9))

#: Bisection tolerance of event times, in seconds.
EVENT_TOL_S = 1e-9
#: How close to a straight (0) or folded (pi) knee the run is stopped, in radians.
KNEE_MARGIN_RAD = 1e-3

STATUSES = (
    "kicked_out",
    "completed",
    "leg_collapse",
    "knee_singular",
    "hip_below_floor",
    "non_finite_state",
    "non_finite_torque",
    "controller_error",
    "leg_change_failed",
    "max_duration",
)
_SUCCESS = ("kicked_out", "completed")


@dataclass(frozen=True)
class Trajectory:
    """A simulated stance or walk.

    Attributes:
        columns: Time series, one array per column: every CONVENTIONS.md column
            (:data:`afo_opt.results.TIME_SERIES_COLUMNS`) then extras (reference
            columns, controller diagnostics such as ``Kd_Nspm``, ``saturated``).
        success: True when the run ended as intended (``kicked_out`` for a
            stance, ``completed`` for a walk of the requested steps).
        status: One of :data:`STATUSES`.
        message: One line saying how the run ended.
        counters: Run counters: ``ticks``, ``saturations`` (ticks with a clipped
            torque), ``rhs_evaluations``, and the controller's ``stats()``.
        steps: Per-step records (walks: one per stance; a stance run has one):
            ``step``, ``t_start_s``, ``t_end_s``, ``duration_s``, ``status``,
            ``mean_speed_mps`` (hip world ``x`` advance over the duration) and,
            after a leg change, ``u_D_rad`` and the pendulum states.
        meta: Inputs worth keeping with the data (controller, rates, limits).
    """

    columns: dict[str, np.ndarray]
    success: bool
    status: str
    message: str
    counters: dict[str, Any] = field(default_factory=dict)
    steps: list[dict[str, Any]] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def n_samples(self) -> int:
        return int(len(self.columns.get("t_s", ())))

    @property
    def duration_s(self) -> float:
        t = self.columns.get("t_s")
        return float(t[-1] - t[0]) if t is not None and len(t) else 0.0

    def final_state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(q, v)`` of the last sample (joint angles and rates, rad and rad/s)."""
        c = self.columns
        q = np.array([c["theta1_rad"][-1], c["theta2_rad"][-1]])
        v = np.array([c["dtheta1_radps"][-1], c["dtheta12_radps"][-1] - c["dtheta1_radps"][-1]])
        return q, v

    def summary(self) -> dict[str, Any]:
        """A JSON-able digest: status, counters, per-step records and simple metrics."""
        c = self.columns
        out: dict[str, Any] = {
            "success": bool(self.success),
            "status": self.status,
            "message": self.message,
            "n_samples": self.n_samples,
            "duration_s": self.duration_s,
            "n_steps": len(self.steps),
            "counters": dict(self.counters),
            "meta": dict(self.meta),
            "steps": [dict(s) for s in self.steps],
        }
        if self.n_samples:
            metrics = {
                "max_abs_tau1_Nm": float(np.nanmax(np.abs(c["tau1_Nm"]))),
                "max_abs_tau12_Nm": float(np.nanmax(np.abs(c["tau12_Nm"]))),
                "effort_Nm2s": _effort(c),
                "hip_x_end_m": float(c["hip_x_m"][-1]),
                "lm_min_m": float(np.min(c["lm_m"])),
                "lm_max_m": float(np.max(c["lm_m"])),
            }
            if "lm_ref_m" in c:
                metrics["max_abs_lm_error_m"] = float(np.max(np.abs(c["lm_m"] - c["lm_ref_m"])))
            if "v_ly_ref_mps" in c:
                metrics["max_abs_v_ly_error_mps"] = float(np.max(np.abs(c["v_ly_mps"] - c["v_ly_ref_mps"])))
            out["metrics"] = metrics
        return out

    def write(self, out_dir: str | Path, stem: str = "trajectory") -> tuple[Path, Path]:
        """Write ``<stem>.csv`` (all columns) and ``<stem>.json`` (:meth:`summary`) atomically."""
        out_dir = Path(out_dir)
        csv_path = write_csv_atomic(out_dir / f"{stem}.csv", self.columns, order=TIME_SERIES_COLUMNS)
        json_path = write_json_atomic(out_dir / f"{stem}.json", self.summary())
        return csv_path, json_path


def _effort(c: dict[str, np.ndarray]) -> float:
    """``integral(tau1^2 + tau12^2) dt`` by the trapezoid rule, in N^2 m^2 s."""
    t = c["t_s"]
    if len(t) < 2:
        return 0.0
    y = c["tau1_Nm"] ** 2 + c["tau12_Nm"] ** 2
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def rk4_step(
    model: LegModel, x: np.ndarray, tau: np.ndarray, h: float,
    passive: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """One classical RK4 step of length ``h`` (s) of ``x = (q, v)`` under held actuator torques.

    ``passive(q, v)``, when given, is a state-dependent torque (a spring) added
    to ``tau`` at every stage, i.e. evaluated continuously rather than held.
    """
    # The hot loop of every simulation: call Pinocchio's ABA directly on the
    # model's data with joint torques (T1, T2) = S_ACT tau formed once per step
    # (LegModel.forward_dynamics is the same computation with argument checks).
    pm, pd, aba = model.model, model.data, pin.aba
    T = S_ACT @ tau
    q, v = x[:2], x[2:]
    if passive is None:
        a1 = aba(pm, pd, q, v, T)
        q2, v2 = q + (0.5 * h) * v, v + (0.5 * h) * a1
        a2 = aba(pm, pd, q2, v2, T)
        q3, v3 = q + (0.5 * h) * v2, v + (0.5 * h) * a2
        a3 = aba(pm, pd, q3, v3, T)
        q4, v4 = q + h * v3, v + h * a3
        a4 = aba(pm, pd, q4, v4, T)
    else:
        a1 = aba(pm, pd, q, v, T + S_ACT @ passive(q, v))
        q2, v2 = q + (0.5 * h) * v, v + (0.5 * h) * a1
        a2 = aba(pm, pd, q2, v2, T + S_ACT @ passive(q2, v2))
        q3, v3 = q + (0.5 * h) * v2, v + (0.5 * h) * a2
        a3 = aba(pm, pd, q3, v3, T + S_ACT @ passive(q3, v3))
        q4, v4 = q + h * v3, v + h * a3
        a4 = aba(pm, pd, q4, v4, T + S_ACT @ passive(q4, v4))
    k = h / 6.0
    return np.concatenate((q + k * (v + 2.0 * v2 + 2.0 * v3 + v4), v + k * (a1 + 2.0 * a2 + 2.0 * a3 + a4)))


@dataclass
class StanceRun:
    """Raw samples of one stance (what :func:`integrate_stance` returns).

    ``t_s``, ``q``, ``v``, ``tau`` hold one row per control tick plus a last row
    at the end (event) time with the last applied torque; ``info`` the
    controller's numeric diagnostics per row.
    """

    t_s: list[float]
    q: list[np.ndarray]
    v: list[np.ndarray]
    tau: list[np.ndarray]
    saturated: list[bool]
    info: list[dict[str, float]]
    status: str
    message: str
    rhs_evaluations: int
    ticks: int
    saturations: int

    @property
    def success(self) -> bool:
        return self.status in _SUCCESS


def _event_values(x: np.ndarray, l_m: float, alpha_end: float, lm_min: float, floor_m: float) -> dict[str, float]:
    """Event functions: each positive while the run may go on."""
    th1, th2 = float(x[0]), float(x[1])
    return {
        "kicked_out": th1 + 0.5 * th2 - alpha_end,
        "leg_collapse": 2.0 * l_m * math.cos(0.5 * th2) - lm_min,
        "knee_singular": min(th2 - KNEE_MARGIN_RAD, math.pi - KNEE_MARGIN_RAD - th2),
        "hip_below_floor": l_m * (math.sin(th1) + math.sin(th1 + th2)) - floor_m,
    }


_EVENT_MESSAGES = {
    "kicked_out": "kicked out: the leg angle reached alpha_end = {alpha_end:.4f} rad",
    "leg_collapse": "leg collapse: leg length fell below {lm_min:.3f} m",
    "knee_singular": "knee singular: theta2 left (0, pi) (straight or folded knee)",
    "hip_below_floor": "hip below floor: hip height fell below {floor_m:.3f} m",
}


def integrate_stance(
    model: LegModel,
    controller: Controller,
    q0: np.ndarray,
    v0: np.ndarray,
    *,
    alpha_end_rad: float | None = None,
    control_rate_Hz: float = 1000.0,
    substeps: int | None = DEFAULT_SUBSTEPS,
    max_duration_s: float = 3.0,
    torque_limit_Nm: float | None = None,
    floor_m: float = 0.0,
    min_leg_length_m: float | None = None,
    t0_s: float = 0.0,
    progress: Callable[[float], None] | None = None,
) -> StanceRun:
    """Integrate one stance from ``(q0, v0)`` until an event; see the module docstring.

    The controller is reset with ``(q0, v0)`` and called with the time since
    the start of this stance. Returns the raw samples (times offset by ``t0_s``).
    """
    if not (math.isfinite(control_rate_Hz) and control_rate_Hz > 0):
        raise ValueError(f"control_rate_Hz: must be positive, got {control_rate_Hz!r}")
    substeps = substeps_for(control_rate_Hz, substeps)
    if not (math.isfinite(max_duration_s) and max_duration_s > 0):
        raise ValueError(f"max_duration_s: must be positive, got {max_duration_s!r}")
    if torque_limit_Nm is not None and not torque_limit_Nm > 0:
        raise ValueError(f"torque_limit_Nm: must be positive, got {torque_limit_Nm!r}")
    l = model.params.l_m
    q0 = np.asarray(q0, dtype=float).reshape(2)
    v0 = np.asarray(v0, dtype=float).reshape(2)
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(v0))):
        raise ValueError("start state: must be finite")
    alpha0 = lc.leg_angle_rad(q0[0], q0[1])
    alpha_end = math.pi - alpha0 if alpha_end_rad is None else float(alpha_end_rad)
    lm_min = 0.5 * (model.params.l1_m + model.params.l2_m) if min_leg_length_m is None else float(min_leg_length_m)
    dt = 1.0 / control_rate_Hz
    h = dt / int(substeps)
    n_ticks = int(math.ceil(max_duration_s * control_rate_Hz - 1e-9))
    actuation = controller_actuation(controller)
    lim1 = torque_limit_Nm
    lim12 = None if actuation == "passive-spring" else torque_limit_Nm
    joint_limits = torque_limit_Nm is not None and actuation == "joint"
    passive_fn = getattr(controller, "passive_torque_Nm", None) if actuation == "passive-spring" else None
    passive = None if passive_fn is None else (lambda qq, vv: np.asarray(passive_fn(qq, vv), dtype=float))
    fmt = {"alpha_end": alpha_end, "lm_min": lm_min, "floor_m": floor_m}

    x = np.concatenate((q0, v0))
    ev0 = _event_values(x, l, alpha_end, lm_min, floor_m)
    bad = [k for k, g in ev0.items() if g <= 0.0]
    if bad:
        raise ValueError(f"start state: already past the '{bad[0]}' event ({_EVENT_MESSAGES[bad[0]].format(**fmt)})")

    run = StanceRun([], [], [], [], [], [], "max_duration", "", 0, 0, 0)
    controller.reset(q0.copy(), v0.copy())
    tau_last = np.zeros(2)
    t_local = 0.0
    for k in range(n_ticks):
        t_local = k * dt
        q, v = x[:2].copy(), x[2:].copy()
        failure = None
        try:
            cmd = controller.command(t_local, q, v)
            tau_raw = np.array([float(cmd.tau1_Nm), float(cmd.tau12_Nm)])
        except Exception as exc:  # a controller failure ends the run with its reason, not a traceback
            failure = ("controller_error", f"controller error at t={t_local:.4f} s: {exc}")
        else:
            if not np.all(np.isfinite(tau_raw)):
                failure = ("non_finite_torque", f"controller returned a non-finite torque {tau_raw.tolist()} at t={t_local:.4f} s")
        if failure is not None:
            # Keep the state reached, with the torque applied up to it (none on the first tick),
            # so every run has at least one sample.
            run.status, run.message = failure
            run.t_s.append(t0_s + t_local)
            run.q.append(q)
            run.v.append(v)
            run.tau.append(tau_last)
            run.saturated.append(run.saturated[-1] if run.saturated else False)
            run.info.append({})
            break
        if joint_limits:
            # Joint-torque controllers (a monoarticular knee motor): the limit is on (T1, T2).
            T = S_ACT @ tau_raw
            T_clipped = np.clip(T, -torque_limit_Nm, torque_limit_Nm)
            tau = np.array([T_clipped[0] - T_clipped[1], T_clipped[1]])
            clipped = bool(np.any(T_clipped != T))
        else:
            tau1 = tau_raw[0] if lim1 is None else min(max(tau_raw[0], -lim1), lim1)
            tau12 = tau_raw[1] if lim12 is None else min(max(tau_raw[1], -lim12), lim12)
            tau = np.array([tau1, tau12])
            clipped = bool(tau1 != tau_raw[0] or tau12 != tau_raw[1])
        # A passive element (spring) acts continuously: hold only the active part of the command.
        tau_active = tau if passive is None else tau - passive(q, v)
        sat = clipped or bool(cmd.saturated)
        run.ticks += 1
        run.saturations += int(sat)
        run.t_s.append(t0_s + t_local)
        run.q.append(q)
        run.v.append(v)
        run.tau.append(tau)
        run.saturated.append(sat)
        run.info.append({kk: float(vv) for kk, vv in cmd.info.items() if _is_number(vv)})
        tau_last = tau
        stop = None
        for j in range(int(substeps)):
            x_new = rk4_step(model, x, tau_active, h, passive)
            run.rhs_evaluations += 4
            if not np.all(np.isfinite(x_new)):
                t_fail = t_local + j * h
                stop = ("non_finite_state", f"non-finite state after t={t_fail:.4f} s", x, t_fail)
                break
            ev = _event_values(x_new, l, alpha_end, lm_min, floor_m)
            crossed = [kk for kk, g in ev.items() if g <= 0.0]
            if crossed:
                best = None
                for name in crossed:
                    hs, xs, n_rk4 = _locate(model, x, x_new, tau_active, h, name, l, alpha_end, lm_min, floor_m, passive)
                    run.rhs_evaluations += 4 * n_rk4
                    if best is None or hs < best[0]:
                        best = (hs, xs, name)
                hs, xs, name = best
                t_ev = t_local + j * h + hs
                stop = (name, _EVENT_MESSAGES[name].format(**fmt) + f" at t={t0_s + t_ev:.4f} s", xs, t_ev)
                break
            x = x_new
        if stop is not None:
            name, msg, x_end, t_end = stop
            run.status, run.message = name, msg
            if name != "non_finite_state":
                run.t_s.append(t0_s + t_end)
                run.q.append(x_end[:2].copy())
                run.v.append(x_end[2:].copy())
                run.tau.append(tau_last if passive is None else tau_active + passive(x_end[:2], x_end[2:]))
                run.saturated.append(run.saturated[-1])
                run.info.append(run.info[-1])
            break
        if progress is not None:
            progress(t0_s + t_local + dt)
    else:
        t_end = n_ticks * dt
        run.status = "max_duration"
        run.message = f"no kick-out within max_duration_s = {max_duration_s:g} s"
        run.t_s.append(t0_s + t_end)
        run.q.append(x[:2].copy())
        run.v.append(x[2:].copy())
        run.tau.append(tau_last if passive is None or not run.tau else tau_active + passive(x[:2], x[2:]))
        run.saturated.append(run.saturated[-1] if run.saturated else False)
        run.info.append(run.info[-1] if run.info else {})
    return run


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating, bool, np.bool_))


def _locate(
    model: LegModel, x: np.ndarray, x_end: np.ndarray, tau: np.ndarray, h: float, name: str, l: float,
    alpha_end: float, lm_min: float, floor_m: float,
    passive: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> tuple[float, np.ndarray, int]:
    """Bisect the substep length at which event ``name`` first reaches zero (same RK4, same torque).

    ``x_end`` is the full substep's end state (already past the event). Returns the
    located length, the state there and the number of RK4 steps taken.
    """
    lo, hi = 0.0, h
    x_hi = x_end
    n = 0
    while hi - lo > EVENT_TOL_S and n < 60:
        n += 1
        mid = 0.5 * (lo + hi)
        xm = rk4_step(model, x, tau, mid, passive)
        if _event_values(xm, l, alpha_end, lm_min, floor_m)[name] <= 0.0:
            hi, x_hi = mid, xm
        else:
            lo = mid
    return hi, x_hi, n


def build_trajectory(
    model: LegModel,
    runs: list[StanceRun],
    foot_x_m: list[float],
    *,
    reference: Reference | None,
    status: str,
    message: str,
    counters: dict[str, Any],
    steps: list[dict[str, Any]],
    meta: dict[str, Any],
) -> Trajectory:
    """Assemble the stances of a run into one :class:`Trajectory` (step ``k`` = ``runs[k]``)."""
    t = np.array([tt for r in runs for tt in r.t_s], dtype=float)
    q = np.array([qq for r in runs for qq in r.q], dtype=float).reshape(-1, 2)
    v = np.array([vv for r in runs for vv in r.v], dtype=float).reshape(-1, 2)
    tau = np.array([tt for r in runs for tt in r.tau], dtype=float).reshape(-1, 2)
    step = np.array([k for k, r in enumerate(runs) for _ in r.t_s], dtype=int)
    foot = np.array([foot_x_m[k] for k, r in enumerate(runs) for _ in r.t_s], dtype=float)
    cols = time_series_columns(model, t, q, v, tau, step=step, foot_x_m=foot)
    cols["foot_x_m"] = foot
    if reference is not None and len(t):
        t_local = np.concatenate([np.asarray(r.t_s) - r.t_s[0] for r in runs if r.t_s])
        samples = [reference.sample(float(tt)) for tt in t_local]
        cols["lm_ref_m"] = np.array([s.lm_m for s in samples])
        cols["v_lx_ref_mps"] = np.array([s.v_lx_mps for s in samples])
        cols["v_ly_ref_mps"] = np.array([s.v_ly_mps for s in samples])
    cols["saturated"] = np.array([int(s) for r in runs for s in r.saturated], dtype=int)
    infos = [d for r in runs for d in r.info]
    keys: list[str] = []
    for d in infos:
        for kk in d:
            if kk not in keys and kk not in cols:
                keys.append(kk)
    for kk in keys:
        cols[kk] = np.array([d.get(kk, math.nan) for d in infos], dtype=float)
    return Trajectory(
        columns=cols, success=status in _SUCCESS, status=status, message=message, counters=counters,
        steps=steps, meta=meta,
    )


def _stats(controller: Controller) -> dict[str, Any]:
    try:
        return {k: v for k, v in dict(controller.stats()).items()}
    except Exception as exc:  # stats are diagnostics: never let them end a run
        return {"stats_error": str(exc)}


def simulate_stance(
    model: LegModel,
    controller: Controller,
    q0: np.ndarray,
    v0: np.ndarray,
    *,
    reference: Reference | None = None,
    alpha_end_rad: float | None = None,
    control_rate_Hz: float = 1000.0,
    substeps: int | None = DEFAULT_SUBSTEPS,
    max_duration_s: float = 3.0,
    torque_limit_Nm: float | None = None,
    floor_m: float = 0.0,
    min_leg_length_m: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> Trajectory:
    """Simulate one stance from ``(q0, v0)`` until kick-out or failure.

    Args:
        model: The leg (Pinocchio dynamics).
        controller: Any :class:`~afo_opt.controllers.base.Controller`.
        q0: ``(theta1, theta2)`` at touch-down, rad.
        v0: ``(dtheta1, dtheta2)`` at touch-down, rad/s (joint rates, knee relative).
        reference: The reference the controller tracks; only used to add the
            ``lm_ref_m``, ``v_lx_ref_mps``, ``v_ly_ref_mps`` columns.
        alpha_end_rad: Kick-out leg angle; default ``pi - alpha0`` (mirror of touch-down).
        control_rate_Hz: Controller sampling rate (zero-order hold), Hz.
        substeps: RK4 steps per control period (None: steps of at most ``MAX_STEP_S``).
        max_duration_s: Give up (status ``max_duration``) after this long, s.
        torque_limit_Nm: Per-actuator limit ``|tau| <= limit`` applied by the
            simulator, by the controller's actuation (module docstring).
        floor_m: Hip height below which the run fails, m.
        min_leg_length_m: Leg length below which the leg has collapsed; default ``l1 + l2`` halved.
        progress: Called with the simulated time after each control period.

    Returns:
        A :class:`Trajectory` with status ``kicked_out`` on success.

    Raises:
        ValueError: for invalid options or a start state already past an event.
    """
    run = integrate_stance(
        model, controller, q0, v0, alpha_end_rad=alpha_end_rad, control_rate_Hz=control_rate_Hz, substeps=substeps,
        max_duration_s=max_duration_s, torque_limit_Nm=torque_limit_Nm, floor_m=floor_m,
        min_leg_length_m=min_leg_length_m, progress=progress,
    )
    stats = _stats(controller)
    counters = {"ticks": run.ticks, "saturations": run.saturations, "rhs_evaluations": run.rhs_evaluations, **stats}
    l = model.params.l_m
    t_end = run.t_s[-1] if run.t_s else 0.0
    x_end = lc.hip_position_world_m(run.q[-1][0], run.q[-1][1], l)[0] if run.q else 0.0
    x_start = lc.hip_position_world_m(q0[0], q0[1], l)[0]
    steps = [{
        "step": 0, "t_start_s": 0.0, "t_end_s": t_end, "duration_s": t_end, "status": run.status,
        "mean_speed_mps": (x_end - x_start) / t_end if t_end > 0 else math.nan, "controller_stats": stats,
    }]  # fmt: skip
    meta = {
        "kind": "stance", "controller": getattr(controller, "name", type(controller).__name__),
        "actuation": controller_actuation(controller),
        "control_rate_Hz": control_rate_Hz, "substeps": substeps_for(control_rate_Hz, substeps),
        "torque_limit_Nm": torque_limit_Nm,
        "max_duration_s": max_duration_s, "floor_m": floor_m,
        "q0": np.asarray(q0, float).tolist(), "v0": np.asarray(v0, float).tolist(),
    }  # fmt: skip
    return build_trajectory(
        model, [run], [0.0], reference=reference, status=run.status, message=run.message, counters=counters,
        steps=steps, meta=meta,
    )
