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
        from ..planning.scenario import scenario_at_plan_start

        try:
            plan = Plan.load(plan_path)
        except ValueError as exc:
            fail(f"--plan: {exc}")
        try:
            # From the plan's touch-down, each later foot where the plan puts it.
            scenario = scenario_at_plan_start(scenario, plan)
        except ValueError as exc:
            fail(f"--plan: {plan_path}: {exc}")
        reference = PlanReference(plan)
    return scenario, reference
