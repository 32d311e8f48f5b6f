"""Walking (Section V): step-map poles, leg-change continuity, convergence of multi-step walks."""

from __future__ import annotations

import numpy as np
import pytest

from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.passive import PassiveSpringController
from afo_opt.controllers.pd import LegPDController
from afo_opt.results import TIME_SERIES_COLUMNS
from afo_opt.walking import WalkOptions, closed_loop_step_matrix, plan_step, simulate_walk, start_velocity

REF = ConstantSpeedReference(0.78, 1.0)
Q0 = np.array([1.8, 0.4])


@pytest.mark.parametrize("poles", [(0.0, 0.0), (0.3, -0.2), (0.5, 0.45), (-0.7, 0.1)])
@pytest.mark.parametrize("fixed_point", ["stance", "pendulum"])
def test_closed_loop_step_map_has_the_assigned_poles(paper_model, poles, fixed_point):
    plan = plan_step(paper_model, WalkOptions(step_poles=poles, fixed_point=fixed_point), Q0)
    M = closed_loop_step_matrix(plan)
    assert np.allclose(np.sort(np.linalg.eigvals(M).real), np.sort(poles), atol=1e-9)
    assert np.allclose(np.linalg.eigvals(M).imag, 0.0, atol=1e-9)
    # characteristic polynomial coefficients (trace, determinant) match (l1 + l2, l1 l2)
    assert np.trace(M) == pytest.approx(sum(poles), abs=1e-10)
    assert np.linalg.det(M) == pytest.approx(poles[0] * poles[1], abs=1e-10)
    if poles == (0.0, 0.0):  # deadbeat: any deviation is gone after two steps
        assert np.allclose(M @ M, 0.0, atol=1e-9)


def test_nominal_step_choices(paper_model):
    plan = plan_step(paper_model, WalkOptions(), Q0)
    assert plan.phi_r_rad == pytest.approx(2 * (2.0 - np.pi / 2))
    assert plan.T_s == pytest.approx(0.78 * plan.phi_r_rad / 1.0)
    assert plan.b_radps == pytest.approx(np.sqrt(9.8 / 0.78))
    assert plan.dphi_star_radps == pytest.approx(1.0 / 0.78)


@pytest.fixture(scope="module")
def pd_walk(paper_model):
    return simulate_walk(paper_model, LegPDController(paper_model, REF), WalkOptions(steps=10), reference=REF)


def test_pd_walk_from_paper_posture_converges(pd_walk):
    tr = pd_walk
    assert tr.success and tr.status == "completed" and len(tr.steps) == 10
    assert tr.counters["leg_changes"] == 9
    speeds = np.array([s["mean_speed_mps"] for s in tr.steps])
    assert np.all(np.abs(speeds[4:] - 1.0) < 0.05)
    assert list(np.unique(tr.columns["step"])) == list(range(10))
    assert all(np.all(np.isfinite(tr.columns[k])) for k in TIME_SERIES_COLUMNS)


def test_pd_walk_from_0_7_mps_converges(paper_model):
    v0 = start_velocity(Q0, 0.7, paper_model.params.l_m)
    tr = simulate_walk(paper_model, LegPDController(paper_model, REF), WalkOptions(steps=10), q0=Q0, v0=v0)
    assert tr.success
    speeds = np.array([s["mean_speed_mps"] for s in tr.steps])
    assert np.all(np.abs(speeds[4:] - 1.0) < 0.05)


def test_leg_change_keeps_hip_world_position_and_velocity(paper_model, pd_walk):
    """At each boundary: the two rows (old leg at kick-out, new leg at touch-down) give the same hip, by Pinocchio."""
    c = pd_walk.columns
    m = paper_model
    boundaries = np.nonzero(np.diff(c["step"]) == 1)[0]
    assert len(boundaries) == 9
    for i in boundaries:
        pos, vel = [], []
        for j in (i, i + 1):
            q = np.array([c["theta1_rad"][j], c["theta2_rad"][j]])
            v = np.array([c["dtheta1_radps"][j], c["dtheta12_radps"][j] - c["dtheta1_radps"][j]])
            pos.append(m.hip_position_m(q) + np.array([c["foot_x_m"][j], 0.0]))
            vel.append(m.hip_jacobian(q) @ v)
        assert c["t_s"][i] == c["t_s"][i + 1]
        assert np.allclose(pos[0], pos[1], atol=1e-12)
        assert np.allclose(vel[0], vel[1], atol=1e-10)
        assert c["foot_x_m"][i + 1] > c["foot_x_m"][i]  # the new foot lands ahead
    assert np.all(np.diff(c["hip_x_m"]) >= -1e-12)


def test_passive_walk_fails_with_a_stated_reason(paper_model):
    ctl = PassiveSpringController(paper_model, REF, theta12_0_rad=1.6)
    tr = simulate_walk(paper_model, ctl, WalkOptions(steps=5))
    assert tr.status == "leg_change_failed" and not tr.success
    assert "reach" in tr.message and tr.n_samples > 100
    assert all(np.all(np.isfinite(tr.columns[k])) for k in TIME_SERIES_COLUMNS)


def test_paper_passive_walk_completes(paper_model):
    """The configuration `afo-opt reproduce` uses for Fig 14-17 (K_fix = 550)."""
    ctl = PassiveSpringController(paper_model, REF, K_fix_Nmprad=550.0, theta12_0_rad=1.72)
    tr = simulate_walk(paper_model, ctl, WalkOptions(steps=10, step_angle_rad=0.8, fixed_point="pendulum"))
    assert tr.success, tr.message
    assert np.all(tr.columns["tau12_Nm"] == 550.0 * (1.72 - tr.columns["theta12_rad"]))


def test_foot_placed_under_the_hip_is_a_stated_failure(paper_model):
    opts = WalkOptions(steps=4, step_angle_rad=0.05, step_poles=(0.9, 0.9))
    tr = simulate_walk(paper_model, LegPDController(paper_model, REF), opts)
    assert tr.status == "leg_change_failed" and "under or ahead of the hip" in tr.message
    assert len(tr.steps) == 1 and tr.steps[0]["status"] == "kicked_out"


def test_touchdown_inclination_places_every_foot(paper_model):
    """With a touch-down inclination, each stance after a leg change starts at exactly that phi1 (eq 25)."""
    tr = simulate_walk(paper_model, LegPDController(paper_model, REF), WalkOptions(steps=4, touchdown_phi1_rad=-0.4))
    assert tr.success
    c = tr.columns
    for k in range(1, 4):
        i = int(np.argmax(c["step"] == k))
        assert np.pi / 2 - c["alpha_rad"][i] == pytest.approx(-0.4, abs=1e-12)
        assert tr.steps[k - 1]["u_D_rad"] == pytest.approx(tr.steps[k - 1]["pendulum_end"]["phi1_rad"] + 0.4, abs=1e-12)
