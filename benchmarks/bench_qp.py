"""Time per control tick of the QP controller, side by side: pd, qp (OSQP in place), qpsolvers per call, daqp.

The states replayed are those of a simulated paper stance (``qp`` with a 300 N m
limit and the friction cone), so the warm start sees the smooth sequence a
real control loop does. Each controller's ``command`` is timed over the same
states (median and p99 over ``--repeats`` passes), then the simulator's
real-time factor with ``qp`` at 1 kHz (a stance, and a walk of ``--steps``).

Usage: python benchmarks/bench_qp.py [--repeats 5] [--steps 4]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.pd import LegPDController
from afo_opt.controllers.qp import QPController, available_qp_solvers
from afo_opt.model import LegModel
from afo_opt.problem_file import parse_problem
from afo_opt.simulate import simulate_stance
from afo_opt.walking import simulate_scenario


def tick_times(ctrl, states, repeats: int) -> np.ndarray:
    out = []
    for _ in range(repeats):
        ctrl.reset(*states[0][1:])
        for t, q, v in states:
            t0 = time.perf_counter()
            ctrl.command(t, q, v)
            out.append(time.perf_counter() - t0)
    return 1e6 * np.array(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=4)
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # qpsolvers' conversion notices would flood the output

    model = LegModel.from_params()
    ref = ConstantSpeedReference(model.params.lm_ref_m, 1.0)
    kw = dict(torque_limit_Nm=300.0, mu=1.0, unilateral=True)
    tr = simulate_stance(model, QPController(model, ref, **kw), np.array([1.8, 0.4]), np.zeros(2), torque_limit_Nm=300.0)
    c = tr.columns
    states = [
        (float(t), np.array([a, b]), np.array([d1, d12 - d1]))
        for t, a, b, d1, d12 in zip(c["t_s"], c["theta1_rad"], c["theta2_rad"], c["dtheta1_radps"], c["dtheta12_radps"])
    ][:-1]
    print(f"control tick, {len(states)} states of a simulated stance x {args.repeats} passes (us per tick)")
    rows = [("pd (paper eq 11-12)", LegPDController(model, ref)), ("qp  OSQP in place", QPController(model, ref, **kw))]
    for name in available_qp_solvers()[1:]:
        rows.append((f"qp  qpsolvers {name.split(':')[-1]} per call", QPController(model, ref, solver=name, **kw)))
    med = {}
    for label, ctrl in rows:
        t = tick_times(ctrl, states, args.repeats)
        med[label] = np.median(t)
        fb = ctrl.stats().get("qp_fallbacks", 0)
        print(f"  {label:34s} median {np.median(t):8.1f}   p99 {np.percentile(t, 99):8.1f}   fallbacks {fb}")
    inplace = med["qp  OSQP in place"]
    percall = med.get("qp  qpsolvers osqp per call")
    if percall is not None:
        print(f"  OSQP per call / in place: {percall / inplace:.1f}x")
    print(f"  qp / pd: {inplace / med['pd (paper eq 11-12)']:.1f}x")

    sc = parse_problem({"stance": {"torque_limit_Nm": 300.0}, "walk": {"steps": args.steps}})
    for kind in ("pd", "qp"):
        for steps in (1, args.steps):
            t0 = time.perf_counter()
            run = simulate_scenario(sc, kind, steps, model=model)
            wall = time.perf_counter() - t0
            what = "stance" if steps == 1 else f"walk of {steps} steps"
            tick = med["qp  OSQP in place" if kind == "qp" else "pd (paper eq 11-12)"]
            share = run.counters["ticks"] * tick * 1e-6 / wall
            print(
                f"simulator, {kind:3s} at 1 kHz, {what:18s}: {run.duration_s:.2f} s simulated in {wall:.2f} s "
                f"-> real-time factor {run.duration_s / wall:.1f} ({run.status}; controller ~{100 * share:.0f}% of it)"
            )


if __name__ == "__main__":
    main()
