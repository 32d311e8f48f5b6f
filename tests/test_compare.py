"""The comparison: every variant's metrics re-derived independently from its own time series."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from afo_opt.compare import VARIANTS, compare_scenario
from afo_opt.problem_file import parse_problem


@pytest.fixture(scope="module")
def comparison():
    scenario = parse_problem(
        {
            "name": "short",
            "stance": {"speed_mps": 1.0, "torque_limit_Nm": 200.0},
            "controller": {"K_fix_Nmprad": 550.0, "theta12_0_rad": 1.72},
            "walk": {"steps": 2, "fixed_point": "pendulum", "step_angle_rad": 0.8},
        }
    )
    return compare_scenario(scenario)


# Which actuators do the work in each variant (stated here, checked against what the runs record).
ACTUATION = {"qp": "mono-bi", "qp-passive": "passive-spring", "pd": "mono-bi", "passive": "passive-spring",
             "cartesian": "joint"}  # fmt: skip


def test_each_run_records_its_actuation(comparison):
    assert {r.name: r.trajectory.meta["actuation"] for r in comparison.results} == ACTUATION


def test_every_variant_ran_in_order(comparison):
    assert [r.name for r in comparison.results] == list(VARIANTS)
    for r in comparison.results:
        assert r.trajectory is not None and r.metrics is not None, r.error
    # Mono-Bi actuators of 200 N m carry the walk; joint motors of 200 N m cannot hold the ankle
    # (it needs T1 = tau1 + tau12): the biarticular design's point, and a row, not an error.
    by = {r.name: r for r in comparison.results}
    assert all(by[v].success for v in ("qp", "qp-passive", "pd", "passive"))
    assert not by["cartesian"].success


def test_metrics_match_an_independent_computation_from_the_time_series(comparison):
    for r in comparison.results:
        c, m = r.trajectory.columns, r.metrics
        t = c["t_s"]
        T = t[-1] - t[0]
        assert m.duration_s == pytest.approx(T)
        assert m.mean_speed_mps == pytest.approx((c["hip_x_m"][-1] - c["hip_x_m"][0]) / T, rel=1e-12)
        assert m.rms_v_ly_error_mps == pytest.approx(math.sqrt(trapezoid((c["v_ly_mps"] - 1.0) ** 2, t) / T), rel=1e-9)
        assert m.rms_lm_error_m == pytest.approx(math.sqrt(trapezoid((c["lm_m"] - 0.78) ** 2, t) / T), rel=1e-9)
        assert m.peak_tau1_Nm == pytest.approx(np.abs(c["tau1_Nm"]).max())
        assert m.peak_tau12_Nm == pytest.approx(np.abs(c["tau12_Nm"]).max())
        d1, d12 = c["dtheta1_radps"], c["dtheta12_radps"]
        if ACTUATION[r.name] == "joint":
            powers = [c["T1_Nm"] * d1, c["T2_Nm"] * (d12 - d1)]
        elif ACTUATION[r.name] == "passive-spring":
            powers = [c["tau1_Nm"] * d1]
            assert m.spring_work_J == pytest.approx(trapezoid(c["tau12_Nm"] * d12, t), rel=1e-9, abs=1e-9)
        else:
            powers = [c["tau1_Nm"] * d1, c["tau12_Nm"] * d12]
        work = sum(trapezoid(np.clip(p, 0.0, None), t) for p in powers)
        assert m.steps == int(c["step"].max()) + 1
        assert m.steps == 2 or not m.success
        assert m.active_positive_work_per_step_J == pytest.approx(work / m.steps, rel=1e-9)
        assert m.active_mean_power_W == pytest.approx(work / T, rel=1e-9)
        assert m.min_grf_y_N == pytest.approx(c["grf_y_N"].min())
        # Torques never exceed the limit on an active actuator (joint motors for cartesian).
        limited = {"mono-bi": ("tau1_Nm", "tau12_Nm"), "passive-spring": ("tau1_Nm",), "joint": ("T1_Nm", "T2_Nm")}
        for name in limited[ACTUATION[r.name]]:
            assert np.abs(c[name]).max() <= 200.0 + 1e-6, (r.name, name)


def test_passive_variants_tau12_is_exactly_the_spring(comparison):
    for r in comparison.results:
        if ACTUATION[r.name] != "passive-spring":
            continue
        c = r.trajectory.columns
        spring = 550.0 * (1.72 - c["theta12_rad"])
        np.testing.assert_allclose(c["tau12_Nm"], spring, rtol=0, atol=1e-9)


def test_written_report_has_one_row_per_variant(comparison, tmp_path):
    written = comparison.write(tmp_path, plots=True)
    rows = list(csv.DictReader(open(written["compare.csv"])))
    assert [row["variant"] for row in rows] == list(VARIANTS)
    assert all(name.endswith(("_mps", "_m", "_Nm", "_J", "_W", "_N", "_s", "_frac")) or name in
               ("variant", "tracks_plan", "success", "status", "message", "steps", "peak_friction_use", "qp_fallbacks")
               for name in rows[0])  # fmt: skip
    for v in VARIANTS:
        assert (tmp_path / f"{v}.csv").is_file()
    for name in ("v_ly", "leg_length", "torques", "hip_path"):
        assert (tmp_path / f"compare_{name}.png").stat().st_size > 10_000
    flat = comparison.as_row()
    assert flat["pd.mean_speed_mps"] == pytest.approx(comparison.results[2].metrics.mean_speed_mps)


def test_a_falling_variant_is_a_row_not_an_error():
    scenario = parse_problem({"stance": {"torque_limit_Nm": 150.0}, "walk": {"steps": 2}})
    comp = compare_scenario(scenario, ["qp", "pd"])
    by = {r.name: r for r in comp.results}
    assert by["qp"].success
    assert not by["pd"].success and by["pd"].metrics.status == "hip_below_floor"


def test_unknown_variant():
    with pytest.raises(ValueError, match="unknown variant 'lqr'"):
        compare_scenario(parse_problem({}), ["pd", "lqr"])


def test_with_a_plan_every_variant_starts_at_its_touch_down_and_qp_tracks_it():
    from afo_opt.planning import PlanOptions, plan_periodic_step

    plan = plan_periodic_step(speed_mps=1.0, options=PlanOptions(intervals=20))
    assert plan.success
    comp = compare_scenario(parse_problem({"walk": {"steps": 2}, "stance": {"torque_limit_Nm": 200.0}}), ["qp", "pd"], plan=plan)
    p0 = plan.sample(0.0)
    for r in comp.results:
        c = r.trajectory.columns
        np.testing.assert_allclose([c["theta1_rad"][0], c["theta2_rad"][0]], p0.q, atol=1e-12)
        assert r.success, r.metrics.message
    qp = comp.results[0]
    assert qp.tracks_plan and not comp.results[1].tracks_plan
    # Tracking the planned stance from its own start: the first stance's leg length follows the plan.
    c = qp.trajectory.columns
    first = (c["step"] == 0) & (c["t_s"] <= plan.duration_s)
    planned = np.array([2 * 0.4 * np.cos(0.5 * plan.sample(t).q[1]) for t in c["t_s"][first]])
    assert np.max(np.abs(c["lm_m"][first] - planned)) < 5e-3
    assert comp.plan_summary is not None
