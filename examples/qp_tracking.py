"""The OSQP tracking controller: exact pole placement, torque limits, and the passive spring as a constraint.

Simulates the paper stance (start (1.8, 0.4) at rest, v_ly_ref = 1 m/s) under
the paper PD, ``qp`` and ``qp-passive`` with a 300 N m limit and the friction
cone, prints tracking errors and the QP's counters, and writes the time series
to ``out/qp_tracking/``. Then shows ``qp-passive`` at a state where eq 15's
variable gain is singular (E2).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from afo_opt import leg_coords as lc
from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.factory import make_controller
from afo_opt.controllers.passive import variable_kd
from afo_opt.controllers.qp import QPController
from afo_opt.gains import pd_gains_from_pole
from afo_opt.model import LegModel
from afo_opt.problem_file import parse_problem
from afo_opt.simulate import simulate_stance


def main() -> None:
    model = LegModel.from_params()
    p = model.params
    ref = ConstantSpeedReference(p.lm_ref_m, 1.0)
    out = Path("out/qp_tracking")
    scenario = parse_problem({"stance": {"torque_limit_Nm": 300.0}})

    print("paper stance, 300 N m limit, friction cone mu = 1 (errors after the first 0.1 s)")
    for kind in ("pd", "qp", "qp-passive"):
        ctrl = make_controller(kind, model, scenario, ref)
        tr = simulate_stance(model, ctrl, np.array([1.8, 0.4]), np.zeros(2), reference=ref, torque_limit_Nm=300.0)
        c = tr.columns
        late = c["t_s"] > 0.1
        e_v = np.max(np.abs(c["v_ly_mps"][late] - 1.0))
        e_l = np.max(np.abs(c["lm_m"][late] - p.lm_ref_m))
        counters = {k: round(v, 1) for k, v in tr.counters.items() if k.startswith("qp_")}
        print(f"  {kind:10s} {tr.status:10s} T={tr.duration_s:.3f} s  |v_ly err| {e_v:.2e} m/s  |lm err| {e_l:.2e} m")
        if counters:
            print(f"  {'':10s} {counters}")
        tr.write(out, kind)

    # E2: with the velocity tracked (v_ly = v_ly_ref, v_lx = 0) eq 15's denominator is zero.
    th2 = 0.5
    q = np.array([1.9 - th2 / 2, th2])
    d1, d12 = lc.joint_rates_from_leg_velocity(th2, 0.0, 1.0, p.l_m)
    v = np.array([d1, d12 - d1])
    gains = pd_gains_from_pole(50.0, p.m0_kg)
    num, den = variable_kd(th2, d1, d12, q[0] + q[1], p.l_m, gains.Kp_Npm, p.lm_ref_m, 1.0, 550.0, 1.7)
    cmd = QPController(model, ref, passive=(550.0, 1.7)).command(0.0, q, v)
    kd = "inf" if den == 0.0 else f"{num / den:.3g}"
    print(f"E2-singular state: eq 15 Kd = {num:.1f} / {den:.1e} = {kd};  qp-passive tau1 = {cmd.tau1_Nm:.2f} N m "
          f"(status {cmd.info['status']}), tau12 = spring {cmd.tau12_Nm:.2f} N m")
    assert math.isfinite(cmd.tau1_Nm)
    print(f"wrote {out}/*.csv")


if __name__ == "__main__":
    main()
