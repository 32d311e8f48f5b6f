"""Multi-step walking (Section V): stances under a stance controller, joined by leg changes.

Each stance runs under the chosen controller until it kicks out (the leg angle
reaches the mirror of its touch-down value, ``alpha = pi - alpha0``). At kick-out:

1. the Mono-Bi state becomes the pendulum state ``(r, phi1, dr, dphi1)`` (eq 25-28),
2. the foot-placement law gives the inter-leg angle ``u_D`` (eq 19 in the
   deviation form of erratum E5) with gains from pole assignment on the step
   map (eq 18 with E3, eq 20),
3. the leg-change map gives the new leg's state (eq 21-24 with E4: hip
   position and velocity continuous), and eq 25-28 inverted give the new
   Mono-Bi state (knee forward),
4. the world ``x`` of the new stance foot is set so that ``hip_x_m`` is
   continuous: ``foot_new = hip_x - r_st sin(phi_st)``.

Nominal step (:class:`StepPlan`, documented choices, not in the paper):

- ``phi_r`` (the inter-leg angle of the periodic gait) defaults to twice the
  start posture's inclination, ``2 (alpha0 - pi/2)`` (0.858 rad for the paper's
  ``(1.8, 0.4)``): the symmetric step the paper's stance makes.
- ``r = lm_ref`` and ``b = sqrt(g / (r + l))`` with ``l`` the upper-body COM
  offset (0 for the Mono-Bi leg, CONVENTIONS.md).
- ``T = r phi_r / v_ref``: the time the hip needs to sweep ``phi_r`` at the
  reference speed.
- Fixed point (E5): ``(phi_r / 2, dphi*)``. With ``fixed_point="stance"``
  (default) ``dphi* = v_ref / r``, the end-of-step rate of the gait the stance
  controller actually produces (it regulates the speed, so the free
  pendulum's dynamics are not the stance's). ``fixed_point="pendulum"`` uses
  the free pendulum's periodic orbit of eq 18
  (:func:`afo_opt.step_to_step.fixed_point`); its ``dphi*`` is about 1.4x
  larger than ``v_ref / r``, which biases ``u_D`` short when the stance holds
  ``v_ref``.

The poles ``step_poles`` (default deadbeat ``(0, 0)``) are those of the
linear step map ``A - B h`` (eq 18-20), which :func:`closed_loop_step_matrix`
returns for tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import leg_coords as lc
from .controllers.base import Controller, Reference, controller_actuation
from .gains import StepGains, step_gains_from_poles
from .leg_coords import SingularPostureError
from .model import LegModel
from .simulate import DEFAULT_SUBSTEPS, StanceRun, Trajectory, _stats, build_trajectory, integrate_stance, substeps_for
from .step_to_step import (
    PendulumState,
    fixed_point,
    foot_placement_rad,
    leg_change,
    leg_from_pendulum,
    pendulum_from_leg,
    pendulum_rate_radps,
    step_matrices,
)

__all__ = [
    "WalkOptions",
    "StepPlan",
    "plan_step",
    "closed_loop_step_matrix",
    "simulate_walk",
    "simulate_scenario",
    "scenario_start_state",
    "start_velocity",
]


@dataclass(frozen=True)
class WalkOptions:
    """What a walk needs besides the model and the controller.

    Attributes:
        steps: Number of stances (``steps - 1`` leg changes).
        speed_mps: Reference forward speed ``v_ref``, m/s.
        step_poles: Closed-loop poles of the step map (eq 20), inside (-1, 1).
        upper_body_com_m: ``l`` of ``b^2 = g / (r + l)``, m.
        fixed_point: ``"stance"`` or ``"pendulum"`` (see the module docstring).
        step_angle_rad: Nominal inter-leg angle ``phi_r``; None = from the start posture.
        touchdown_phi1_rad: When set, every new foot is placed so that the new leg's inclination
            is this value (``u_D = phi1_end - touchdown_phi1``) instead of by eq 19: the foot
            placement of a planned gait (``afo-opt compare --plan``).
        control_rate_Hz, substeps, torque_limit_Nm, floor_m, min_leg_length_m:
            Passed to each stance (:func:`afo_opt.simulate.integrate_stance`).
        max_stance_s: Longest allowed stance, s.
    """

    steps: int = 10
    speed_mps: float = 1.0
    step_poles: tuple[float, float] = (0.0, 0.0)
    upper_body_com_m: float = 0.0
    fixed_point: str = "stance"
    step_angle_rad: float | None = None
    touchdown_phi1_rad: float | None = None
    control_rate_Hz: float = 1000.0
    substeps: int | None = DEFAULT_SUBSTEPS
    torque_limit_Nm: float | None = None
    floor_m: float = 0.0
    min_leg_length_m: float | None = None
    max_stance_s: float = 3.0

    @classmethod
    def from_scenario(cls, scenario, steps: int | None = None) -> "WalkOptions":
        """Options from a :class:`afo_opt.problem_file.Scenario` (``steps`` overrides ``walk.steps``)."""
        st, w = scenario.stance, scenario.walk
        return cls(
            steps=int(w.steps if steps is None else steps), speed_mps=st.speed_mps, step_poles=tuple(w.step_poles),
            upper_body_com_m=w.upper_body_com_m, fixed_point=w.fixed_point, step_angle_rad=w.step_angle_rad,
            touchdown_phi1_rad=w.touchdown_phi1_rad,
            control_rate_Hz=st.control_rate_Hz, substeps=st.substeps, torque_limit_Nm=st.torque_limit_Nm,
            floor_m=st.floor_m, min_leg_length_m=st.min_leg_length_m, max_stance_s=st.max_duration_s,
        )


@dataclass(frozen=True)
class StepPlan:
    """The nominal step and the foot-placement gains (see the module docstring).

    Attributes:
        phi_r_rad: Inter-leg angle of the periodic gait, rad.
        r_m: Pendulum length (``lm_ref``), m.
        b_radps: ``sqrt(g / (r + l))``, 1/s.
        T_s: Nominal step time, s.
        dphi_star_radps: End-of-step inclination rate at the fixed point, rad/s.
        gains: ``(h1, h2)`` of eq 20.
        poles: The assigned poles.
    """

    phi_r_rad: float
    r_m: float
    b_radps: float
    T_s: float
    dphi_star_radps: float
    gains: StepGains
    poles: tuple[float, float]

    def as_dict(self) -> dict[str, float]:
        return {
            "phi_r_rad": self.phi_r_rad, "r_m": self.r_m, "b_radps": self.b_radps, "T_s": self.T_s,
            "dphi_star_radps": self.dphi_star_radps, "h1": self.gains.h1, "h2_s": self.gains.h2,
            "poles": list(self.poles),
        }  # fmt: skip


def plan_step(model: LegModel, options: WalkOptions, q0: np.ndarray) -> StepPlan:
    """Nominal step and gains for a walk starting at posture ``q0``."""
    p = model.params
    if options.step_angle_rad is not None:
        phi_r = float(options.step_angle_rad)
    else:
        phi_r = -2.0 * lc.leg_inclination_rad(float(q0[0]), float(q0[1]))
        if not phi_r > 0.0:
            raise ValueError(
                "step_angle_rad: the start posture has the hip ahead of the ankle, so the nominal step "
                "cannot be taken from it; give walk.step_angle_rad"
            )
    r = p.lm_ref_m
    b = pendulum_rate_radps(p.g_mps2, r, options.upper_body_com_m)
    T = r * phi_r / options.speed_mps
    if options.fixed_point == "stance":
        dphi_star = options.speed_mps / r
    elif options.fixed_point == "pendulum":
        dphi_star = fixed_point(phi_r, b, T)[1]
    else:
        raise ValueError(f"fixed_point: 'stance' or 'pendulum', got {options.fixed_point!r}")
    l1, l2 = options.step_poles
    gains = step_gains_from_poles(l1, l2, b, T)
    return StepPlan(phi_r, r, b, T, dphi_star, gains, (float(l1), float(l2)))


def closed_loop_step_matrix(plan: StepPlan) -> np.ndarray:
    """``A - B h`` of the step map (eq 18) under the foot-placement feedback (eq 19/E5, 20)."""
    A, B = step_matrices(plan.b_radps, plan.T_s)
    return A - np.outer(B, [plan.gains.h1, plan.gains.h2])


def start_velocity(q0: np.ndarray, v_ly_mps: float, l_m: float, v_lx_mps: float = 0.0) -> np.ndarray:
    """Joint rates ``(dtheta1, dtheta2)`` giving the hip leg-frame velocity ``(v_lx, v_ly)`` at ``q0``."""
    d1, d12 = lc.joint_rates_from_leg_velocity(float(q0[1]), v_lx_mps, v_ly_mps, l_m)
    return np.array(lc.relative_rates(d1, d12))


def _pend_dict(s: PendulumState) -> dict[str, float]:
    return {"r_m": s.r_m, "phi1_rad": s.phi1_rad, "dr_mps": s.dr_mps, "dphi1_radps": s.dphi1_radps}


def _stats_delta(after: dict[str, Any], before: dict[str, Any]) -> dict[str, Any]:
    """Counter differences; non-additive entries (means, maxima) are kept as read at the end."""
    out = {}
    for key, value in after.items():
        b = before.get(key)
        additive = not any(word in key for word in ("mean", "max", "min"))
        out[key] = value - b if additive and isinstance(value, (int, float)) and isinstance(b, (int, float)) else value
    return out


def simulate_walk(
    model: LegModel,
    controller: Controller,
    options: WalkOptions | Any,
    steps: int | None = None,
    *,
    q0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    reference: Reference | None = None,
    progress: Callable[[int, float], None] | None = None,
) -> Trajectory:
    """Walk ``steps`` stances with leg changes between them (Section V).

    Args:
        model: The leg.
        controller: Any stance controller (reset at every stance).
        options: :class:`WalkOptions`, or a ``Scenario`` (converted by :meth:`WalkOptions.from_scenario`).
        steps: Number of stances; overrides ``options.steps``.
        q0, v0: First touch-down state (default: the paper posture ``(1.8, 0.4)`` at rest).
        reference: Added as reference columns (the controller has its own).
        progress: Called with ``(step, simulated time)`` after each stance.

    Returns:
        A :class:`Trajectory` with ``step`` counted in its table, status
        ``completed`` when all stances kicked out, else the failing stance's
        status (or ``leg_change_failed``), with the data up to the failure.
        ``steps`` records hold ``duration_s``, ``mean_speed_mps``, ``u_D_rad``
        and the pendulum states before and after each leg change.
    """
    if not isinstance(options, WalkOptions):
        if q0 is None and getattr(options, "start", None) is not None:
            q0, v0 = scenario_start_state(options)
        options = WalkOptions.from_scenario(options, steps)
    n_steps = int(options.steps if steps is None else steps)
    if n_steps < 1:
        raise ValueError(f"steps: must be >= 1, got {n_steps!r}")
    l = model.params.l_m
    q = np.array([1.8, 0.4]) if q0 is None else np.asarray(q0, dtype=float).reshape(2)
    v = np.zeros(2) if v0 is None else np.asarray(v0, dtype=float).reshape(2)
    plan = plan_step(model, options, q)
    runs: list[StanceRun] = []
    feet: list[float] = []
    records: list[dict[str, Any]] = []
    foot_x = 0.0
    t0 = 0.0
    status, message = "completed", f"walked {n_steps} steps"
    for k in range(n_steps):
        stats_before = _stats(controller)
        hip_x0 = foot_x + lc.hip_position_world_m(q[0], q[1], l)[0]
        try:
            run = integrate_stance(
                model, controller, q, v, control_rate_Hz=options.control_rate_Hz, substeps=options.substeps,
                max_duration_s=options.max_stance_s, torque_limit_Nm=options.torque_limit_Nm,
                floor_m=options.floor_m, min_leg_length_m=options.min_leg_length_m, t0_s=t0,
            )
        except ValueError as exc:
            if k == 0:
                raise  # a bad first start state is the caller's input error
            status, message = "leg_change_failed", f"step {k} cannot start from the leg change: {exc}"
            break
        runs.append(run)
        feet.append(foot_x)
        q_end, v_end = run.q[-1], run.v[-1]
        t_end = run.t_s[-1]
        hip_x1 = foot_x + lc.hip_position_world_m(q_end[0], q_end[1], l)[0]
        dur = t_end - t0
        rec: dict[str, Any] = {
            "step": k, "t_start_s": t0, "t_end_s": t_end, "duration_s": dur, "status": run.status,
            "foot_x_m": foot_x, "mean_speed_mps": (hip_x1 - hip_x0) / dur if dur > 0 else math.nan,
            # This stance's share of the controller's lifetime counters.
            "controller_stats": _stats_delta(_stats(controller), stats_before),
        }  # fmt: skip
        records.append(rec)
        if progress is not None:
            progress(k, t_end)
        if not run.success:
            status, message = run.status, f"step {k}: {run.message}"
            break
        if k == n_steps - 1:
            break
        end = pendulum_from_leg(q_end[0], q_end[1], v_end[0], v_end[1], l)
        if options.touchdown_phi1_rad is not None:
            u_D = end.phi1_rad - options.touchdown_phi1_rad
        else:
            u_D = foot_placement_rad(end.phi1_rad, end.dphi1_radps, plan.phi_r_rad, plan.dphi_star_radps, plan.gains)
        rec["u_D_rad"] = u_D
        rec["pendulum_end"] = _pend_dict(end)
        try:
            new = leg_change(end, u_D)
            th1, th2, d1, d2 = leg_from_pendulum(new, l)
        except (ValueError, SingularPostureError) as exc:
            status, message = "leg_change_failed", f"leg change after step {k} (u_D = {u_D:.4f} rad): {exc}"
            break
        if not new.phi1_rad < 0.0:
            status = "leg_change_failed"
            message = (f"leg change after step {k}: u_D = {u_D:.4f} rad puts the new foot under or ahead of the hip "
                       f"(phi_st = {new.phi1_rad:.4f} rad >= 0), so the next stance has no touch-down to mirror")
            break
        rec["pendulum_start_next"] = _pend_dict(new)
        hip_x_world = foot_x + end.r_m * math.sin(end.phi1_rad)
        foot_x = hip_x_world - new.r_m * math.sin(new.phi1_rad)
        q, v = np.array([th1, th2]), np.array([d1, d2])
        t0 = t_end
    stats = _stats(controller)
    counters = {
        "ticks": sum(r.ticks for r in runs), "saturations": sum(r.saturations for r in runs),
        "rhs_evaluations": sum(r.rhs_evaluations for r in runs),
        "leg_changes": sum(1 for r in records if "pendulum_start_next" in r), **stats,
    }  # fmt: skip
    meta = {
        "kind": "walk", "controller": getattr(controller, "name", type(controller).__name__),
        "actuation": controller_actuation(controller),
        "steps_requested": n_steps, "speed_mps": options.speed_mps, "control_rate_Hz": options.control_rate_Hz,
        "substeps": substeps_for(options.control_rate_Hz, options.substeps), "torque_limit_Nm": options.torque_limit_Nm, "fixed_point": options.fixed_point,
        "step_plan": plan.as_dict(),
    }  # fmt: skip
    return build_trajectory(
        model, runs, feet, reference=reference, status=status, message=message, counters=counters, steps=records,
        meta=meta,
    )


def scenario_start_state(scenario) -> tuple[np.ndarray, np.ndarray]:
    """``(q0, v0)`` of a scenario's ``[start]`` section (joint rates, knee relative)."""
    s = scenario.start
    return (
        np.array([s.theta1_rad, s.theta2_rad], dtype=float),
        np.array([s.dtheta1_radps, s.dtheta12_radps - s.dtheta1_radps], dtype=float),
    )


