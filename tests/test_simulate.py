"""Simulator: the paper's PD stance acceptance, integrator accuracy, events and outputs."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

from afo_opt.controllers.base import Command, ConstantSpeedReference
from afo_opt.controllers.pd import LegPDController
from afo_opt.results import TIME_SERIES_COLUMNS, read_csv_columns
from afo_opt.simulate import rk4_step, simulate_stance, substeps_for

REF = ConstantSpeedReference(lm_ref_m=0.78, v_ly_ref_mps=1.0)


class _Const:
    """A controller returning fixed torques (or raising / NaN) for event tests."""

    def __init__(self, tau=(0.0, 0.0), fail_at=None, exc=None):
        self.name = "const"
        self.tau, self.fail_at, self.exc = tau, fail_at, exc

    def reset(self, q, v):
        pass

    def command(self, t_s, q, v):
        if self.fail_at is not None and t_s >= self.fail_at:
            if self.exc is not None:
                raise self.exc
            return Command(math.nan, 0.0)
        return Command(*self.tau)

    def stats(self):
        return {}


@pytest.fixture(scope="module")
def paper_run(paper_model):
    return simulate_stance(paper_model, LegPDController(paper_model, REF), [1.8, 0.4], [0.0, 0.0], reference=REF)


def test_paper_pd_stance_acceptance(paper_run):
    tr = paper_run
    c = tr.columns
    assert tr.success and tr.status == "kicked_out"
    after = c["t_s"] > 0.1
    assert np.max(np.abs(c["v_ly_mps"][after] - 1.0)) < 0.05 * 1.0
    assert np.max(np.abs(c["lm_m"][after] - 0.78)) < 0.010
    # the hip passes from behind the ankle (x < 0) to ahead of it (x > 0)
    assert c["hip_x_m"][0] < 0.0 < c["hip_x_m"][-1]
    # kick-out located exactly at the mirrored leg angle pi - alpha0
    assert abs(c["alpha_rad"][-1] - (math.pi - 2.0)) < 1e-7
    assert list(c)[: len(TIME_SERIES_COLUMNS)] == list(TIME_SERIES_COLUMNS)
    assert all(np.all(np.isfinite(c[k])) for k in TIME_SERIES_COLUMNS)


def test_halving_the_integration_step_changes_nothing_visible(paper_model, paper_run):
    assert paper_run.meta["substeps"] == 1  # 1 kHz: one RK4 step of MAX_STEP_S = 1 ms per period
    fine = simulate_stance(
        paper_model, LegPDController(paper_model, REF), [1.8, 0.4], [0.0, 0.0], reference=REF, substeps=2
    )
    a, b = paper_run.columns, fine.columns
    assert fine.status == "kicked_out" and len(a["t_s"]) == len(b["t_s"])
    assert abs(a["t_s"][-1] - b["t_s"][-1]) < 1e-8
    for k in ("theta1_rad", "theta2_rad", "dtheta1_radps", "dtheta12_radps"):
        assert np.max(np.abs(a[k] - b[k])) < 1e-8
    assert np.max(np.abs(a["tau1_Nm"] - b["tau1_Nm"])) < 1e-4


def test_default_substeps_keep_steps_at_most_1_ms():
    assert [substeps_for(rate) for rate in (1000.0, 500.0, 250.0, 2000.0, 333.0)] == [1, 2, 4, 1, 4]
    assert substeps_for(1000.0, 3) == 3
    with pytest.raises(ValueError, match="substeps"):
        substeps_for(1000.0, 0)


def test_rk4_step_matches_an_adaptive_integrator(paper_model):
    """One RK4 step (with and without a continuous spring) against DOP853 at tight tolerance."""
    from scipy.integrate import solve_ivp

    rng = np.random.default_rng(12)
    spring = lambda q, v: np.array([0.0, 550.0 * (1.72 - q[0] - q[1])])  # noqa: E731
    for _ in range(20):
        x = np.concatenate([[rng.uniform(1.2, 2.0), rng.uniform(0.2, 1.2)], rng.uniform(-3, 3, 2)])
        tau = rng.uniform(-200, 200, 2)
        h = 5e-4
        for passive in (None, spring):
            def rhs(_t, y, passive=passive):
                t = tau if passive is None else tau + passive(y[:2], y[2:])
                return np.concatenate([y[2:], paper_model.forward_dynamics(y[:2], y[2:], t)])

            ref = solve_ivp(rhs, (0.0, h), x, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
            np.testing.assert_allclose(rk4_step(paper_model, x, tau, h, passive), ref, rtol=0, atol=1e-10)


def test_rk4_conserves_energy_of_the_unactuated_leg(paper_model):
    """Zero torque: mechanical energy (Pinocchio's, independent of the integrator) is constant."""
    m = paper_model
    tr = simulate_stance(m, _Const(), [1.4, 1.2], [0.5, -0.3], max_duration_s=0.25, min_leg_length_m=0.05,
                         floor_m=-1.0)  # fmt: skip
    c = tr.columns
    energies = []
    for k in range(0, len(c["t_s"]), 10):
        q = np.array([c["theta1_rad"][k], c["theta2_rad"][k]])
        v = np.array([c["dtheta1_radps"][k], c["dtheta12_radps"][k] - c["dtheta1_radps"][k]])
        energies.append(pin.computeKineticEnergy(m.model, m.data, q, v) + pin.computePotentialEnergy(m.model, m.data, q))
    energies = np.array(energies)
    assert np.ptp(energies) < 1e-6 * abs(energies[0]) + 1e-6


def test_collapse_is_located_and_data_kept(paper_model):
    tr = simulate_stance(paper_model, _Const(), [1.8, 0.4], [0.0, 0.0], min_leg_length_m=0.5)
    assert not tr.success and tr.status == "leg_collapse"
    c = tr.columns
    assert abs(c["lm_m"][-1] - 0.5) < 1e-6
    assert np.all(c["lm_m"][:-1] > 0.5)
    assert tr.n_samples > 10 and "leg collapse" in tr.message


def test_non_finite_torque_stops_cleanly(paper_model):
    tr = simulate_stance(paper_model, _Const(tau=(10.0, 10.0), fail_at=0.05), [1.8, 0.4], [0.0, 0.0])
    assert tr.status == "non_finite_torque" and not tr.success
    assert all(np.all(np.isfinite(tr.columns[k])) for k in TIME_SERIES_COLUMNS)
    # The state reached at the failing tick is kept, with the torque held up to it.
    assert abs(tr.columns["t_s"][-1] - 0.05) < 1e-12
    assert tr.columns["tau1_Nm"][-1] == 10.0 and tr.columns["tau12_Nm"][-1] == 10.0


def test_failure_on_the_first_tick_keeps_the_start_state(paper_model):
    """A controller that fails at once still gives a one-sample run (no empty table), in a walk too."""
    from afo_opt.walking import WalkOptions, simulate_walk

    tr = simulate_stance(paper_model, _Const(fail_at=0.0), [1.8, 0.4], [0.0, 0.0])
    assert tr.status == "non_finite_torque" and tr.n_samples == 1
    assert tr.columns["theta1_rad"][0] == 1.8 and tr.columns["tau1_Nm"][0] == 0.0
    walk = simulate_walk(paper_model, _Const(fail_at=0.0), WalkOptions(steps=3))
    assert not walk.success and walk.n_samples == 1 and walk.status == "non_finite_torque"


def test_controller_exception_is_a_status(paper_model):
    tr = simulate_stance(paper_model, _Const(fail_at=0.01, exc=RuntimeError("solver died")), [1.8, 0.4], [0, 0])
    assert tr.status == "controller_error" and "solver died" in tr.message


def test_torque_limit_saturates_and_counts(paper_model):
    tr = simulate_stance(paper_model, LegPDController(paper_model, REF), [1.8, 0.4], [0.0, 0.0], torque_limit_Nm=60.0)
    c = tr.columns
    assert np.max(np.abs(c["tau1_Nm"])) <= 60.0 + 1e-12 and np.max(np.abs(c["tau12_Nm"])) <= 60.0 + 1e-12
    assert tr.counters["saturations"] == int(np.sum(c["saturated"][:-1])) > 0


def test_start_past_an_event_is_rejected(paper_model):
    with pytest.raises(ValueError, match="leg_collapse"):
        simulate_stance(paper_model, _Const(), [1.0, 2.9], [0.0, 0.0])


def test_write_round_trips(tmp_path, paper_run):
    csv_path, json_path = paper_run.write(tmp_path, "stance")
    back = read_csv_columns(csv_path)
    for k in TIME_SERIES_COLUMNS:
        assert np.array_equal(back[k], np.asarray(paper_run.columns[k], dtype=float))
    summary = json.loads(json_path.read_text())
    assert summary["success"] is True and summary["status"] == "kicked_out"
    assert summary["metrics"]["max_abs_lm_error_m"] < 0.03


class _Spring:
    """A pure biarticular spring, declared passive so the simulator applies it continuously."""

    name = "spring"
    actuation = "passive-spring"

    def __init__(self, K=550.0, th0=1.7):
        self.K, self.th0 = K, th0

    def passive_torque_Nm(self, q, v):
        return 0.0, self.K * (self.th0 - (q[0] + q[1]))

    def reset(self, q, v):
        pass

    def command(self, t_s, q, v):
        return Command(*self.passive_torque_Nm(q, v))

    def stats(self):
        return {}


def test_passive_spring_is_applied_continuously_energy_conserved(paper_model):
    """Spring energy + mechanical energy is constant only if the spring is not sampled-and-held."""
    m, spring = paper_model, _Spring(K=550.0, th0=1.7)
    tr = simulate_stance(m, spring, [1.5, 1.0], [0.0, 0.0], max_duration_s=0.3, min_leg_length_m=0.05, floor_m=-1.0)
    c = tr.columns
    e = []
    for k in range(0, len(c["t_s"]), 7):
        q = np.array([c["theta1_rad"][k], c["theta2_rad"][k]])
        v = np.array([c["dtheta1_radps"][k], c["dtheta12_radps"][k] - c["dtheta1_radps"][k]])
        e.append(pin.computeKineticEnergy(m.model, m.data, q, v) + pin.computePotentialEnergy(m.model, m.data, q)
                 + 0.5 * 550.0 * (1.7 - q[0] - q[1]) ** 2)  # fmt: skip
    assert np.ptp(e) < 1e-6 * abs(e[0])
    assert np.all(c["tau12_Nm"] == 550.0 * (1.7 - c["theta12_rad"]))


def test_hip_below_floor_is_located(paper_model):
    tr = simulate_stance(paper_model, _Const(), [1.8, 0.4], [0.0, 0.0], min_leg_length_m=0.05, floor_m=0.6)
    assert tr.status == "hip_below_floor" and not tr.success
    assert abs(tr.columns["hip_y_m"][-1] - 0.6) < 1e-6


def test_max_duration_keeps_the_whole_run(paper_model):
    tr = simulate_stance(paper_model, _Const(tau=(0.0, 0.0)), [1.4, 1.2], [0.0, 0.0], max_duration_s=0.05,
                         min_leg_length_m=0.05, floor_m=-1.0)  # fmt: skip
    assert tr.status == "max_duration" and abs(tr.columns["t_s"][-1] - 0.05) < 1e-12


def test_written_files_get_ordinary_permissions(tmp_path, paper_run):
    """Atomic writes must not leave owner-only files (mkstemp's 0600) in a shared results folder."""
    import os
    import stat

    old = os.umask(0o022)
    try:
        csv_path, json_path = paper_run.write(tmp_path, "perm")
    finally:
        os.umask(old)
    for p in (csv_path, json_path):
        assert stat.S_IMODE(p.stat().st_mode) == 0o644
