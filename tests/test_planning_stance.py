"""Stance planning (stance-1.0): defects, per-interval replay, mesh convergence, both transcriptions."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from afo_opt.model import LegModel
from afo_opt.planning import PlanOptions, plan_stance, stance_1_0
from afo_opt.planning.diagnostics import replay_intervals
from afo_opt.planning.scenario import plan_from_scenario
from afo_opt.problem_file import load_problem

ROOT = Path(__file__).resolve().parents[1]
STANCE = ROOT / "problems" / "stance-1.0.toml"


@pytest.fixture(scope="module")
def scenario():
    return load_problem(STANCE)


@pytest.fixture(scope="module")
def plans(scenario):
    # IPOPT solves the transcription as written (knots are the variables), so the interpolant
    # tests below hold to round-off; fatrop's staged form is checked against it separately.
    out = {}
    for N in (25, 50, 100):
        for tr in ("hermite-simpson", "trapezoidal"):
            out[N, tr] = plan_from_scenario(scenario, intervals=N, transcription=tr, solver="ipopt")
    return out


def test_problem_file_is_the_canonical_stance(scenario):
    start, end, T = stance_1_0()
    s = scenario.start
    assert (s.theta1_rad, s.theta2_rad) == (1.8, 0.4)
    # Hip moving forward at 1 m/s with v_lx = 0: v_ly = -l cos(thetam) (dtheta1 + dtheta12) = 1 (E1).
    l = 0.4
    assert -l * math.cos(0.2) * (s.dtheta1_radps + s.dtheta12_radps) == pytest.approx(1.0, abs=1e-15)
    assert scenario.plan.duration_s == pytest.approx(T, abs=1e-15)
    assert scenario.plan.end_theta1_rad == pytest.approx(math.pi - 2.2, abs=1e-15)
    assert start.x == pytest.approx(np.array([1.8, 0.4, s.dtheta1_radps, 0.0]))


def test_stance_1_0_solves(plans, scenario):
    p = plans[50, "hermite-simpson"]
    assert p.success and p.status == "Solve_Succeeded"
    assert p.kind == "stance" and p.intervals == 50
    start, end, T = stance_1_0()
    np.testing.assert_allclose(p.x[0], start.x, atol=1e-12)
    np.testing.assert_allclose(p.x[-1], end.x, atol=1e-12)
    assert p.duration_s == pytest.approx(T, abs=1e-12)
    assert np.max(np.abs(p.u)) <= 300.0 + 1e-6
    # Solver defects and the independent numpy/Pinocchio recomputation agree and are at tolerance.
    assert p.max_defect < 1e-8
    assert np.max(np.abs(p.defects())) < 1e-8
    # Objective = Simpson quadrature of tau1^2 + tau12^2 (objective terms add up).
    assert sum(p.objective_terms.values()) == pytest.approx(p.objective, rel=1e-12)


def test_interval_replay_lands_on_next_knot(plans):
    # Per-interval local error of HS is O(h^5) and of trapezoidal O(h^3): stated tolerances
    # (measured 2.3e-6 and 2.6e-3 rad or rad/s at 50 intervals) and their ratio under refinement.
    e_hs = {N: replay_intervals(plans[N, "hermite-simpson"]).max() for N in (25, 50)}
    e_tr = {N: replay_intervals(plans[N, "trapezoidal"]).max() for N in (25, 50)}
    assert e_hs[50] < 1e-5
    assert e_tr[50] < 1e-2
    assert e_hs[25] / e_hs[50] > 16.0  # ~2^5
    assert e_tr[25] / e_tr[50] > 4.0  # ~2^3


def test_objective_converges_with_the_mesh(plans):
    for tr, order in (("hermite-simpson", 4), ("trapezoidal", 2)):
        J = [plans[N, tr].objective for N in (25, 50, 100)]
        d1, d2 = abs(J[0] - J[1]), abs(J[1] - J[2])
        assert d2 < d1 / (2 ** order / 1.5), (tr, J)
    # Both transcriptions converge to the same optimum.
    assert plans[100, "trapezoidal"].objective == pytest.approx(plans[100, "hermite-simpson"].objective, rel=1e-3)
    assert plans[100, "hermite-simpson"].objective == pytest.approx(plans[50, "hermite-simpson"].objective, rel=1e-5)


def test_sample_is_the_transcription_interpolant(plans):
    p = plans[25, "hermite-simpson"]
    leg = LegModel.from_params(p.params)
    for k in range(p.intervals + 1):
        s = p.sample(p.t_s[k])
        np.testing.assert_allclose(np.concatenate([s.q, s.v]), p.x[k], atol=1e-12)
        np.testing.assert_allclose(s.tau, p.u[k], atol=1e-12)
        np.testing.assert_allclose(s.a, leg.forward_dynamics(p.x[k, :2], p.x[k, 2:], p.u[k]), atol=1e-8)
    for k in range(p.intervals):
        tm = 0.5 * (p.t_s[k] + p.t_s[k + 1])
        s = p.sample(tm)
        np.testing.assert_allclose(np.concatenate([s.q, s.v]), p.x_mid[k], atol=1e-9)
        np.testing.assert_allclose(s.tau, p.u_mid[k], atol=1e-12)
    # a is the time derivative of the sampled v (central differences). The HS state cubic makes
    # dq/dt (quadratic through the knot/midpoint rates) differ from the sampled v between nodes by
    # an interpolation error that vanishes under refinement.
    rng = np.random.default_rng(5)
    ts = rng.uniform(0.01, p.duration_s - 0.01, 20)
    eps = 1e-6
    gap = {}
    for N in (25, 50):
        pn = plans[N, "hermite-simpson"]
        g = 0.0
        for t in ts:
            sp, sm, s = pn.sample(t + eps), pn.sample(t - eps), pn.sample(t)
            np.testing.assert_allclose((sp.v - sm.v) / (2 * eps), s.a, atol=1e-4)
            g = max(g, np.max(np.abs((sp.q - sm.q) / (2 * eps) - s.v)))
        gap[N] = g
    assert gap[25] < 5e-3 and gap[50] < gap[25] / 3  # O(h^2): measured ratio 3.7
    # Clamped outside the stance.
    np.testing.assert_allclose(p.sample(-1.0).q, p.x[0, :2])
    np.testing.assert_allclose(p.sample(99.0).q, p.x[-1, :2])


def test_path_constraints_hold_at_collocation_points():
    # The knee bound alone (no leg-length bound, which would keep the knee bent by itself).
    opts = PlanOptions(intervals=20, knee_bounds_rad=(0.3, 2.8), friction_mu=0.5, hip_min_y_m=0.6, leg_length_bounds_frac=None)
    p = plan_stance(options=opts)
    assert p.success
    cols = p.columns()
    assert np.all(cols["theta2_rad"] >= 0.3 - 1e-7)
    assert np.all(cols["grf_y_N"] >= -1e-5)
    assert np.all(np.abs(cols["grf_x_N"]) <= 0.5 * cols["grf_y_N"] + 1e-5)
    assert np.all(cols["hip_y_m"] >= 0.6 - 1e-7)
    assert "knee_min" in p.active_constraints  # the unconstrained optimum straightens the knee


def test_free_end_with_kick_out_angle_and_free_duration():
    start, _, _ = stance_1_0()
    opts = PlanOptions(intervals=20)
    p = plan_stance(start=start, end=None, end_leg_angle_rad=math.pi - 2.0, duration_s=(0.4, 1.2), options=opts)
    assert p.success
    assert p.x[-1, 0] + 0.5 * p.x[-1, 1] == pytest.approx(math.pi - 2.0, abs=1e-9)
    assert 0.4 - 1e-9 <= p.duration_s <= 1.2 + 1e-9


def test_fatrop_staged_form_reaches_the_same_optimum(scenario, plans):
    """The stage-structured reformulation for fatrop is the same transcription (same optimum)."""
    for tr in ("hermite-simpson", "trapezoidal"):
        p = plan_from_scenario(scenario, solver="fatrop", transcription=tr)
        ref = plans[50, tr]
        assert p.success and p.solver == "fatrop"
        assert p.objective == pytest.approx(ref.objective, rel=1e-8)
        np.testing.assert_allclose(p.x, ref.x, atol=1e-5)
        assert np.max(np.abs(p.defects())) < 1e-8


def test_pd_simulation_guess_reaches_the_same_optimum(scenario, plans):
    """Seeded by a simulation of the paper's PD law (eq 9-12) instead of the kinematic guess."""
    p = plan_from_scenario(scenario, guess="pd")
    assert p.success
    assert p.objective == pytest.approx(plans[50, "hermite-simpson"].objective, rel=1e-9)


