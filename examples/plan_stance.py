"""Trajectory design of the canonical stance `stance-1.0` (CONVENTIONS.md), both transcriptions.

Solves problems/stance-1.0.toml with Hermite-Simpson (IPOPT and fatrop) and the
trapezoidal rule, checks each plan (Pinocchio defects, per-interval replay),
samples it as a tracker would, and writes it under out/plan_stance/.

Run: python examples/plan_stance.py
"""

from __future__ import annotations

from pathlib import Path

from afo_opt.planning import Plan
from afo_opt.planning.diagnostics import plot_plan, replay_intervals
from afo_opt.planning.scenario import plan_from_scenario
from afo_opt.problem_file import load_problem

PROBLEM = Path(__file__).resolve().parent.parent / "problems" / "stance-1.0.toml"


def main() -> None:
    scenario = load_problem(PROBLEM)
    print(f"{'transcription':16s} {'solver':7s} {'status':16s} {'iter':>4s} {'objective':>12s} {'defect':>9s} {'replay':>9s}")
    for transcription, solver in (("hermite-simpson", "ipopt"), ("hermite-simpson", "fatrop"), ("trapezoidal", "ipopt")):
        plan = plan_from_scenario(scenario, transcription=transcription, solver=solver)
        replay = replay_intervals(plan).max()
        print(
            f"{transcription:16s} {solver:7s} {plan.status:16s} {plan.iterations:4d} {plan.objective:12.4f} "
            f"{abs(plan.defects()).max():9.1e} {replay:9.1e}"
        )
    plan = plan_from_scenario(scenario)
    out = Path("out") / "plan_stance"
    plan.write(out)
    plot_plan(plan, out / "plan.png")
    back = Plan.load(out)
    s = back.sample(0.5 * back.duration_s)
    print(f"mid-stance: q = {s.q.round(4)}, v = {s.v.round(4)}, tau = {s.tau.round(2)} N m; wrote {out}/")


if __name__ == "__main__":
    main()
