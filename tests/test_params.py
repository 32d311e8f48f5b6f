"""LegParameters validation and the Mono-Bi actuation map (eq 1-2)."""

from __future__ import annotations

import numpy as np
import pytest

from afo_opt.params import (
    S_ACT,
    LegParameters,
    ParameterError,
    actuators_from_joint_torques,
    joint_torques_from_actuators,
)


def test_defaults_are_table_I():
    p = LegParameters()
    assert (p.m0_kg, p.m1_kg, p.m2_kg) == (50.0, 1.8, 3.6)
    assert (p.l1_m, p.l2_m, p.I1_kgm2, p.I2_kgm2) == (0.4, 0.4, 0.217, 0.434)
    assert (p.g_mps2, p.lm_ref_m) == (9.8, 0.78)
    assert p.total_mass_kg == pytest.approx(55.4)


@pytest.mark.parametrize(
    "change, key",
    [
        ({"m0_kg": 0.0}, "m0_kg"),
        ({"m1_kg": -1.0}, "m1_kg"),
        ({"I2_kgm2": 0.0}, "I2_kgm2"),
        ({"l1_m": -0.4, "l2_m": -0.4}, "l1_m"),
        ({"l2_m": 0.45}, "l2_m"),
        ({"lm_ref_m": 0.8}, "lm_ref_m"),  # straight knee: the leg cannot reach it with a bent knee
        ({"lm_ref_m": 0.0}, "lm_ref_m"),
        ({"com1_frac": 1.5}, "com1_frac"),
        ({"m0_kg": float("nan")}, "m0_kg"),
        ({"g_mps2": -9.8}, "g_mps2"),
    ],
)
def test_unphysical_parameters_name_the_key(change, key):
    with pytest.raises(ParameterError) as info:
        LegParameters(**change)
    assert str(info.value).startswith(key + ":")


def test_parameters_are_frozen_and_copyable():
    p = LegParameters()
    with pytest.raises(AttributeError):
        p.m0_kg = 60.0  # type: ignore[misc]
    q = p.with_(m0_kg=60.0)
    assert q.m0_kg == 60.0 and p.m0_kg == 50.0
    with pytest.raises(ParameterError):
        p.with_(m0_kg=-1.0)


def test_actuation_map_roundtrip_and_virtual_work():
    rng = np.random.default_rng(1)
    for _ in range(50):
        tau = rng.normal(size=2) * 100
        T = joint_torques_from_actuators(*tau)
        np.testing.assert_allclose(T, [tau[0] + tau[1], tau[1]])
        np.testing.assert_allclose(actuators_from_joint_torques(*T), tau, atol=1e-12)
        # Virtual work: (tau1, tau12) are conjugate to the absolute angles (theta1, theta12).
        dq = rng.normal(size=2)  # (dtheta1, dtheta2)
        dabs = np.array([dq[0], dq[0] + dq[1]])
        assert T @ dq == pytest.approx(tau @ dabs)
        np.testing.assert_allclose(S_ACT @ tau, T)
