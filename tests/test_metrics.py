"""Run metrics against closed-form values on synthetic time series."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afo_opt.metrics import compute_metrics


def synthetic(n: int = 20001, tau1_amp: float = 100.0, limit: float | None = None) -> dict[str, np.ndarray]:
    t = np.linspace(0.0, 2.0, n)
    tau1 = tau1_amp * np.sin(2 * np.pi * t)
    if limit is not None:
        tau1 = np.clip(tau1, -limit, limit)
    tau12 = np.full(n, 50.0)
    d1 = np.ones(n)
    d12 = -np.ones(n)
    return {
        "t_s": t,
        "step": (t >= 1.0).astype(int),
        "hip_x_m": 1.1 * t,
        "v_ly_mps": 1.0 + 0.1 * np.sin(2 * np.pi * t),
        "lm_m": np.full(n, 0.79),
        "tau1_Nm": tau1,
        "tau12_Nm": tau12,
        "T1_Nm": tau1 + tau12,
        "T2_Nm": tau12,
        "dtheta1_radps": d1,
        "dtheta12_radps": d12,
        "grf_x_N": 100.0 * np.sin(2 * np.pi * t),
        "grf_y_N": np.full(n, 500.0),
    }


def test_mono_bi_metrics_are_the_closed_form_values():
    m = compute_metrics(synthetic(), speed_ref_mps=1.0, lm_ref_m=0.78)
    assert m.steps == 2 and m.duration_s == pytest.approx(2.0)
    assert m.mean_speed_mps == pytest.approx(1.1)
    assert m.speed_error_mps == pytest.approx(0.1)
    assert m.rms_v_ly_error_mps == pytest.approx(0.1 / math.sqrt(2), rel=1e-6)
    assert m.rms_lm_error_m == pytest.approx(0.01, rel=1e-9)
    assert m.peak_tau1_Nm == pytest.approx(100.0, rel=1e-6)
    assert m.rms_tau1_Nm == pytest.approx(100 / math.sqrt(2), rel=1e-6)
    assert m.peak_tau12_Nm == m.rms_tau12_Nm == pytest.approx(50.0)
    # tau1 * dtheta1 is positive half the time: 100/pi J per period; tau12 * dtheta12 < 0 always.
    assert m.active_positive_work_per_step_J == pytest.approx(100 / math.pi, rel=1e-6)
    assert m.active_mean_power_W == pytest.approx(100 / math.pi, rel=1e-6)
    assert m.spring_work_J == 0.0
    assert m.peak_grf_N == pytest.approx(math.hypot(500, 100), rel=1e-8)
    assert m.min_grf_y_N == 500.0
    assert m.peak_friction_use == pytest.approx(0.2, rel=1e-6)
    assert m.success and m.qp_fallbacks == 0


def test_passive_spring_work_is_apart():
    m = compute_metrics(synthetic(), speed_ref_mps=1.0, lm_ref_m=0.78, actuation="passive-spring")
    assert m.spring_work_J == pytest.approx(-100.0)  # 50 N m against -1 rad/s for 2 s
    assert m.active_positive_work_per_step_J == pytest.approx(100 / math.pi, rel=1e-6)


def test_joint_actuators_count_ankle_and_knee_motors():
    m = compute_metrics(synthetic(), speed_ref_mps=1.0, lm_ref_m=0.78, actuation="joint")
    # T1 dtheta1 = 100 sin + 50 is positive on 2/3 of the period; T2 dtheta2 = -100 never.
    per_period = (100 * math.sqrt(3) + 50 * 4 * math.pi / 3) / (2 * math.pi)
    assert m.active_positive_work_per_step_J == pytest.approx(per_period, rel=1e-6)


def test_time_at_limit_fraction():
    m = compute_metrics(synthetic(tau1_amp=150.0, limit=100.0), speed_ref_mps=1.0, lm_ref_m=0.78, torque_limit_Nm=100.0)
    expected = 1 - (2 / math.pi) * math.asin(2 / 3)
    assert m.time_at_limit_frac == pytest.approx(expected, abs=1e-3)
    none = compute_metrics(synthetic(), speed_ref_mps=1.0, lm_ref_m=0.78, torque_limit_Nm=1000.0)
    assert none.time_at_limit_frac == 0.0


def test_lifting_foot_and_fallbacks_reported():
    cols = synthetic()
    cols["grf_y_N"] = cols["grf_y_N"] - 600.0 * (cols["t_s"] > 1.9)
    m = compute_metrics(cols, speed_ref_mps=1.0, lm_ref_m=0.78, counters={"fallbacks": 3}, success=False, status="x")
    assert m.min_grf_y_N == pytest.approx(-100.0)
    # The unloaded samples do not count for friction: the loaded ones need 0.2 at most.
    assert m.peak_friction_use == pytest.approx(0.2, rel=1e-6)
    light = dict(cols, grf_y_N=np.full(len(cols["t_s"]), 10.0))
    assert math.isnan(compute_metrics(light, speed_ref_mps=1.0, lm_ref_m=0.78, weight_N=543.0).peak_friction_use)
    assert m.qp_fallbacks == 3 and not m.success
    row = m.as_row()
    assert row["status"] == "x" and "active_mean_power_W" in row


def test_bad_actuation_and_empty_run():
    with pytest.raises(ValueError, match="actuation"):
        compute_metrics(synthetic(), speed_ref_mps=1.0, lm_ref_m=0.78, actuation="magic")  # type: ignore[arg-type]
    empty = {k: v[:0] for k, v in synthetic().items()}
    with pytest.raises(ValueError, match="empty"):
        compute_metrics(empty, speed_ref_mps=1.0, lm_ref_m=0.78)
