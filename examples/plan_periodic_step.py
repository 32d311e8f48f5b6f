"""Periodic steps at several speeds (Section V leg change with E4), checked through step_to_step.

For each mean speed the planner finds one stance whose end state, mapped through
the leg change (continuous hip position and velocity, new foot one step ahead),
is its own start state. The check uses afo_opt.step_to_step (eq 21-28) directly.
Writes the 1.0 m/s plan under out/plan_periodic_step/.

Run: python examples/plan_periodic_step.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afo_opt.planning import PlanOptions, plan_periodic_step
from afo_opt.planning.diagnostics import plot_plan
from afo_opt.step_to_step import leg_change, leg_from_pendulum, pendulum_from_leg


def periodicity_error(plan) -> float:
    l = plan.params.l_m
    end, start = pendulum_from_leg(*plan.x[-1], l), pendulum_from_leg(*plan.x[0], l)
    new = leg_change(end, end.phi1_rad - start.phi1_rad)
    return float(np.max(np.abs(np.array(leg_from_pendulum(new, l)) - plan.x[0])))


def main() -> None:
    opts = PlanOptions(intervals=40)
    print(f"{'V m/s':>6} {'status':16s} {'T s':>6} {'d m':>6} {'effort':>10} {'peak tau1':>9} {'periodic err':>12} {'ms':>6}")
    plans = {}
    for v in (0.6, 0.8, 1.0, 1.2, 1.4):
        p = plan_periodic_step(speed_mps=v, step_time_s=0.6, options=opts)
        plans[v] = p
        print(
            f"{v:6.2f} {p.status:16s} {p.duration_s:6.3f} {p.step_length_m:6.3f} {p.objective:10.1f} "
            f"{p.metrics['peak_abs_tau1_Nm']:9.1f} {periodicity_error(p):12.1e} {p.solve_time_s * 1e3:6.1f}"
        )
    free = plan_periodic_step(speed_mps=1.0, options=opts)
    print(f"free step time at 1.0 m/s: T = {free.duration_s:.3f} s, active: {free.active_constraints}")
    out = Path("out") / "plan_periodic_step"
    plans[1.0].write(out)
    plot_plan(plans[1.0], out / "plan.png")
    print(f"wrote {out}/")


if __name__ == "__main__":
    main()
