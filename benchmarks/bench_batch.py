"""Batch throughput: cases per second of a speed sweep of periodic-step plans, 1 vs 2 workers.

Each run starts from an empty report directory, so the times include starting
the spawned worker processes and each worker building its CasADi problem once
(the planner caches the built problem per process). ``workers=0`` (in this
process, no pool) is printed alongside as the no-overhead reference.

Usage: python benchmarks/bench_batch.py [--cases 51] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from afo_opt.batch import expand_cases, run_study


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=51, help="speeds between 0.6 and 1.6 m/s")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    study = expand_cases(
        {"job": "plan", "sweep": {"stance.speed_mps": {"start": 0.6, "stop": 1.6, "num": args.cases}}},
        "bench-plan-speed-sweep",
    )
    n = len(study.cases)
    rates: dict[int, list[float]] = {0: [], 1: [], 2: []}
    for _ in range(args.repeats):
        for workers in rates:
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                run = run_study(study, out, workers=workers)
                elapsed = time.perf_counter() - t0
            assert run.n_run == n
            rates[workers].append(n / elapsed)
    print(f"speed sweep of periodic-step plans: {n} cases, {args.repeats} repeats (median, cases/s)")
    for workers, r in rates.items():
        label = "in-process (workers=0)" if workers == 0 else f"{workers} spawned worker(s)"
        print(f"  {label:24s} median {statistics.median(r):7.2f} cases/s   (min {min(r):.2f}, max {max(r):.2f})")
    ratio = statistics.median(rates[2]) / statistics.median(rates[1])
    print(f"  speed-up 2 workers / 1 worker: {ratio:.2f}x")


if __name__ == "__main__":
    main()
