"""The QP controller's options of ``afo-opt simulate``: ``--qp-solver`` and ``--plan``."""

from __future__ import annotations

from pathlib import Path

from ._app import fail


def apply_qp_options(scenario, qp_solver: str | None, plan_path: Path | None):
    """``(scenario, reference)`` with the solver set and, for a plan, its start state and reference.

    Bad input (unknown solver, missing or malformed plan, failed plan) is a one-line error, exit 2.
    """
    from .simulate import scenario_with_overrides

    if qp_solver is not None:
        from ..controllers.qp import available_qp_solvers

        names = available_qp_solvers()
        if qp_solver not in names:
            fail(f"--qp-solver: unknown or not installed {qp_solver!r}; available: {', '.join(names)}")
        scenario = scenario_with_overrides(scenario, qp={"solver": qp_solver})
    reference = None
    if plan_path is not None:
        from ..controllers.plan_reference import PlanReference
        from ..planning.plan import Plan

        try:
            plan = Plan.load(plan_path)
        except ValueError as exc:
            fail(f"--plan: {exc}")
        if not plan.success:
            fail(f"--plan: {plan_path} is a failed plan (status {plan.status}); its values are not a reference")
        p0 = plan.sample(0.0)
        if abs(plan.params.l_m - scenario.leg_params().l_m) > 1e-12:
            fail(f"--plan: planned for l = {plan.params.l_m} m but the scenario's leg has l = {scenario.leg_params().l_m} m")
        scenario = scenario_with_overrides(
            scenario,
            start={"theta1_rad": float(p0.q[0]), "theta2_rad": float(p0.q[1]), "dtheta1_radps": float(p0.v[0]),
                   "dtheta12_radps": float(p0.v[0] + p0.v[1])},
        )  # fmt: skip
        reference = PlanReference(plan)
    return scenario, reference
