"""CasADi symbolic dynamics against Pinocchio's own algorithms (seeded random states, 1e-9)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from afo_opt.dynamics_casadi import CasadiLegDynamics
from afo_opt.model import LegModel
from afo_opt.params import LegParameters

TOL = 1e-9


def _states(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.uniform(-np.pi, np.pi, 2)
        v = rng.uniform(-10.0, 10.0, 2)
        a = rng.uniform(-100.0, 100.0, 2)
        T = rng.uniform(-300.0, 300.0, 2)
        yield q, v, a, T


@pytest.fixture(scope="module", params=[LegParameters(), LegParameters(m0_kg=62.0, m1_kg=2.5, com1_frac=0.3, com2_frac=0.7, I2_kgm2=0.2, g_mps2=9.81)])
def pair(request):
    leg = LegModel.from_params(request.param)
    return leg, CasadiLegDynamics.from_model(leg)


def test_against_pinocchio_algorithms(pair):
    leg, dyn = pair
    m, d = leg.model, leg.model.createData()
    for q, v, a, T in _states(200, 1):
        np.testing.assert_allclose(np.array(dyn.inverse_dynamics(q, v, a)).ravel(), pin.rnea(m, d, q, v, a), atol=TOL, rtol=0)
        np.testing.assert_allclose(np.array(dyn.forward_dynamics(q, v, T)).ravel(), pin.aba(m, d, q, v, T), atol=TOL, rtol=0)
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(np.array(dyn.mass_matrix(q)), M, atol=TOL, rtol=0)
        np.testing.assert_allclose(np.array(dyn.bias_forces(q, v)).ravel(), pin.nonLinearEffects(m, d, q, v), atol=TOL, rtol=0)


def test_actuator_map_ground_reaction_and_hip(pair):
    leg, dyn = pair
    for q, v, a, tau in _states(100, 2):
        acc = np.array(dyn.forward_dynamics_act(q, v, tau)).ravel()
        np.testing.assert_allclose(acc, leg.forward_dynamics(q, v, tau), atol=TOL, rtol=0)
        np.testing.assert_allclose(np.array(dyn.ground_reaction(q, v, a)).ravel(), leg.ground_reaction_N(q, v, a), atol=TOL, rtol=0)
        np.testing.assert_allclose(np.array(dyn.hip_position(q)).ravel(), leg.hip_position_m(q), atol=TOL, rtol=0)
        np.testing.assert_allclose(np.array(dyn.hip_velocity(q, v)).ravel(), leg.hip_jacobian(q) @ v, atol=TOL, rtol=0)


def test_ground_reaction_is_momentum_rate_minus_gravity():
    """Independent check: F = d/dt(sum m_i c_i') - m g, by finite differences of the centre of mass."""
    leg = LegModel.from_params()
    dyn = CasadiLegDynamics.from_model(leg)
    m, d = leg.model, leg.model.createData()
    mass = sum(m.inertias[i].mass for i in range(1, m.njoints))
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, v, a = rng.uniform(-2, 2, 2), rng.uniform(-3, 3, 2), rng.uniform(-20, 20, 2)

        def momentum(t):
            qt, vt = q + v * t + 0.5 * a * t * t, v + a * t
            pin.centerOfMass(m, d, qt, vt)
            return mass * d.vcom[0][:2].copy()

        h = 1e-5
        dp = (momentum(h) - momentum(-h)) / (2 * h)
        F = dp - mass * m.gravity.linear[:2]
        np.testing.assert_allclose(np.array(dyn.ground_reaction(q, v, a)).ravel(), F, atol=1e-5, rtol=0)


def test_model_changes_are_followed_without_params():
    """Edit the Pinocchio model itself (not LegParameters): the CasADi dynamics follow it."""
    leg = LegModel.from_params()
    model = leg.model.copy() if hasattr(leg.model, "copy") else pin.Model(leg.model)
    model.inertias[2] = pin.Inertia(9.0, np.array([0.1, 0.02, 0.0]), np.diag([0.01, 0.3, 0.3]))
    model.jointPlacements[2] = pin.SE3(pin.rpy.rpyToMatrix(0, 0, 0.3), np.array([0.35, 0.05, 0.0]))
    dyn = CasadiLegDynamics.from_model(model)
    d = model.createData()
    for q, v, a, T in _states(50, 4):
        np.testing.assert_allclose(np.array(dyn.forward_dynamics(q, v, T)).ravel(), pin.aba(model, d, q, v, T), atol=TOL, rtol=0)
        np.testing.assert_allclose(np.array(dyn.inverse_dynamics(q, v, a)).ravel(), pin.rnea(model, d, q, v, a), atol=TOL, rtol=0)
