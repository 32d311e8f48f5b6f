"""Cartesian PD: its tangential form is the leg-coordinate law (independent check of J_leg), its
horizontal form a different law with a stated cost in leg-length accuracy."""

from __future__ import annotations

import numpy as np

from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.cartesian import CartesianPDController
from afo_opt.controllers.pd import LegPDController
from afo_opt.params import joint_torques_from_actuators
from afo_opt.simulate import simulate_stance

from .conftest import random_states

REF = ConstantSpeedReference(0.78, 1.0)


def test_tangential_form_equals_the_leg_coordinate_law(paper_model):
    cart = CartesianPDController(paper_model, REF, velocity_reference="tangential")
    pd = LegPDController(paper_model, REF)
    for q, v in random_states(30, seed=21):
        a, b = cart.command(0.0, q, v), pd.command(0.0, q, v)
        assert np.allclose(a.tau, b.tau, rtol=1e-10, atol=1e-7)


def test_joint_torques_are_J_transpose_F(paper_model):
    cart = CartesianPDController(paper_model, REF)
    for q, v in random_states(10, seed=22):
        cmd = cart.command(0.0, q, v)
        F = np.array([cmd.info["F_x_cmd_N"], cmd.info["F_y_cmd_N"]])
        # finite-difference Jacobian of the hip position: independent of Pinocchio's Jacobian
        J = np.zeros((2, 2))
        for j in range(2):
            dq = np.zeros(2)
            dq[j] = 1e-6
            J[:, j] = (paper_model.hip_position_m(q + dq) - paper_model.hip_position_m(q - dq)) / 2e-6
        assert np.allclose(joint_torques_from_actuators(cmd.tau1_Nm, cmd.tau12_Nm), J.T @ F, rtol=1e-6, atol=1e-4)


def test_horizontal_reference_costs_leg_length(paper_model):
    tr = simulate_stance(paper_model, CartesianPDController(paper_model, REF), [1.8, 0.4], [0, 0], reference=REF)
    pd = simulate_stance(paper_model, LegPDController(paper_model, REF), [1.8, 0.4], [0, 0], reference=REF)
    assert tr.status == "kicked_out"
    after = tr.columns["t_s"] > 0.1
    err_cart = np.max(np.abs(tr.columns["lm_m"][after] - 0.78))
    err_pd = np.max(np.abs(pd.columns["lm_m"][pd.columns["t_s"] > 0.1] - 0.78))
    assert err_cart > 2.0 * err_pd
