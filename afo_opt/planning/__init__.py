"""Trajectory design by direct collocation on the Pinocchio dynamics (issue 4).

Modules: :mod:`.transcription` (Hermite-Simpson, trapezoidal), :mod:`.problems`
(stance, periodic step, passive spring and co-design), :mod:`.guess`,
:mod:`.plan` (the :class:`Plan` result and its files), :mod:`.diagnostics`
(interval re-simulation, plots). See ``docs/planning.md``.
"""

from .plan import Plan, PlanSample
from .problems import (
    LegState,
    PlanningError,
    PlanOptions,
    SpringSpec,
    clear_cache,
    plan_periodic_step,
    plan_stance,
    stance_1_0,
)

__all__ = [
    "Plan",
    "PlanSample",
    "LegState",
    "PlanOptions",
    "PlanningError",
    "SpringSpec",
    "clear_cache",
    "plan_periodic_step",
    "plan_stance",
    "stance_1_0",
]