def test_work_and_rate_terms_trade_effort_as_weighted():
    """Adding a weighted term lowers that term's value and raises the plain effort (optimality trade-off)."""
    base = PlanOptions(intervals=20)
    ref = plan_stance(options=base)
    work = plan_stance(options=PlanOptions(intervals=20, w_work=50.0))
    rate = plan_stance(options=PlanOptions(intervals=20, w_rate=1e-3))
    for p in (ref, work, rate):
        assert p.success
        assert sum(p.objective_terms.values()) == pytest.approx(p.objective, rel=1e-9)
    assert work.metrics["positive_work_active_J"] < ref.metrics["positive_work_active_J"]
    assert rate.objective_terms["torque_rate"] / 1e-3 < plan_stance(options=PlanOptions(intervals=20, w_rate=1e-9)).objective_terms["torque_rate"] / 1e-9
    for p in (work, rate):
        assert p.metrics["int_tau1_sq_N2m2s"] + p.metrics["int_tau12_sq_N2m2s"] >= ref.objective * (1 - 1e-9)


def test_changing_a_weight_reuses_the_built_problem():
    """Weights are NLP parameters: a new weight solves the cached problem (no rebuild, no recompile)."""
    first = plan_stance(options=PlanOptions(intervals=12, w1=1.0))
    again = plan_stance(options=PlanOptions(intervals=12, w1=3.0))
    assert first.success and again.success
    assert again.build_time_s == 0.0  # served from the cache
    # ... and the weight really acts: tau1 is charged 3x, so the optimum moves effort to tau12.
    assert again.metrics["int_tau1_sq_N2m2s"] < first.metrics["int_tau1_sq_N2m2s"]
    assert again.objective_terms["effort_tau1"] == pytest.approx(3.0 * again.metrics["int_tau1_sq_N2m2s"])


def test_a_start_of_ones_own_borrows_nothing_from_stance_1_0():
    """Only the default start implies stance-1.0's end and duration; a user's start gets a free duration."""
    from afo_opt.planning.problems import DEFAULT_STANCE_DURATION_BOUNDS_S, LegState

    _, _, T0 = stance_1_0()
    p = plan_stance(start=LegState(1.85, 0.45, -1.2, -1.2), end_leg_angle_rad=1.2, options=PlanOptions(intervals=12))
    assert p.success
    lo, hi = DEFAULT_STANCE_DURATION_BOUNDS_S
    assert lo <= p.duration_s <= hi and abs(p.duration_s - T0) > 0.1
    assert p.x[-1][0] + 0.5 * p.x[-1][1] == pytest.approx(1.2, abs=1e-9)
