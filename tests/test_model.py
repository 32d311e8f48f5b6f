"""The Pinocchio model against an independent Lagrangian derivation of the same leg."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from afo_opt.model import LegModel, build_model, load_urdf, model_to_urdf
from afo_opt.params import LegParameters, ParameterError, S_ACT

from .conftest import random_states


def lagrangian_dynamics(p: LegParameters, q, v):
    """Closed-form M(q), h(q, v) of a planar double pendulum with a tip mass (hand derivation)."""
    th1, th2 = q
    d1, d2 = v
    l1, l2 = p.l1_m, p.l2_m
    c1, c2 = p.com1_frac * l1, p.com2_frac * l2
    m0, m1, m2 = p.m0_kg, p.m1_kg, p.m2_kg
    cos2 = math.cos(th2)
    M11 = p.I1_kgm2 + m1 * c1**2 + p.I2_kgm2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * cos2) + m0 * (
        l1**2 + l2**2 + 2 * l1 * l2 * cos2
    )
    M12 = p.I2_kgm2 + m2 * (c2**2 + l1 * c2 * cos2) + m0 * (l2**2 + l1 * l2 * cos2)
    M22 = p.I2_kgm2 + m2 * c2**2 + m0 * l2**2
    H = (m2 * c2 + m0 * l2) * l1 * math.sin(th2)
    coriolis = np.array([-H * (2 * d1 * d2 + d2**2), H * d1**2])
    g = p.g_mps2
    G1 = g * ((m1 * c1 + (m2 + m0) * l1) * math.cos(th1) + (m2 * c2 + m0 * l2) * math.cos(th1 + th2))
    G2 = g * (m2 * c2 + m0 * l2) * math.cos(th1 + th2)
    return np.array([[M11, M12], [M12, M22]]), coriolis + np.array([G1, G2])


def energy(p: LegParameters, q, v) -> float:
    M, _ = lagrangian_dynamics(p, q, np.zeros(2))
    th1, th2 = q
    c1, c2 = p.com1_frac * p.l1_m, p.com2_frac * p.l2_m
    y1 = c1 * math.sin(th1)
    y2 = p.l1_m * math.sin(th1) + c2 * math.sin(th1 + th2)
    y0 = p.l1_m * math.sin(th1) + p.l2_m * math.sin(th1 + th2)
    return 0.5 * v @ M @ v + p.g_mps2 * (p.m1_kg * y1 + p.m2_kg * y2 + p.m0_kg * y0)


@pytest.mark.parametrize(
    "params",
    [LegParameters(), LegParameters(m0_kg=72.0, m1_kg=3.1, m2_kg=7.0, l1_m=0.45, l2_m=0.45, com1_frac=0.43, com2_frac=0.57, lm_ref_m=0.85)],
    ids=["paper", "other"],
)
def test_mass_matrix_bias_and_forward_dynamics_match_lagrangian(params):
    leg = LegModel.from_params(params)
    rng = np.random.default_rng(7)
    for q, v in random_states(200, seed=3):
        M_ref, h_ref = lagrangian_dynamics(params, q, v)
        np.testing.assert_allclose(leg.mass_matrix(q), M_ref, rtol=0, atol=1e-9)
        np.testing.assert_allclose(leg.bias_forces(q, v), h_ref, rtol=0, atol=1e-9)
        tau = rng.uniform(-300, 300, size=2)
        a_ref = np.linalg.solve(M_ref, S_ACT @ tau - h_ref)
        np.testing.assert_allclose(leg.forward_dynamics(q, v, tau), a_ref, rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(leg.inverse_dynamics(q, v, a_ref), S_ACT @ tau, atol=1e-8)
        np.testing.assert_allclose(leg.gravity_torques(q), lagrangian_dynamics(params, q, 0 * v)[1], atol=1e-9)


def test_unactuated_leg_conserves_energy(paper_model, paper_params):
    def rhs(_t, x):
        return np.concatenate([x[2:], paper_model.forward_dynamics(x[:2], x[2:], np.zeros(2))])

    x0 = np.array([1.8, 0.4, 0.5, -1.0])
    sol = solve_ivp(rhs, (0.0, 1.0), x0, rtol=1e-11, atol=1e-11, method="DOP853")
    e0 = energy(paper_params, x0[:2], x0[2:])
    drift = max(abs(energy(paper_params, x[:2], x[2:]) - e0) for x in sol.y.T)
    assert drift < 1e-6 * abs(e0) + 1e-6


def test_hip_frame_position_and_jacobian(paper_model):
    for q, v in random_states(50, seed=5):
        l = 0.4
        x = l * (math.cos(q[0]) + math.cos(q[0] + q[1]))
        y = l * (math.sin(q[0]) + math.sin(q[0] + q[1]))
        np.testing.assert_allclose(paper_model.hip_position_m(q), [x, y], atol=1e-12)
        h = 1e-6
        fd = np.column_stack(
            [(paper_model.hip_position_m(q + h * e) - paper_model.hip_position_m(q - h * e)) / (2 * h) for e in np.eye(2)]
        )
        np.testing.assert_allclose(paper_model.hip_jacobian(q), fd, atol=1e-8)


def test_ground_reaction_is_momentum_rate_minus_gravity(paper_model, paper_params):
    """F_ground = d/dt (sum m_i v_i) - m g, computed from finite differences of the COM velocity."""
    rng = np.random.default_rng(11)
    m_tot = paper_params.total_mass_kg
    model, data = paper_model.model, paper_model.model.createData()

    def com_velocity(q, v):
        pin.centerOfMass(model, data, q, v)
        return data.vcom[0][:2].copy()

    for q, v in random_states(30, seed=9):
        tau = rng.uniform(-200, 200, size=2)
        a = paper_model.forward_dynamics(q, v, tau)
        h = 1e-6
        dv = (com_velocity(q + h * v + 0.5 * h * h * a, v + h * a) - com_velocity(q - h * v + 0.5 * h * h * a, v - h * a)) / (2 * h)
        expected = m_tot * dv - m_tot * np.array([0.0, -paper_params.g_mps2])
        np.testing.assert_allclose(paper_model.ground_reaction_N(q, v, a), expected, atol=1e-4)
    # At rest the ground carries the whole weight.
    np.testing.assert_allclose(
        paper_model.ground_reaction_N(np.array([1.6, 0.5]), np.zeros(2), np.zeros(2)), [0.0, m_tot * 9.8], atol=1e-9
    )


def test_urdf_roundtrip_gives_the_same_dynamics(tmp_path, paper_params):
    path = tmp_path / "leg.urdf"
    path.write_text(model_to_urdf(paper_params))
    loaded = load_urdf(path, paper_params.g_mps2)
    built = build_model(paper_params)
    d1, d2 = loaded.createData(), built.createData()
    for q, v in random_states(20, seed=2):
        T = np.array([10.0, -5.0])
        np.testing.assert_allclose(pin.aba(loaded, d1, q, v, T), pin.aba(built, d2, q, v, T), atol=1e-6)


def test_load_urdf_rejects_missing_and_wrong_files(tmp_path):
    with pytest.raises(ParameterError, match="no such URDF"):
        load_urdf(tmp_path / "nope.urdf")
    bad = tmp_path / "one.urdf"
    bad.write_text(
        '<?xml version="1.0"?><robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    with pytest.raises(ParameterError, match="expected 2 revolute joints"):
        load_urdf(bad)
