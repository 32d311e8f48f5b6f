"""Orthosis design question: which biarticular spring makes the ankle motor's effort smallest at 1 m/s?

The passive element tau12 = K_fix (theta12_0 - theta12) (eq 13-14) replaces the
biarticular actuator; only tau1 (the ankle motor) is free. Compares the paper's
spring (K_fix = 550 N m/rad, theta12_0 = 1.7 rad) with the spring optimised
together with the trajectory, on the periodic step at 1.0 m/s (0.6 s steps) and
on the canonical stance. Writes the co-designed step under out/codesign_spring/.

Run: python examples/codesign_spring.py
"""

from __future__ import annotations

from pathlib import Path

from afo_opt.planning import PlanOptions, SpringSpec, plan_periodic_step, plan_stance
from afo_opt.planning.diagnostics import plot_plan


def main() -> None:
    opts = PlanOptions(intervals=40)
    paper = SpringSpec(K_fix_Nmprad=550.0, theta12_0_rad=1.7)
    best_spring = SpringSpec(K_fix_Nmprad=550.0, theta12_0_rad=1.7, optimize=True, K_bounds_Nmprad=(0.0, 3000.0))
    print(f"{'problem':28s} {'spring':10s} {'status':16s} {'K Nm/rad':>9s} {'theta12_0':>9s} {'int tau1^2':>11s} {'+work J':>8s}")
    rows = [
        ("periodic step 1.0 m/s", lambda s: plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=opts, spring=s)),
        ("stance (paper start)", lambda s: plan_stance(options=opts, spring=s)),
        ("active tau12 (no spring)", lambda s: plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=opts)),
    ]
    best = None
    for name, solve in rows:
        for label, spring in (("paper", paper), ("optimised", best_spring)):
            p = solve(spring)
            k = f"{p.spring['K_fix_Nmprad']:9.1f}" if p.spring else f"{'-':>9s}"
            th = f"{p.spring['theta12_0_rad']:9.3f}" if p.spring else f"{'-':>9s}"
            J = p.metrics["int_tau1_sq_N2m2s"] if p.success else float("nan")
            print(f"{name:28s} {label:10s} {p.status:16s} {k} {th} {J:11.1f} {p.metrics['positive_work_active_J']:8.2f}")
            if name.startswith("periodic") and label == "optimised":
                best = p
            if not p.spring:
                break
    out = Path("out") / "codesign_spring"
    best.write(out)
    plot_plan(best, out / "plan.png")
    print(f"wrote {out}/")


if __name__ == "__main__":
    main()
