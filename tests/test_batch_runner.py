"""The runner: real jobs, failing cases as rows, identical reports across workers, resume, Dask."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from afo_opt import leg_coords as lc
from afo_opt.batch import expand_cases, register_job, run_study
from afo_opt.batch.jobs import JOBS, get_job
from afo_opt.problem_file import parse_problem


def without_wall_time(text: str) -> list[list[str]]:
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0][-1] == "wall_time_s"
    for r in rows[1:]:
        assert float(r[-1]) >= 0.0
    return [r[:-1] for r in rows]


def test_statics_job_against_hand_derived_holding_torques():
    sc = parse_problem({"model": {"m0_kg": 60.0, "com1_frac": 0.4}, "start": {"theta1_rad": 1.7, "theta2_rad": 0.6}})
    m = get_job("statics")(sc)
    p = sc.leg_params()
    g, l, th1, th12 = p.g_mps2, p.l_m, 1.7, 2.3
    # (tau1, tau12) are conjugate to the absolute angles: tau = dV/d(theta1, theta12).
    tau1 = g * l * math.cos(th1) * (p.m1_kg * p.com1_frac + p.m2_kg + p.m0_kg)
    tau12 = g * l * math.cos(th12) * (p.m2_kg * p.com2_frac + p.m0_kg)
    assert m["hold_tau1_Nm"] == pytest.approx(tau1, rel=1e-12)
    assert m["hold_tau12_Nm"] == pytest.approx(tau12, rel=1e-12)
    # The leg-frame force maps back through J_leg^T (eq 5) to the same torques.
    J = lc.J_leg(0.6, l)
    np.testing.assert_allclose(J.T @ [m["hold_f_lx_N"], m["hold_f_ly_N"]], [tau1, tau12], rtol=1e-12)
    assert m["Kp_Npm"] == 60.0 * 50.0**2 and m["Kd_Nspm"] == 2 * 60.0 * 50.0


def test_drop_job_conserves_energy():
    sc = parse_problem({"stance": {"max_duration_s": 1.0}, "controller": {"K_fix_Nmprad": 550.0}})
    m = get_job("drop")(sc)
    assert abs(m["energy_drift_J"]) < 1e-6 * abs(m["energy_start_J"])
    # Without the spring the start energy is only gravity: m g y of each body at rest.
    sc0 = parse_problem({"stance": {"max_duration_s": 0.2}, "controller": {"K_fix_Nmprad": 0.0}})
    p = sc0.leg_params()
    y1, y12 = math.sin(1.8), math.sin(2.2)
    V = p.g_mps2 * p.l_m * (p.m1_kg * 0.5 * y1 + p.m2_kg * (y1 + 0.5 * y12) + p.m0_kg * (y1 + y12))
    assert get_job("drop")(sc0)["energy_start_J"] == pytest.approx(V, rel=1e-12)


# Four simulated stances; the two with a 0.05 s limit cannot kick out (status max_duration).
STUDY = {
    "stance": {"torque_limit_Nm": 300.0},
    "sweep": {"stance.max_duration_s": [3.0, 0.05], "stance.speed_mps": [0.8, 1.2]},
}


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    seen = []
    run = run_study(expand_cases(STUDY, "s.toml"), out, workers=0, progress=lambda d, n, r: seen.append((d, n, r)))
    return run, (out / "results.csv").read_text(), seen


def test_failing_cases_are_rows_and_do_not_stop_the_others(reference_run):
    run, text, seen = reference_run
    rows = list(csv.DictReader(io.StringIO(text)))
    assert [r["status"] for r in rows] == ["ok", "ok", "failed", "failed"]
    assert all(r["run_status"] == "kicked_out" for r in rows[:2])
    assert all(r["run_status"] == "max_duration" for r in rows[2:]) and rows[2]["message"]
    assert run.counts == {"ok": 2, "failed": 2, "error": 0} and not run.success
    # Faster reference, faster mean forward speed (the PD law tracks v_ly).
    assert float(rows[1]["mean_speed_mps"]) > float(rows[0]["mean_speed_mps"])
    assert seen[0] == (0, 4, None) and [d for d, _, _ in seen] == [0, 1, 2, 3, 4]


def test_two_spawned_workers_give_the_same_report(reference_run, tmp_path):
    _, text, _ = reference_run
    run_study(expand_cases(STUDY, "s.toml"), tmp_path, workers=2)
    assert without_wall_time((tmp_path / "results.csv").read_text()) == without_wall_time(text)


def test_resume_after_partial_run_matches_uninterrupted(reference_run, tmp_path):
    _, text, _ = reference_run
    part = {**STUDY, "sweep": {"stance.max_duration_s": [0.05], "stance.speed_mps": [1.2]}}
    run_study(expand_cases(part, "s.toml"), tmp_path, workers=0)
    run = run_study(expand_cases(STUDY, "s.toml"), tmp_path, workers=0)
    assert (run.n_skipped, run.n_run) == (1, 3)
    final = (tmp_path / "results.csv").read_text()
    assert without_wall_time(final) == without_wall_time(text)
    again = run_study(expand_cases(STUDY, "s.toml"), tmp_path, workers=2)
    assert again.n_run == 0 and (tmp_path / "results.csv").read_text() == final  # untouched, wall time too


def test_retry_failed_reruns_only_failures(reference_run, tmp_path):
    _, text, _ = reference_run
    (tmp_path / "results.csv").write_text(text)
    run = run_study(expand_cases(STUDY, "s.toml"), tmp_path, workers=0, retry_failed=True)
    assert (run.n_skipped, run.n_run) == (2, 2)
    assert without_wall_time((tmp_path / "results.csv").read_text()) == without_wall_time(text)


def test_a_raising_job_is_an_error_row(tmp_path):
    @register_job("test-raises-above-1")
    def job(sc):
        if sc.stance.speed_mps > 1.0:
            raise ValueError(f"too fast: {sc.stance.speed_mps}")
        return {"v": sc.stance.speed_mps}

    try:
        st = expand_cases({"sweep": {"stance.speed_mps": [0.5, 1.5, 0.9]}}, "s.toml", job="test-raises-above-1")
        run = run_study(st, tmp_path, workers=0)
    finally:
        del JOBS["test-raises-above-1"]
    rows = list(csv.DictReader(open(tmp_path / "results.csv")))
    assert [(r["status"], r["message"], r["v"]) for r in rows] == [
        ("ok", "", "0.5"), ("error", "ValueError: too fast: 1.5", ""), ("ok", "", "0.9")
    ]  # fmt: skip
    assert run.counts["error"] == 1


def test_dask_local_cluster_gives_the_same_report(reference_run, tmp_path):
    from distributed import LocalCluster

    _, text, _ = reference_run
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        seen = []
        run = run_study(
            expand_cases(STUDY, "s.toml"), tmp_path, scheduler=cluster.scheduler_address,
            progress=lambda d, n, r: seen.append(d),
        )  # fmt: skip
    assert run.n_run == 4 and seen == [0, 1, 2, 3, 4]
    assert without_wall_time((tmp_path / "results.csv").read_text()) == without_wall_time(text)


def test_plan_job_periodic_step_is_consistent(tmp_path):
    st = expand_cases({"sweep": {"stance.speed_mps": [0.8, 1.2]}}, "s.toml", job="plan")
    run = run_study(st, tmp_path, workers=0)
    assert run.success
    rows = list(csv.DictReader(open(tmp_path / "results.csv")))
    for row, v in zip(rows, (0.8, 1.2)):
        # A periodic step at mean speed v covers v * T between foot contacts.
        assert float(row["step_length_m"]) == pytest.approx(v * float(row["duration_s"]), rel=1e-9)
        assert float(row["max_defect"]) < 1e-8
        assert float(row["objective"]) > 0 and "solve_time_s" not in row  # timings stay out of the columns
    assert float(rows[1]["objective"]) > float(rows[0]["objective"])  # faster costs more effort


def test_simulate_job_walks_with_the_walking_module():
    one = get_job("simulate")(parse_problem({"stance": {"torque_limit_Nm": 300.0}}))
    walk = get_job("simulate")(parse_problem({"walk": {"steps": 3}, "stance": {"torque_limit_Nm": 300.0}}))
    assert walk["success"] and walk["run_status"] == "completed" and walk["steps"] == 3
    assert walk["duration_s"] > 2.5 * one["duration_s"]  # three stances, each about as long as the first
    assert 0.7 < walk["mean_speed_mps"] < 1.1  # the hip keeps moving forward near v_ly_ref = 1 m/s


def crash_or_square(scenario):
    """A job for spawned workers (by import path): kills its own worker process above 1 m/s."""
    import os as _os

    v = scenario.stance.speed_mps
    if v > 1.0:
        _os._exit(3)  # as a segfault in a native library would
    return {"v_squared_m2ps2": v * v}


def test_a_case_that_kills_its_worker_is_an_error_row_and_the_rest_go_on(tmp_path):
    job = f"{__name__}:crash_or_square"
    st = expand_cases({"sweep": {"stance.speed_mps": [0.5, 0.6, 1.5, 0.7, 0.8, 0.9, 1.2]}}, "s.toml", job=job)
    run = run_study(st, tmp_path, workers=2)
    rows = list(csv.DictReader(open(tmp_path / "results.csv")))
    assert [r["status"] for r in rows] == ["ok", "ok", "error", "ok", "ok", "ok", "error"]
    assert "worker process died" in rows[2]["message"] and "worker process died" in rows[6]["message"]
    for r in rows:
        if r["status"] == "ok":  # the suspects rerun alone give the same numbers
            assert float(r["v_squared_m2ps2"]) == float(r["stance.speed_mps"]) ** 2
    assert run.counts == {"ok": 5, "failed": 0, "error": 2}


def test_unknown_job_path_is_a_bad_problem():
    from afo_opt.problem_file import ProblemFileError

    with pytest.raises(ProblemFileError, match=r"job: cannot import job 'no_such_module:f'"):
        expand_cases({}, "s.toml", job="no_such_module:f")


def test_compare_job_rows_agree_with_the_simulate_job():
    base = {"stance": {"torque_limit_Nm": 200.0}, "controller": {"theta12_0_rad": 1.72}}
    row = get_job("compare")(parse_problem(base))
    for kind in ("pd", "passive"):
        sim = get_job("simulate")(parse_problem({**base, "controller": {"theta12_0_rad": 1.72, "kind": kind}}))
        for name in ("mean_speed_mps", "rms_v_ly_error_mps", "peak_tau1_Nm", "active_positive_work_per_step_J"):
            assert row[f"{kind}.{name}"] == sim[name], (kind, name)  # one metrics function, same run


def test_a_failed_plan_leaves_its_numbers_blank():
    """A solver that gives up is a failed row; its last iterate is not reported as a result."""
    row = get_job("plan")(parse_problem({"plan": {"torque_limit_Nm": 20.0, "intervals": 10, "max_iter": 50}}))
    assert row["success"] is False and "Maximum_Iterations_Exceeded" in row["message"]
    assert all(math.isnan(row[k]) for k in ("objective", "max_defect", "duration_s", "plan_peak_abs_tau1_Nm"))
