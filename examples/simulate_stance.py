"""The paper's stance from (1.8, 0.4) at rest under the three stance controllers.

Leg-coordinate PD (eq 9-12), the passive biarticular spring with the guarded
variable gain (eq 13-15, E2) and the world-frame Cartesian PD; writes each
run's CSV, JSON and a v_ly overlay to ``out/simulate_stance/`` and prints the
paper's acceptance numbers. Run: python examples/simulate_stance.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afo_opt.controllers.factory import default_reference, make_controller
from afo_opt.model import LegModel
from afo_opt.plots import time_series
from afo_opt.problem_file import Scenario
from afo_opt.simulate import simulate_stance


def main() -> None:
    out = Path("out") / "simulate_stance"
    scenario = Scenario()  # the paper: Table I, omega = 50 rad/s, v_ly_ref = 1.0 m/s, K_fix = 550
    model = LegModel.from_params(scenario.leg_params())
    ref = default_reference(model, scenario)
    runs = []
    print(f"{'controller':>10} {'status':>11} {'T_stance s':>10} {'max|v_ly-1| m/s':>16} {'max|lm-lm_ref| mm':>18}"
          f" {'guard acts':>10}")  # fmt: skip
    for kind in ("pd", "passive", "cartesian"):
        tr = simulate_stance(model, make_controller(kind, model, scenario, ref), [1.8, 0.4], [0.0, 0.0], reference=ref)
        tr.write(out, kind)
        c = tr.columns
        after = c["t_s"] > 0.1  # the paper's acceptance window: after the first 0.1 s
        print(f"{kind:>10} {tr.status:>11} {tr.duration_s:10.3f} {np.max(np.abs(c['v_ly_mps'][after] - 1.0)):16.3f}"
              f" {1e3 * np.max(np.abs(c['lm_m'][after] - 0.78)):18.2f} {tr.counters.get('guard_activations', 0):10d}")  # fmt: skip
        runs.append(tr)
    png = time_series(runs, out / "v_ly_overlay.png", [("v_ly_mps", "v_ly")], ylabel="v_ly [m/s]",
                      overlay_labels=["pd", "passive", "cartesian"], reference=("v_ly_ref_mps", "v_ly_ref"),
                      titles=["Paper stance: forward hip speed under three controllers"])  # fmt: skip
    print(f"wrote {out}/*.csv, *.json and {png}")


if __name__ == "__main__":
    main()
