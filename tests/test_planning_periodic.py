"""Periodic step: periodic through the Section V leg change (eq 21-28, E4), mean speed, cadence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afo_opt.planning import PlanOptions, plan_periodic_step
from afo_opt.planning.diagnostics import replay_intervals
from afo_opt.step_to_step import leg_change, leg_from_pendulum, pendulum_from_leg

L = 0.4


@pytest.fixture(scope="module")
def step():
    return plan_periodic_step(speed_mps=1.0, options=PlanOptions(intervals=30))


def _through_leg_change(x_end: np.ndarray, x_start: np.ndarray):
    """Map the end state through the leg change with the inter-leg angle of the planned start (eq 21)."""
    end = pendulum_from_leg(*x_end, L)
    start = pendulum_from_leg(*x_start, L)
    u_D = end.phi1_rad - start.phi1_rad
    new = leg_change(end, u_D)
    return np.array(leg_from_pendulum(new, L)), end, new


@pytest.mark.parametrize("transcription", ["hermite-simpson", "trapezoidal"])
def test_step_is_periodic_through_the_leg_change(transcription):
    p = plan_periodic_step(speed_mps=1.0, options=PlanOptions(intervals=20, transcription=transcription))
    assert p.success
    mapped, end, new = _through_leg_change(p.x[-1], p.x[0])
    np.testing.assert_allclose(mapped, p.x[0], atol=1e-7)
    # Step length: the new foot's distance ahead of the old one, from the polar states.
    d = end.r_m * math.sin(end.phi1_rad) - new.r_m * math.sin(new.phi1_rad)
    assert d == pytest.approx(p.step_length_m, abs=1e-7)
    assert p.step_length_m / p.duration_s == pytest.approx(1.0, abs=1e-9)


def test_step_solution_quality(step):
    assert step.success and step.kind == "periodic-step"
    assert step.max_defect < 1e-8 and np.max(np.abs(step.defects())) < 1e-8
    # The step starts behind the foot and ends ahead of it (forward walking).
    assert step.x[0, 0] + 0.5 * step.x[0, 1] > math.pi / 2 > step.x[-1, 0] + 0.5 * step.x[-1, 1]
    # Leg change redirects the hip velocity: a boundary layer at both ends, still resolved per interval.
    assert replay_intervals(step).max() < 5e-3
    assert 0.5 - 1e-9 <= step.duration_s <= 1.0 + 1e-9


def test_fixed_cadence_and_speed_ordering():
    opts = PlanOptions(intervals=20)
    slow = plan_periodic_step(speed_mps=0.8, step_time_s=0.6, options=opts)
    fast = plan_periodic_step(speed_mps=1.2, step_time_s=0.6, options=opts)
    assert slow.success and fast.success
    assert slow.duration_s == pytest.approx(0.6, abs=1e-12)
    assert slow.step_length_m == pytest.approx(0.48, abs=1e-9)
    assert fast.step_length_m == pytest.approx(0.72, abs=1e-9)
    # A longer step at the same cadence needs more effort (monotone in speed).
    assert fast.objective > slow.objective
    for p in (slow, fast):
        mapped, _, _ = _through_leg_change(p.x[-1], p.x[0])
        np.testing.assert_allclose(mapped, p.x[0], atol=1e-7)


def test_impossible_speed_fails_with_solver_status():
    p = plan_periodic_step(speed_mps=5.0, options=PlanOptions(intervals=10, max_iter=80))
    assert not p.success
    assert p.status != "Solve_Succeeded"


def test_fatrop_periodic_step_matches_ipopt():
    opts = PlanOptions(intervals=20, solver="fatrop")
    p = plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=opts)
    q = plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=PlanOptions(intervals=20))
    assert p.success and q.success
    assert p.objective == pytest.approx(q.objective, rel=1e-6)
    mapped, _, _ = _through_leg_change(p.x[-1], p.x[0])
    np.testing.assert_allclose(mapped, p.x[0], atol=1e-7)


def test_leg_length_bounds_scale_with_the_leg():
    """A tall patient's step may use legs longer than the paper's 0.8 m reach (bounds are fractions of l1 + l2)."""
    from afo_opt.params import LegParameters

    tall = LegParameters(l1_m=0.466, l2_m=0.466, lm_ref_m=0.9, m0_kg=70.0)
    plan = plan_periodic_step(tall, 1.0, step_time_s=0.6, options=PlanOptions(intervals=20))
    assert plan.success, plan.status
    lm = plan.columns()["lm_m"]
    assert lm.max() > 0.8 and lm.max() <= 2 * 0.466 * (1 + 1e-6) and lm.min() >= 0.75 * 2 * 0.466 * (1 - 1e-6)