def simulate_scenario(
    scenario,
    kind: str | None = None,
    steps: int | None = None,
    *,
    model: LegModel | None = None,
    reference: Reference | None = None,
    progress: Callable[[int, float], None] | None = None,
) -> Trajectory:
    """Run a scenario end to end: its model, start state and controller (``kind`` overrides
    ``controller.kind``); a stance when ``steps`` (default ``walk.steps``) is 1, else a walk.

    The one call the CLI, ``reproduce`` and comparisons share. Raises ``ValueError``
    for an unknown controller kind or invalid options.
    """
    from .controllers.factory import default_reference, make_controller
    from .simulate import simulate_stance

    model = model if model is not None else LegModel.from_params(scenario.leg_params())
    reference = reference if reference is not None else default_reference(model, scenario)
    controller = make_controller(kind or scenario.controller.kind, model, scenario, reference)
    n_steps = int(scenario.walk.steps if steps is None else steps)
    q0, v0 = scenario_start_state(scenario)
    if n_steps == 1:
        st = scenario.stance
        return simulate_stance(
            model, controller, q0, v0, reference=reference, alpha_end_rad=st.kick_out_alpha_rad,
            control_rate_Hz=st.control_rate_Hz, substeps=st.substeps, max_duration_s=st.max_duration_s,
            torque_limit_Nm=st.torque_limit_Nm, floor_m=st.floor_m, min_leg_length_m=st.min_leg_length_m,
            progress=None if progress is None else (lambda t: progress(0, t)),
        )  # fmt: skip
    return simulate_walk(
        model, controller, WalkOptions.from_scenario(scenario, n_steps), q0=q0, v0=v0, reference=reference,
        progress=progress,
    )
