"""Passive spring controller: eq 13-15 with E1/E2, the guard, and runs that never produce NaN."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afo_opt import leg_coords as lc
from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.passive import PassiveSpringController, variable_kd
from afo_opt.controllers.pd import LegPDController
from afo_opt.gains import PDGains
from afo_opt.results import TIME_SERIES_COLUMNS
from afo_opt.simulate import STATUSES, simulate_stance

from .conftest import random_states

REF = ConstantSpeedReference(0.78, 1.0)


def _paper_eq12(th2, d1, d12, l, Kp, Kd, lm_ref, v_ref):
    """Eq (12) as printed, with v_ly_ref -> -v_ly_ref (E1)."""
    s, c = math.sin(th2 / 2), math.cos(th2 / 2)
    return -Kp * l * s * (lm_ref - 2 * l * c) + Kd * l * c * (-v_ref) - Kd * l**2 * (math.cos(th2) * d1 + d12)


def test_tau12_is_exactly_the_spring(paper_model):
    ctl = PassiveSpringController(paper_model, REF, K_fix_Nmprad=550.0, theta12_0_rad=1.9)
    for q, v in random_states(30, seed=11):
        cmd = ctl.command(0.0, q, v)
        assert cmd.tau12_Nm == 550.0 * (1.9 - (q[0] + q[1]))


def test_E2_gain_solves_eq12_equals_eq13(paper_model):
    """Independent check: the E2 Kd put into eq (12) gives the spring torque of eq (13); the printed (15) does not."""
    l, Kp = paper_model.params.l_m, 125000.0
    worst_printed = 0.0
    for q, v in random_states(40, seed=12):
        th2, d1, d12 = q[1], v[0], v[0] + v[1]
        th12 = q[0] + q[1]
        num, den = variable_kd(th2, d1, d12, th12, l, Kp, 0.78, 1.0, 550.0, 1.8)
        kd = num / den
        spring = 550.0 * (1.8 - th12)
        assert _paper_eq12(th2, d1, d12, l, Kp, kd, 0.78, 1.0) == pytest.approx(spring, rel=1e-9, abs=1e-8)
        # E2: the denominator equals l s v_lx - l c (v_ref - v_ly) (forward-y_l sign)
        v_lx, v_ly = lc.leg_velocity_mps(th2, d1, d12, l)
        s, c = math.sin(th2 / 2), math.cos(th2 / 2)
        assert den == pytest.approx(l * s * v_lx - l * c * (1.0 - v_ly), rel=1e-12, abs=1e-12)
        # the printed denominator (cos(thetam) dtheta1 - dtheta12) is a typo: it does not solve (12) = (13)
        den_printed = -l * c * 1.0 - l**2 * (math.cos(th2 / 2) * d1 - d12)
        worst_printed = max(worst_printed, abs(_paper_eq12(th2, d1, d12, l, Kp, num / den_printed, 0.78, 1.0) - spring))
    assert worst_printed > 1.0


def test_in_bounds_gain_is_the_pd_force_with_that_gain(paper_model):
    ctl = PassiveSpringController(paper_model, REF, Kd_max_Nspm=1e9)
    checked = 0
    for q, v in random_states(60, seed=13):
        cmd = ctl.command(0.0, q, v)
        if cmd.info["guard"] != 0.0:
            continue
        kd = cmd.info["Kd_Nspm"]
        pd = LegPDController(paper_model, REF, gains=PDGains(125000.0, kd, kd)).command(0.0, q, v)
        assert np.allclose(cmd.tau, pd.tau, rtol=1e-9, atol=1e-7)
        checked += 1
    assert checked >= 5


def test_guard_holds_when_velocity_is_tracked(paper_model):
    l = paper_model.params.l_m
    ctl = PassiveSpringController(paper_model, REF)
    q = np.array([1.6, 0.45])
    d1, d12 = lc.joint_rates_from_leg_velocity(q[1], 0.0, 1.0, l)  # exactly on the reference: den = 0
    v = np.array([d1, d12 - d1])
    cmd = ctl.command(0.0, q, v)
    assert cmd.info["guard"] == 1.0 and math.isfinite(cmd.tau1_Nm)
    assert cmd.info["Kd_Nspm"] == ctl.Kd_nominal_Nspm  # held from the stance start
    assert ctl.stats()["guard_holds"] == 1


def test_out_of_bounds_radial_fallback_gives_the_radial_pd_force(paper_model):
    l = paper_model.params.l_m
    ctl = PassiveSpringController(paper_model, REF, Kd_min_Nspm=0.0, Kd_max_Nspm=10.0)
    for q, v in random_states(20, seed=14):
        cmd = ctl.command(0.0, q, v)
        if cmd.info["guard"] != 2.0:
            continue
        d1, d12 = lc.absolute_rates(*v)
        v_lx, _ = lc.leg_velocity_mps(q[1], d1, d12, l)
        f_lx, _ = lc.leg_force_from_torques(q[1], cmd.tau1_Nm, cmd.tau12_Nm, l)
        assert f_lx == pytest.approx(125000.0 * (0.78 - lc.leg_length_m(q[1], l)) - 5000.0 * v_lx, rel=1e-9)
    assert ctl.stats()["guard_out_of_bounds"] > 0


def test_paper_passive_stance_kicks_out_with_leg_length_held(paper_model):
    tr = simulate_stance(paper_model, PassiveSpringController(paper_model, REF), [1.8, 0.4], [0.0, 0.0],
                         reference=REF)  # fmt: skip
    c = tr.columns
    assert tr.status == "kicked_out"
    assert np.max(np.abs(c["lm_m"][c["t_s"] > 0.1] - 0.78)) < 0.010
    assert np.all(c["tau12_Nm"] == 550.0 * (1.7 - c["theta12_rad"]))
    assert tr.counters["guard_activations"] == tr.counters["guard_holds"] + tr.counters["guard_out_of_bounds"]


@pytest.mark.parametrize(
    "K_fix, theta12_0, guard",
    [(550.0, 1.5, "radial"), (550.0, 2.2, "radial"), (550.0, 1.7, "clamp"), (0.0, 1.7, "radial"), (3000.0, 1.8, "clamp")],
)
def test_passive_never_traceback_or_nan(paper_model, K_fix, theta12_0, guard):
    ctl = PassiveSpringController(paper_model, REF, K_fix_Nmprad=K_fix, theta12_0_rad=theta12_0, guard=guard)
    tr = simulate_stance(paper_model, ctl, [1.8, 0.4], [0.0, 0.0], reference=REF, max_duration_s=1.5)
    assert tr.status in STATUSES and tr.message
    assert all(np.all(np.isfinite(tr.columns[k])) for k in TIME_SERIES_COLUMNS)


def test_documented_guard_outcomes(paper_model):
    """docs/simulation.md: clamping straightens the knee; theta12_0 = 2.0 never vaults over the ankle."""
    clamp = simulate_stance(paper_model, PassiveSpringController(paper_model, REF, guard="clamp"), [1.8, 0.4], [0, 0])
    assert clamp.status == "knee_singular" and clamp.columns["theta2_rad"][-1] < 0.01
    stall = simulate_stance(paper_model, PassiveSpringController(paper_model, REF, theta12_0_rad=2.0), [1.8, 0.4],
                            [0, 0], max_duration_s=1.0)  # fmt: skip
    assert stall.status == "max_duration" and np.max(stall.columns["hip_x_m"]) < 0.0  # never passes the ankle
