"""Controllers side by side on one scenario (``afo-opt compare``).

Every variant starts from the same state, walks the same number of steps at
the same speed under the same torque limit, and is scored by the one metrics
function (:func:`afo_opt.metrics.compute_metrics`). A variant that falls is a
result (its row says why), not an error.

Variants:

- ``qp``: the OSQP tracking QP; it tracks a planned step when a plan is given
  (feed-forward plus the leg-coordinate PD law), else the constant-speed
  reference.
- ``qp-passive``: the same QP with ``tau12`` fixed to the passive spring.
- ``pd``: the paper's leg-coordinate PD law (eq 9-12).
- ``passive``: the paper's passive spring with the variable gain (eq 13-15, E2).
- ``cartesian``: the conventional world-frame PD through the joint Jacobian.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from .metrics import RunMetrics, metrics_of
from .results import write_csv_atomic, write_json_atomic

__all__ = ["VARIANTS", "VariantResult", "Comparison", "compare_scenario"]

#: Every variant, in the order the table shows them.
VARIANTS: tuple[str, ...] = ("qp", "qp-passive", "pd", "passive", "cartesian")

@dataclass(frozen=True)
class VariantResult:
    """One variant's run.

    Attributes:
        name: The variant (a controller kind).
        metrics: Its metrics; None only when the run could not start (see ``error``).
        trajectory: The simulated run (a :class:`afo_opt.simulate.Trajectory`), None if it could not start.
        error: Why the run could not start (bad controller options), else empty.
        wall_time_s: Wall-clock time of the run, in seconds (in ``compare.json``'s timing,
            not in ``compare.csv``, which stays byte-identical for the same inputs).
        tracks_plan: Whether this variant tracked the plan rather than the constant-speed reference.
    """

    name: str
    metrics: RunMetrics | None
    trajectory: Any = None
    error: str = ""
    wall_time_s: float = 0.0
    tracks_plan: bool = False

    @property
    def success(self) -> bool:
        return self.metrics is not None and self.metrics.success

    def row(self) -> dict[str, Any]:
        """The variant's row of ``compare.csv`` (variant, metrics, wall time)."""
        row: dict[str, Any] = {"variant": self.name, "tracks_plan": self.tracks_plan}
        if self.metrics is not None:
            row.update(self.metrics.as_row())
        else:
            row.update({name: math.nan for name in RunMetrics.__dataclass_fields__})
            row.update(success=False, status="not_run", message=self.error, steps=0, qp_fallbacks=0)
        return row


@dataclass(frozen=True)
class Comparison:
    """All variants on one scenario.

    Attributes:
        scenario: The scenario every variant ran (:class:`afo_opt.problem_file.Scenario`).
        results: One :class:`VariantResult` per variant, in the requested order.
        plan_summary: Summary of the plan the ``qp`` variant tracked, or None.
    """

    scenario: Any
    results: tuple[VariantResult, ...]
    plan_summary: dict[str, Any] | None = None

    def rows(self) -> list[dict[str, Any]]:
        return [r.row() for r in self.results]

    def as_row(self) -> dict[str, Any]:
        """One flat row for batch studies: ``<variant>.<metric>`` for every variant (no wall times)."""
        out: dict[str, Any] = {
            "success": all(r.success for r in self.results),
            "message": ", ".join(f"{r.name}: {r.row()['status']}" for r in self.results),
        }
        for r in self.results:
            for key, value in r.row().items():
                if key not in ("variant", "message"):
                    out[f"{r.name}.{key}"] = value
        return out

    def write(self, out_dir: str | Path, *, plots: bool = True) -> dict[str, Path]:
        """Write ``compare.csv``, ``compare.json``, each variant's ``<variant>.csv/.json`` and overlays.

        Every file is written atomically; earlier files of variants not in
        this comparison are left alone.
        """
        out_dir = Path(out_dir)
        written: dict[str, Path] = {}
        for r in self.results:
            if r.trajectory is not None:
                csv_path, json_path = r.trajectory.write(out_dir, r.name)
                written[f"{r.name}.csv"] = csv_path
                written[f"{r.name}.json"] = json_path
        rows = self.rows()
        columns = {key: [row[key] for row in rows] for key in rows[0]}
        written["compare.csv"] = write_csv_atomic(out_dir / "compare.csv", columns)
        sc = self.scenario
        written["compare.json"] = write_json_atomic(
            out_dir / "compare.json",
            {
                "scenario": sc.name,
                "speed_mps": sc.stance.speed_mps,
                "steps": sc.walk.steps,
                "torque_limit_Nm": sc.stance.torque_limit_Nm,
                "K_fix_Nmprad": sc.controller.K_fix_Nmprad,
                "theta12_0_rad": sc.controller.theta12_0_rad,
                "plan": self.plan_summary,
                "variants": rows,
                "timing": {"wall_time_s": {r.name: r.wall_time_s for r in self.results}},
            },
        )
        if plots:
            from .plots import compare_overlays

            written.update(compare_overlays(self, out_dir))
        return written


def compare_scenario(
    scenario: Any,
    variants: Sequence[str] = VARIANTS,
    *,
    plan: Any = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> Comparison:
    """Run every variant on ``scenario`` (its start, speed, steps, limits and spring).

    Args:
        scenario: A validated :class:`afo_opt.problem_file.Scenario`.
        variants: Controller kinds to run, from :data:`VARIANTS`.
        plan: A successful :class:`afo_opt.planning.Plan`; the ``qp`` variant
            then tracks it (each stance from the plan's start time) instead of
            the constant-speed reference, and every variant walks the planned gait's
            geometry: it starts from the plan's touch-down state and places each new
            foot at the plan's touch-down leg inclination (a time-indexed plan is a
            reference only from its own start).
        progress: Called as ``progress(variant, index, total)`` before each run.

    Raises:
        ValueError: an unknown variant, or a plan that did not succeed.
    """
    from .controllers.factory import controller_kinds, default_reference
    from .controllers.plan_reference import PlanReference
    from .model import LegModel
    from .walking import simulate_scenario

    unknown = [v for v in variants if v not in VARIANTS or v not in controller_kinds()]
    if unknown:
        raise ValueError(f"unknown variant {unknown[0]!r}; valid: {', '.join(VARIANTS)}")
    if not variants:
        raise ValueError("no variant to compare")

    if plan is not None:
        from .planning.scenario import scenario_at_plan_start

        scenario = scenario_at_plan_start(scenario, plan)
    params = scenario.leg_params()
    model = LegModel.from_params(params)
    results = []
    for index, name in enumerate(variants):
        if progress is not None:
            progress(name, index, len(variants))
        tracks_plan = plan is not None and name == "qp"
        reference = PlanReference(plan) if tracks_plan else default_reference(model, scenario)
        t0 = time.perf_counter()
        try:
            traj = simulate_scenario(scenario, name, model=model, reference=reference)
        except ValueError as exc:  # options this controller rejects: a row, not a crash
            results.append(VariantResult(name, None, error=str(exc), tracks_plan=tracks_plan))
            continue
        metrics = metrics_of(traj, scenario)
        results.append(
            VariantResult(name, metrics, traj, wall_time_s=time.perf_counter() - t0, tracks_plan=tracks_plan)
        )
    return Comparison(scenario, tuple(results), plan.summary() if plan is not None else None)
