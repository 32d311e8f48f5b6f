"""A :class:`~afo_opt.problem_file.Scenario` (problem file) -> a :class:`Plan`.

The one place that reads the ``[plan]`` section (and ``[start]``, ``[model]``,
``[controller]`` for the spring, ``[stance]`` for the default speed); the CLI
and the batch runner both call :func:`plan_from_scenario`.
"""

from __future__ import annotations

import math

from dataclasses import replace
from typing import Any, Callable

from .plan import Plan
from .problems import LegState, PlanOptions, SpringSpec, plan_periodic_step, plan_stance

__all__ = ["options_from_scenario", "spring_from_scenario", "plan_from_scenario"]


def options_from_scenario(scenario: Any) -> PlanOptions:
    """:class:`PlanOptions` of a scenario's ``[plan]`` section."""
    s = scenario.plan
    return PlanOptions(
        intervals=s.intervals,
        transcription=s.transcription,
        solver=s.solver,
        torque_limit_Nm=s.torque_limit_Nm,
        w1=s.w1,
        w12=s.w12,
        w_work=s.w_work,
        w_rate=s.w_rate,
        knee_bounds_rad=(s.knee_min_rad, s.knee_max_rad),
        leg_length_bounds_frac=(s.lm_min_frac, s.lm_max_frac) if s.leg_length_constraint else None,
        friction_mu=s.friction_mu if s.friction_cone else None,
        unilateral=s.unilateral,
        hip_min_y_m=s.hip_min_y_m if s.hip_floor_constraint else None,
        tol=s.tol,
        max_iter=s.max_iter,
        codegen=s.codegen,
    )


def spring_from_scenario(scenario: Any, passive: bool | None = None, optimize: bool | None = None) -> SpringSpec | None:
    """The passive spring (``[controller]`` values, ``[plan]`` bounds), or None when ``tau12`` is active."""
    s = scenario.plan
    optimize = s.optimize_spring if optimize is None else optimize
    passive = (s.passive or optimize) if passive is None else (passive or optimize)
    if not passive:
        return None
    c = scenario.controller
    return SpringSpec(
        K_fix_Nmprad=c.K_fix_Nmprad,
        theta12_0_rad=c.theta12_0_rad,
        optimize=bool(optimize),
        K_bounds_Nmprad=(s.K_min_Nmprad, s.K_max_Nmprad),
        theta12_0_bounds_rad=(s.theta12_0_min_rad, s.theta12_0_max_rad),
    )


def plan_from_scenario(
    scenario: Any,
    *,
    kind: str | None = None,
    speed_mps: float | None = None,
    passive: bool | None = None,
    optimize_spring: bool | None = None,
    options: PlanOptions | None = None,
    guess: Plan | str | None = None,
    progress: Callable[[str], None] | None = None,
    **option_overrides: Any,
) -> Plan:
    """Solve the scenario's planning problem (``[plan] kind``), with optional overrides."""
    s = scenario.plan
    opts = options or options_from_scenario(scenario)
    if option_overrides:
        opts = replace(opts, **option_overrides)
    spring = spring_from_scenario(scenario, passive, optimize_spring)
    params = scenario.leg_params()
    kind = kind or s.kind
    if kind == "periodic-step":
        v = speed_mps if speed_mps is not None else (s.speed_mps if s.speed_mps is not None else scenario.stance.speed_mps)
        return plan_periodic_step(
            params, v, step_time_s=s.step_time_s, step_time_bounds_s=tuple(s.step_time_bounds_s), options=opts,
            spring=spring, guess=guess, progress=progress,
        )  # fmt: skip
    if kind != "stance":
        raise ValueError(f"plan.kind: unknown {kind!r}")
    st = scenario.start
    start = LegState(st.theta1_rad, st.theta2_rad, st.dtheta1_radps, st.dtheta12_radps)
    end = None
    if s.end_theta1_rad is not None:
        end = LegState(s.end_theta1_rad, s.end_theta2_rad, s.end_dtheta1_radps, s.end_dtheta12_radps)
    duration = s.duration_s if s.duration_s is not None else (tuple(s.duration_bounds_s) if s.duration_bounds_s else None)
    end_angle = s.end_leg_angle_rad
    if end is None and end_angle is None:
        end_angle = math.pi - start.alpha_rad  # kick-out at the mirrored leg angle (CONVENTIONS.md)
    # No duration given: plan_stance frees it within DEFAULT_STANCE_DURATION_BOUNDS_S.
    return plan_stance(
        params, start, end, duration, end_leg_angle_rad=end_angle if end is None else None, options=opts,
        spring=spring, guess=guess, progress=progress,
    )  # fmt: skip


def scenario_at_plan_start(scenario: Any, plan: Plan) -> Any:
    """The scenario walking the plan's gait geometry: it starts at the plan's touch-down state and
    places each later foot at the plan's touch-down leg inclination (``walk.touchdown_phi1_rad``,
    eq 25), validated again. A time-indexed plan is a reference only from its own start.

    Raises:
        ValueError: the plan did not succeed, or it was made for another leg length.
    """
    from ..problem_file import parse_problem

    if not plan.success:
        raise ValueError(f"the plan did not succeed (status {plan.status}); its values are not a reference")
    if abs(plan.params.l_m - scenario.leg_params().l_m) > 1e-12:
        raise ValueError(f"the plan is for l = {plan.params.l_m} m but the scenario's leg has l = {scenario.leg_params().l_m} m")
    p0 = plan.sample(0.0)
    data = scenario.model_dump()
    data["start"] = {
        "theta1_rad": float(p0.q[0]), "theta2_rad": float(p0.q[1]),
        "dtheta1_radps": float(p0.v[0]), "dtheta12_radps": float(p0.v[0] + p0.v[1]),
    }  # fmt: skip
    data["walk"]["touchdown_phi1_rad"] = 0.5 * math.pi - float(p0.q[0] + 0.5 * p0.q[1])
    return parse_problem(data, "plan start")
