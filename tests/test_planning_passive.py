"""Passive biarticular spring (eq 13-14) and co-design of K_fix, theta12_0 with the trajectory."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from afo_opt.planning import PlanOptions, SpringSpec, plan_periodic_step

OPTS = PlanOptions(intervals=20)


def _spring_torque(p):
    c = p.columns()
    return c, p.spring["K_fix_Nmprad"] * (p.spring["theta12_0_rad"] - c["theta12_rad"])


@pytest.fixture(scope="module")
def fixed_and_codesigned():
    paper = SpringSpec(K_fix_Nmprad=550.0, theta12_0_rad=1.7)
    fixed = plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=OPTS, spring=paper)
    best = plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=OPTS, spring=replace(paper, optimize=True))
    return fixed, best


def test_passive_tau12_is_the_spring(fixed_and_codesigned):
    for p in fixed_and_codesigned:
        assert p.success
        cols, spring = _spring_torque(p)
        np.testing.assert_allclose(cols["tau12_Nm"], spring, atol=1e-9)
        assert np.max(np.abs(p.defects())) < 1e-8
        assert p.objective_terms["effort_tau12"] == 0.0  # a spring costs the motor nothing
    assert fixed_and_codesigned[0].spring == {"K_fix_Nmprad": 550.0, "theta12_0_rad": 1.7, "optimized": False}


def test_codesign_lowers_active_effort(fixed_and_codesigned):
    fixed, best = fixed_and_codesigned
    assert best.spring["optimized"]
    assert best.metrics["int_tau1_sq_N2m2s"] < fixed.metrics["int_tau1_sq_N2m2s"]


def test_codesign_is_a_local_optimum_in_the_spring():
    """Independent check: fixing the spring a little away from the co-designed one costs more."""
    best = plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=OPTS, spring=SpringSpec(optimize=True))
    assert best.success
    K, th = best.spring["K_fix_Nmprad"], best.spring["theta12_0_rad"]
    # Small steps: the objective is steep in theta12_0.
    for dK, dth in ((0.01 * K, 0.0), (-0.01 * K, 0.0), (0.0, 0.002), (0.0, -0.002)):
        spring = SpringSpec(K_fix_Nmprad=K + dK, theta12_0_rad=th + dth)
        p = plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=OPTS, spring=spring, guess=best)
        assert p.success
        assert p.objective >= best.objective * (1 - 1e-7)
