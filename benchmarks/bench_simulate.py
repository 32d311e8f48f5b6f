"""Simulator speed: real-time factor (simulated s per wall s) of the paper's PD stance and a 10-step walk.

Median (and p99 where there are enough repeats) over several runs, side by side
with the alternatives in the same run: the default integration (one 1 ms RK4
step per 1 ms control period) against 2 and 4 substeps, the passive-spring
controller (continuous spring inside RK4) and the QP controller.
Run: python benchmarks/bench_simulate.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.passive import PassiveSpringController
from afo_opt.controllers.pd import LegPDController
from afo_opt.controllers.qp import QPController
from afo_opt.model import LegModel
from afo_opt.simulate import simulate_stance
from afo_opt.walking import WalkOptions, simulate_walk

REF = ConstantSpeedReference(0.78, 1.0)


def _time(fn, repeats: int) -> tuple[float, float, float]:
    """(median wall s, p99 wall s, simulated s) over ``repeats`` runs after one warm-up."""
    fn()
    walls, sim = [], 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        tr = fn()
        walls.append(time.perf_counter() - t0)
        sim = tr.duration_s
    return statistics.median(walls), float(np.percentile(walls, 99)), sim


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    m = LegModel.from_params()
    cases = {
        "pd stance, default (1 ms)": lambda: simulate_stance(m, LegPDController(m, REF), [1.8, 0.4], [0, 0]),
        "pd stance, 2 substeps": lambda: simulate_stance(m, LegPDController(m, REF), [1.8, 0.4], [0, 0], substeps=2),
        "pd stance, 4 substeps": lambda: simulate_stance(m, LegPDController(m, REF), [1.8, 0.4], [0, 0], substeps=4),
        "passive stance, default": lambda: simulate_stance(m, PassiveSpringController(m, REF), [1.8, 0.4], [0, 0]),
        "pd walk 10 steps, default": lambda: simulate_walk(m, LegPDController(m, REF), WalkOptions(steps=10)),
        "qp walk 10 steps, default": lambda: simulate_walk(m, QPController(m, REF), WalkOptions(steps=10)),
    }
    print(f"{'case':>30} {'sim s':>7} {'median wall s':>13} {'p99 wall s':>10} {'real-time x':>11} {'vs first':>8}")
    base = None
    for name, fn in cases.items():
        med, p99, sim = _time(fn, args.repeats)
        rtf = sim / med
        base = base or med / sim
        print(f"{name:>30} {sim:7.3f} {med:13.4f} {p99:10.4f} {rtf:11.2f} {(med / sim) / base:8.2f}")
    print(f"(repeats = {args.repeats}; 'vs first' = wall time per simulated second relative to the first case)")


if __name__ == "__main__":
    main()
