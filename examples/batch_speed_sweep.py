"""Batch study: the paper's stance at speeds 0.6-1.6 m/s, as one resumable CSV report.

Runs ``problems/speed-sweep.toml`` (PD law, eq 9-12, |tau| <= 300 N m) on two
worker processes into ``out/batch_speed_sweep/``, then reruns it: the second
run finds every case done and skips it. Prints speed reference vs achieved.
"""

from __future__ import annotations

import csv
from pathlib import Path

from afo_opt.batch import load_study, run_study

PROBLEM = Path(__file__).resolve().parent.parent / "problems" / "speed-sweep.toml"


def main() -> None:
    out = Path("out") / "batch_speed_sweep"
    study = load_study(PROBLEM)
    first = run_study(study, out, workers=2)
    again = run_study(study, out, workers=2)
    print(f"{len(study.cases)} cases: first run {first.n_run} run, rerun {again.n_skipped} skipped")
    print(f"{'v_ref m/s':>9} {'status':>7} {'mean v m/s':>10} {'rms v_ly err':>12} {'peak tau1 Nm':>12}")
    with open(first.csv_path, newline="") as fh:
        for row in csv.DictReader(fh):
            v = float(row["stance.speed_mps"])
            if row["status"] != "ok":  # a failed case is a row with its reason, not a crash
                print(f"{v:9.2f} {row['status']:>7} {row['message']}")
                continue
            print(
                f"{v:9.2f} {row['status']:>7} {float(row['mean_speed_mps']):10.3f} "
                f"{float(row['rms_v_ly_error_mps']):12.3f} {float(row['peak_tau1_Nm']):12.1f}"
            )
    print(f"report: {first.csv_path}")


if __name__ == "__main__":  # the spawned workers import this module: keep the guard
    main()
