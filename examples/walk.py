"""Ten steps of walking (Section V) with the leg-coordinate PD, from rest and from 0.7 m/s.

At each kick-out the foot-placement law (eq 19 with E5, deadbeat poles of
eq 20) picks the inter-leg angle u_D, the leg change (eq 21-24 with E4) keeps
the hip's position and velocity, and the next stance starts from the new leg.
Prints the step-average speeds; writes CSV/JSON and figures to ``out/walk/``.
Run: python examples/walk.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.pd import LegPDController
from afo_opt.model import LegModel
from afo_opt.plots import standard_plots
from afo_opt.walking import WalkOptions, plan_step, simulate_walk, start_velocity


def main() -> None:
    out = Path("out") / "walk"
    model = LegModel.from_params()
    ref = ConstantSpeedReference(lm_ref_m=0.78, v_ly_ref_mps=1.0)
    options = WalkOptions(steps=10, speed_mps=1.0)
    q0 = np.array([1.8, 0.4])
    plan = plan_step(model, options, q0)
    print(f"nominal step: phi_r = {plan.phi_r_rad:.3f} rad, T = {plan.T_s:.3f} s, b = {plan.b_radps:.3f} 1/s, "
          f"h1 = {plan.gains.h1:.3f}, h2 = {plan.gains.h2:.3f} s")  # fmt: skip
    for name, v0 in (("from_rest", np.zeros(2)), ("from_0.7mps", start_velocity(q0, 0.7, model.params.l_m))):
        tr = simulate_walk(model, LegPDController(model, ref), options, q0=q0, v0=v0, reference=ref)
        tr.write(out, name)
        standard_plots(tr, out, name, label=f"PD walk {name}")
        speeds = " ".join(f"{s['mean_speed_mps']:.3f}" for s in tr.steps)
        print(f"{name:>12}: {tr.status}, step-average speeds [m/s]: {speeds}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
