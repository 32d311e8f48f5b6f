"""Plan files: exact round trip, atomic refusal of failed plans, clear errors on bad files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from afo_opt.planning import Plan, PlanOptions, plan_periodic_step, plan_stance
from afo_opt.results import TIME_SERIES_COLUMNS, read_csv_columns


@pytest.fixture(scope="module", params=["hermite-simpson", "trapezoidal"])
def plan(request):
    return plan_stance(options=PlanOptions(intervals=12, transcription=request.param))


def test_write_load_round_trip_is_exact(plan, tmp_path):
    paths = plan.write(tmp_path / "p")
    assert set(paths) == {"mesh", "dense", "json"}
    back = Plan.load(tmp_path / "p")
    for name in ("t_s", "x", "u", "a", "x_mid", "u_mid", "a_mid"):
        np.testing.assert_array_equal(getattr(back, name), getattr(plan, name), err_msg=name)
    assert back.params == plan.params and back.transcription == plan.transcription
    assert back.objective == plan.objective and back.status == plan.status
    for t in np.linspace(-0.1, plan.duration_s + 0.1, 37):
        a, b = plan.sample(t), back.sample(t)
        for f in ("q", "v", "a", "tau"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
    # Loading the JSON path works as well as the directory.
    assert Plan.load(paths["json"]).intervals == plan.intervals


def test_csv_columns_follow_conventions(plan, tmp_path):
    paths = plan.write(tmp_path)
    mesh, dense = read_csv_columns(paths["mesh"]), read_csv_columns(paths["dense"])
    header = list(mesh)
    assert header[: len(TIME_SERIES_COLUMNS)] == list(TIME_SERIES_COLUMNS)
    n_mid = plan.intervals if plan.transcription == "hermite-simpson" else 0
    assert len(mesh["t_s"]) == plan.intervals + 1 + n_mid
    assert np.all(np.diff(mesh["t_s"]) > 0) and np.all(np.diff(dense["t_s"]) > 0)
    assert dense["t_s"][-1] == pytest.approx(plan.duration_s) and dense["t_s"][0] == 0.0
    np.testing.assert_allclose(mesh["dtheta12_radps"], mesh["dtheta1_radps"] + mesh["dtheta2_radps"], atol=1e-12)
    meta = json.loads(paths["json"].read_text())
    for key in ("status", "iterations", "solve_time_s", "objective", "objective_terms", "max_defect", "active_constraints", "spring"):
        assert key in meta


def test_failed_plan_is_never_written(tmp_path):
    failed = plan_periodic_step(speed_mps=5.0, options=PlanOptions(intervals=10, max_iter=60))
    assert not failed.success
    with pytest.raises(ValueError, match="refusing"):
        failed.write(tmp_path / "x")
    assert not (tmp_path / "x").exists()


def test_load_errors_are_one_line(tmp_path):
    with pytest.raises(ValueError, match="no such plan file"):
        Plan.load(tmp_path / "nope.json")
    bad = tmp_path / "plan.json"
    bad.write_text('{"format": "something-else"}')
    with pytest.raises(ValueError, match="not a plan file"):
        Plan.load(tmp_path)


def test_dense_columns_end_once_at_the_duration():
    from afo_opt.planning import PlanOptions, plan_periodic_step

    plan = plan_periodic_step(speed_mps=1.0, step_time_s=0.5, options=PlanOptions(intervals=10))
    t = plan.columns(0.001)["t_s"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(plan.duration_s, abs=0) and len(t) == 501
    assert np.min(np.diff(t)) > 0.5e-3  # no near-duplicate sample at the end
