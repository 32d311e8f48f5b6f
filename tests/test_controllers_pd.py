"""Leg-coordinate PD (eq 9-12, E1) against the statics of leg_coords and the paper's written-out form."""

from __future__ import annotations

import math

import numpy as np

from afo_opt import leg_coords as lc
from afo_opt.controllers.base import Controller, ConstantSpeedReference
from afo_opt.controllers.pd import LegPDController
from afo_opt.gains import pd_gains_from_pole

from .conftest import random_states


def test_pd_is_the_leg_force_mapped_by_statics(paper_model):
    ref = ConstantSpeedReference(0.78, 1.0)
    ctl = LegPDController(paper_model, ref)
    assert isinstance(ctl, Controller)
    l = paper_model.params.l_m
    g = pd_gains_from_pole(50.0, 50.0)
    for q, v in random_states(20, seed=3):
        d1, d12 = lc.absolute_rates(v[0], v[1])
        v_lx, v_ly = lc.leg_velocity_mps(q[1], d1, d12, l)
        f_lx = g.Kp_Npm * (0.78 - lc.leg_length_m(q[1], l)) - g.Kdx_Nspm * v_lx
        f_ly = g.Kdy_Nspm * (1.0 - v_ly)
        cmd = ctl.command(0.0, q, v)
        assert np.allclose(cmd.tau, lc.torques_from_leg_force(q[1], f_lx, f_ly, l), rtol=1e-12, atol=1e-9)
        assert np.allclose(lc.leg_force_from_torques(q[1], cmd.tau1_Nm, cmd.tau12_Nm, l), (f_lx, f_ly), atol=1e-8)


def test_pd_matches_paper_eq_11_12_with_E1(paper_model):
    """Eq (11)-(12) as printed, with v_ly_ref -> -v_ly_ref (E1)."""
    ref = ConstantSpeedReference(0.78, 1.3)
    ctl = LegPDController(paper_model, ref, omega_radps=30.0)
    l = paper_model.params.l_m
    Kp, Kd = 50.0 * 30.0**2, 2 * 50.0 * 30.0
    for q, v in random_states(20, seed=5):
        th2 = q[1]
        s, c = math.sin(th2 / 2), math.cos(th2 / 2)
        d1, d12 = v[0], v[0] + v[1]
        e = 0.78 - 2 * l * c
        vref = -1.3
        tau1 = Kp * l * s * e + Kd * l * c * vref - Kd * l**2 * (d1 + math.cos(th2) * d12)
        tau12 = -Kp * l * s * e + Kd * l * c * vref - Kd * l**2 * (math.cos(th2) * d1 + d12)
        cmd = ctl.command(0.0, q, v)
        assert np.allclose(cmd.tau, (tau1, tau12), rtol=1e-12, atol=1e-9)
