"""The QP tracking controller (qp, qp-passive) against independent derivations and other solvers."""

from __future__ import annotations

import itertools
import math

import numpy as np
import osqp
import pytest

from afo_opt import leg_coords as lc
from afo_opt.controllers.base import ConstantSpeedReference, ReferenceSample
from afo_opt.controllers.passive import variable_kd
from afo_opt.controllers.pd import LegPDController, leg_pd_torques
from afo_opt.controllers.qp import QPController, QPSolverError
from afo_opt.controllers.qp_problem import TickQP
from afo_opt.gains import pd_gains_from_pole
from afo_opt.model import LegModel
from afo_opt.params import S_ACT

MODEL = LegModel.from_params()
P = MODEL.params
L = P.l_m
W = 50.0
GAINS = pd_gains_from_pole(W, P.m0_kg)
REF = ConstantSpeedReference(P.lm_ref_m, 1.0)


def random_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A stance-like state: leg angle 1.0..2.1 rad, knee 0.2..1.2 rad, rates up to 3 rad/s."""
    th2 = rng.uniform(0.2, 1.2)
    alpha = rng.uniform(1.0, 2.1)
    return np.array([alpha - 0.5 * th2, th2]), rng.uniform(-3.0, 3.0, size=2)


def pd_force(q, v, ref: ReferenceSample) -> tuple[float, float]:
    """``(f_lx, f_ly)`` of eq 9-10, from the PD controller's own function (independent of the QP code)."""
    _, _, fx, fy = leg_pd_torques(q[1], v[0], v[0] + v[1], L, GAINS, ref.lm_m, ref.v_lx_mps, ref.v_ly_mps)
    return fx, fy


def leg_accel_fd(q, v, ddq, h=1e-6) -> np.ndarray:
    """``d/dt (v_lx, v_ly)`` by central differences along the motion (independent of J_leg_dot)."""

    def vl(s):
        qq, vv = q + s * v, v + s * ddq
        return np.array(lc.leg_velocity_mps(qq[1], vv[0], vv[0] + vv[1], L))

    return (vl(h) - vl(-h)) / (2 * h)


def leg_accel(q, v, ddq) -> np.ndarray:
    """Leg-frame acceleration from the library's J_leg and J_leg_dot."""
    d1, d12 = v[0], v[0] + v[1]
    return lc.J_leg(q[1], L) @ np.array([ddq[0], ddq[0] + ddq[1]]) + lc.J_leg_dot(q[1], d1, d12, L) @ np.array(
        [d1, d12]
    )


# ----------------------------------------------------------------- matrices
def test_ground_reaction_rows_match_model():
    rng = np.random.default_rng(1)
    qp = TickQP(MODEL, mu=0.7, unilateral=True)
    for _ in range(20):
        q, v = random_state(rng)
        ddq = rng.normal(scale=20.0, size=2)
        qp.fill(q, v, REF.sample(0.0))
        F = qp.ground_reaction_N(np.r_[ddq, 0.0, 0.0])
        np.testing.assert_allclose(F, MODEL.ground_reaction_N(q, v, ddq), rtol=1e-10, atol=1e-8)


def test_leg_acceleration_map_matches_finite_differences():
    rng = np.random.default_rng(2)
    qp = TickQP(MODEL)
    for _ in range(20):
        q, v = random_state(rng)
        ddq = rng.normal(scale=20.0, size=2)
        qp.fill(q, v, REF.sample(0.0))
        np.testing.assert_allclose(qp.leg_acceleration(np.r_[ddq, 0, 0]), leg_accel_fd(q, v, ddq), atol=1e-6)


def test_fixed_sparsity_pattern_keeps_explicit_zeros():
    qp = TickQP(MODEL)  # GRF rows disabled: their values are all 0, yet stay in the pattern
    qp.fill(np.array([1.8, 0.4]), np.zeros(2), REF.sample(0.0))
    A, Pm = qp.A_csc(), qp.P_csc()
    assert A.nnz == 16 and Pm.nnz == 10
    assert np.count_nonzero(A.data) < 16 and np.count_nonzero(Pm.data) < 10
    np.testing.assert_array_equal(A.toarray(), qp.A)
    np.testing.assert_array_equal(Pm.toarray(), np.triu(qp.P))


def test_osqp_set_up_once_and_updated(monkeypatch):
    calls = {"setup": 0}
    orig = osqp.OSQP.setup

    def counting(self, *a, **k):
        calls["setup"] += 1
        return orig(self, *a, **k)

    monkeypatch.setattr(osqp.OSQP, "setup", counting)
    ctrl = QPController(MODEL, REF, torque_limit_Nm=300.0, mu=1.0, unilateral=True)
    rng = np.random.default_rng(3)
    ctrl.reset(*random_state(rng))
    for k in range(50):
        ctrl.command(1e-3 * k, *random_state(rng))
    assert calls["setup"] == 1 and ctrl.stats()["qp_ticks"] == 50


# ------------------------------------------------------- tracking properties
@pytest.mark.parametrize("torque_reg", [0.0, 1e-8])
def test_unconstrained_qp_realises_the_commanded_acceleration(torque_reg):
    rng = np.random.default_rng(4)
    ctrl = QPController(MODEL, REF, torque_reg=torque_reg)
    for k in range(20):
        q, v = random_state(rng)
        cmd = ctrl.command(1e-3 * k, q, v)
        assert cmd.info["fallback"] == 0.0
        ddq = MODEL.forward_dynamics(q, v, cmd.tau)  # the real plant under the QP's torques
        fx, fy = pd_force(q, v, REF.sample(0.0))
        a_des = np.array([fx, fy]) / P.m0_kg
        # torque_reg = 1e-8 trades ~1e-5 of the commanded acceleration for torque (measured 3e-3 m/s^2 at most).
        tol = 1e-6 if torque_reg == 0.0 else 1e-4
        np.testing.assert_allclose(leg_accel_fd(q, v, ddq), a_des, atol=tol * (1 + np.abs(a_des).max()))


def _closed_loop(controller, q0, v0, T, h=1e-4):
    """RK4 with the controller evaluated at every stage (continuous-time control, no zero-order hold)."""

    def f(t, x):
        cmd = controller.command(t, x[:2], x[2:])
        return np.r_[x[2:], MODEL.forward_dynamics(x[:2], x[2:], cmd.tau)]

    x = np.r_[q0, v0]
    out = [x]
    controller.reset(q0, v0)
    for k in range(int(round(T / h))):
        t = k * h
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x)
    X = np.array(out)
    t = h * np.arange(len(X))
    lm = 2 * L * np.cos(X[:, 1] / 2)
    vl = np.array([lc.leg_velocity_mps(x[1], x[2], x[2] + x[3], L) for x in X])
    return t, lm, vl


def test_closed_loop_errors_decay_with_the_assigned_poles_and_the_paper_pd_only_approximates():
    # Paper posture, moving at 0.7 m/s forward and lengthening at 0.05 m/s: both errors start nonzero.
    q0 = np.array([1.8, 0.4])
    d1, d12 = lc.joint_rates_from_leg_velocity(0.4, 0.05, 0.7, L)
    v0 = np.array([d1, d12 - d1])
    T = 0.08
    qp = QPController(MODEL, REF, torque_reg=0.0)
    t, lm, vl = _closed_loop(qp, q0, v0, T)
    e0, de0 = P.lm_ref_m - lm[0], -vl[0, 0]
    e_lm = (e0 + (de0 + W * e0) * t) * np.exp(-W * t)  # e'' + 2 w e' + w^2 e = 0
    e_vy = (1.0 - vl[0, 1]) * np.exp(-2 * W * t)  # e' + 2 w e = 0
    assert np.max(np.abs((P.lm_ref_m - lm) - e_lm)) < 1e-8
    assert np.max(np.abs((1.0 - vl[:, 1]) - e_vy)) < 1e-7
    assert qp.stats()["qp_fallbacks"] == 0
    # The paper PD (eq 11-12) from the same start: gravity and link inertia make it miss the poles by
    # millimetres of leg length (the sag m0 g / Kp ~ 4 mm) and several cm/s of speed.
    t2, lm2, vl2 = _closed_loop(LegPDController(MODEL, REF), q0, v0, T)
    assert np.max(np.abs((P.lm_ref_m - lm2) - e_lm)) > 1e-3
    assert np.max(np.abs((1.0 - vl2[:, 1]) - e_vy)) > 1e-2


def eq11_12(q, v, lm_ref, v_ly_ref):
    """Eq (11)-(12) as printed, with E1's v_ly_ref -> -v_ly_ref (and v_lx_ref = 0)."""
    th2 = q[1]
    s, c = math.sin(th2 / 2), math.cos(th2 / 2)
    d1, d12 = v[0], v[0] + v[1]
    Kp, Kd = GAINS.Kp_Npm, GAINS.Kdy_Nspm
    e = lm_ref - 2 * L * c
    tau1 = Kp * L * s * e + Kd * L * c * (-v_ly_ref) - Kd * L**2 * (d1 + math.cos(th2) * d12)
    tau12 = -Kp * L * s * e + Kd * L * c * (-v_ly_ref) - Kd * L**2 * (math.cos(th2) * d1 + d12)
    return np.array([tau1, tau12])


def test_paper_force_mode_reproduces_eq11_12():
    rng = np.random.default_rng(5)
    for k in range(20):
        v_ref = rng.uniform(0.3, 2.0)
        ref = ConstantSpeedReference(rng.uniform(0.6, 0.79), v_ref)
        ctrl = QPController(MODEL, ref, reference_mode="paper-force")
        q, v = random_state(rng)
        cmd = ctrl.command(0.0, q, v)
        expected = eq11_12(q, v, ref.lm_ref_m, v_ref)
        np.testing.assert_allclose(cmd.tau, expected, rtol=1e-7, atol=1e-6)


# --------------------------------------------- constrained: least-squares best
def brute_force(q, v, ref, *, limit, mu, unilateral, passive=None, w=(1.0, 1.0), reg=1e-8):
    """Exact optimum of the reduced QP in tau by enumerating active sets (independent of the QP code).

    ``a_l(tau)`` and ``F(tau)`` are affine (ddq = M^-1 (S tau - h)); their maps come from
    LegModel.forward_dynamics / ground_reaction_N evaluated at tau = 0 and unit torques.
    """
    free = [0] if passive is not None else [0, 1]
    tau_fixed = np.zeros(2)
    if passive is not None:
        tau_fixed[1] = passive[0] * (passive[1] - (q[0] + q[1]))

    def maps(tau):
        ddq = MODEL.forward_dynamics(q, v, tau)
        return leg_accel(q, v, ddq), MODEL.ground_reaction_N(q, v, ddq)

    a0, F0 = maps(tau_fixed)
    B = np.zeros((2, len(free)))
    G = np.zeros((2, len(free)))
    for j, i in enumerate(free):
        e = tau_fixed.copy()
        e[i] += 1.0
        a1, F1 = maps(e)
        B[:, j], G[:, j] = a1 - a0, F1 - F0
    fx, fy = pd_force(q, v, ref)
    a_des = np.array([fx, fy]) / P.m0_kg
    Wm = np.diag(w)
    H = B.T @ Wm @ B + reg * np.eye(len(free))
    g = B.T @ Wm @ (a0 - a_des) + reg * tau_fixed[free]
    C, d = [], []  # C t <= d
    for j in range(len(free)):
        if limit is not None:
            row = np.zeros(len(free))
            row[j] = 1.0
            C += [row, -row]
            d += [limit, limit]
    if unilateral:
        C.append(-G[1])
        d.append(F0[1])
    if mu is not None:
        C += [G[0] - mu * G[1], -G[0] - mu * G[1]]
        d += [-(F0[0] - mu * F0[1]), F0[0] + mu * F0[1]]
    C, d = np.array(C).reshape(-1, len(free)), np.array(d)
    best = None
    for k in range(len(free) + 1):
        for act in itertools.combinations(range(len(d)), k):
            Ca = C[list(act)]
            K = np.block([[H, Ca.T], [Ca, np.zeros((k, k))]])
            try:
                sol = np.linalg.solve(K, np.r_[-g, d[list(act)]])
            except np.linalg.LinAlgError:
                continue
            t = sol[: len(free)]
            if np.all(C @ t <= d + 1e-9 * (1 + np.abs(d))):
                cost = 0.5 * t @ H @ t + g @ t
                if best is None or cost < best[0]:
                    best = (cost, t)
    if best is None:
        return None, math.nan  # infeasible
    tau = tau_fixed.copy()
    tau[free] = best[1]
    return tau, best[0]


@pytest.mark.parametrize(
    "limit, mu, unilateral, passive",
    [(150.0, None, False, None), (150.0, 0.6, True, None), (None, 0.5, True, None), (200.0, None, False, (550.0, 1.7)),
     (200.0, 0.8, True, (550.0, 1.7))],
)  # fmt: skip
def test_active_limits_give_the_least_squares_best(limit, mu, unilateral, passive):
    rng = np.random.default_rng(6)
    ctrl = QPController(MODEL, REF, torque_limit_Nm=limit, mu=mu, unilateral=unilateral, passive=passive)
    active = infeasible = stalled = 0
    for k in range(25):
        q, v = random_state(rng)
        cmd = ctrl.command(1e-3 * k, q, v)
        tau_bf, _ = brute_force(q, v, REF.sample(0.0), limit=limit, mu=mu, unilateral=unilateral, passive=passive)
        if tau_bf is None:  # no feasible torque: the QP must say so and fall back
            assert cmd.info["fallback"] == 1.0 and "infeasible" in cmd.info["status"]
            infeasible += 1
            continue
        if cmd.info["fallback"]:
            # OSQP may stall on a cold jump between unrelated states: reported and counted, never a wrong torque.
            assert cmd.info["status"] == "maximum iterations reached"
            stalled += 1
            continue
        if limit is not None:
            assert abs(cmd.tau1_Nm) <= limit * (1 + 1e-9)
            if passive is None:
                assert abs(cmd.tau12_Nm) <= limit * (1 + 1e-9)
        if mu is not None:
            Fx, Fy = MODEL.ground_reaction_N(q, v, MODEL.forward_dynamics(q, v, cmd.tau))
            tol = 1e-7 * (1 + abs(Fx) + abs(Fy))  # ADMM: feasible to its tolerance (micronewtons here)
            assert Fy >= -tol and abs(Fx) <= mu * Fy + tol
        np.testing.assert_allclose(cmd.tau, tau_bf, rtol=1e-6, atol=1e-5)
        active += cmd.saturated or ctrl.qp.grf_binding(ctrl._x)
    assert active >= 5  # the limits really were active at many of the states
    assert ctrl.stats()["qp_fallbacks"] == infeasible + stalled and infeasible <= 5 and stalled <= 1


def test_retry_solver_rescues_the_ticks_osqp_does_not_solve():
    rng = np.random.default_rng(6)  # the states of the limit test: OSQP stalls on some cold jumps
    kw = dict(torque_limit_Nm=150.0, mu=0.6, unilateral=True)
    plain, rescued = QPController(MODEL, REF, **kw), QPController(MODEL, REF, retry_solver="daqp", **kw)
    for k in range(60):
        q, v = random_state(rng)
        plain.command(1e-3 * k, q, v)
        cmd = rescued.command(1e-3 * k, q, v)
        tau_bf, _ = brute_force(q, v, REF.sample(0.0), limit=150.0, mu=0.6, unilateral=True)
        assert bool(cmd.info["fallback"]) == (tau_bf is None)
        if tau_bf is not None:
            np.testing.assert_allclose(cmd.tau, tau_bf, rtol=1e-6, atol=1e-5)
    st = rescued.stats()
    assert plain.stats()["qp_fallbacks"] >= 1  # without the retry these ticks fell back
    assert st["qp_retries"] >= plain.stats()["qp_fallbacks"] - st["qp_fallbacks"] >= 1
    assert st["qp_retry_successes"] == st["qp_retries"] - st["qp_fallbacks"]


def test_qp_passive_is_well_posed_where_eq15_is_singular():
    # A state with the velocity tracked (v_ly = v_ly_ref, v_lx = 0): E2's denominator is zero.
    th2, v_ref, K_fix, th12_0 = 0.5, 1.0, 550.0, 1.7
    q = np.array([1.9 - th2 / 2, th2])
    d1, d12 = lc.joint_rates_from_leg_velocity(th2, 0.0, v_ref, L)
    v = np.array([d1, d12 - d1])
    num, den = variable_kd(th2, d1, d12, q[0] + q[1], L, GAINS.Kp_Npm, P.lm_ref_m, v_ref, K_fix, th12_0)
    assert abs(den) < 1e-12 and abs(num) > 1.0  # Kd = num / den blows up
    ctrl = QPController(MODEL, ConstantSpeedReference(P.lm_ref_m, v_ref), passive=(K_fix, th12_0))
    cmd = ctrl.command(0.0, q, v)
    assert cmd.info["fallback"] == 0.0 and math.isfinite(cmd.tau1_Nm)
    assert cmd.tau12_Nm == pytest.approx(K_fix * (th12_0 - q[0] - q[1]), abs=1e-9)
    tau_bf, _ = brute_force(q, v, REF.sample(0.0), limit=None, mu=None, unilateral=False, passive=(K_fix, th12_0))
    np.testing.assert_allclose(cmd.tau, tau_bf, rtol=1e-7, atol=1e-6)


@pytest.mark.parametrize("backend", ["daqp", "quadprog", "clarabel", "proxqp", "qpsolvers:osqp"])
def test_osqp_agrees_with_other_backends_at_random_states(backend):
    import qpsolvers

    name = backend.split(":")[-1]
    assert name in qpsolvers.available_solvers, f"{name} is a declared dependency (pyproject extra 'qp')"
    rng = np.random.default_rng(7)
    kw = dict(torque_limit_Nm=150.0, mu=0.8, unilateral=True)
    a = QPController(MODEL, REF, **kw)
    b = QPController(MODEL, REF, solver=backend, **kw)
    n = 0
    for k in range(15):
        q, v = random_state(rng)
        ca, cb = a.command(1e-3 * k, q, v), b.command(1e-3 * k, q, v)
        if not (ca.info["fallback"] or cb.info["fallback"]):
            n += 1
            tol = 1e-3 if name == "proxqp" else 1e-5  # proxqp's default accuracy is coarser
            np.testing.assert_allclose(ca.tau, cb.tau, rtol=tol, atol=tol)
    assert n >= 10


def test_unknown_solver_is_a_clear_error():
    with pytest.raises(QPSolverError, match="nosuch"):
        QPController(MODEL, REF, solver="nosuch")


# ----------------------------------------------------- rate limit, fallback
def test_torque_rate_limit_bounds_the_change_per_tick():
    rate, dt = 2e4, 1e-3
    ctrl = QPController(MODEL, REF, torque_rate_limit_Nmps=rate)
    q = np.array([1.8, 0.4])
    d1, d12 = lc.joint_rates_from_leg_velocity(0.4, 0.0, 1.0, L)
    ctrl.reset(q, np.array([d1, d12 - d1]))
    prev = ctrl.command(0.0, q, np.array([d1, d12 - d1])).tau  # tracked: no rate box on the first tick
    for k in range(1, 20):
        # then at rest: the PD reference asks for ~2000 N m more, the rate limit lets 20 N m a tick through
        cur = ctrl.command(k * dt, q, np.zeros(2)).tau
        assert np.all(np.abs(cur - prev) <= rate * dt * (1 + 1e-7))
        prev = cur
    assert ctrl.stats()["qp_rate_limited"] >= 10


@pytest.mark.parametrize("fallback", ["pd", "hold"])
def test_infeasible_tick_falls_back_and_is_counted(fallback):
    # mu = 0 forbids any horizontal ground force, but 1 N m of torque cannot hold the leg: infeasible.
    ctrl = QPController(MODEL, REF, torque_limit_Nm=1.0, mu=0.0, unilateral=True, fallback=fallback)
    q, v = np.array([1.8, 0.4]), np.array([-1.0, 0.3])
    ctrl.reset(q, v)
    cmd = ctrl.command(0.0, q, v)
    assert cmd.info["fallback"] == 1.0 and cmd.info["status"] != "solved"
    assert ctrl.stats()["qp_fallbacks"] == 1
    if fallback == "pd":
        t1, t12, _, _ = leg_pd_torques(q[1], v[0], v[0] + v[1], L, GAINS, REF.lm_ref_m, 0.0, 1.0)
        np.testing.assert_allclose(cmd.tau, np.clip([t1, t12], -1.0, 1.0))
        assert cmd.saturated
    else:
        np.testing.assert_array_equal(cmd.tau, [0.0, 0.0])  # nothing applied before: hold zero


def test_dynamics_equality_holds_at_the_solution():
    rng = np.random.default_rng(8)
    ctrl = QPController(MODEL, REF, torque_limit_Nm=200.0, mu=1.0, unilateral=True)
    solved = 0
    for k in range(10):
        q, v = random_state(rng)
        if ctrl.command(0.0, q, v).info["fallback"]:
            continue
        solved += 1
        x = ctrl._x
        M, h = MODEL.mass_matrix(q), MODEL.bias_forces(q, v)
        np.testing.assert_allclose(M @ x[:2] + h, S_ACT @ x[2:], atol=1e-6)
    assert solved >= 8


# ------------------------------------------------------- plans, simulator
class _AnalyticPlan:
    """A smooth, exactly differentiable joint trajectory posing as a Plan (q, v, a, tau)."""

    def sample(self, t):
        from types import SimpleNamespace

        q = np.array([1.8 - 0.8 * t + 0.05 * np.sin(5 * t), 0.4 + 0.1 * np.sin(3 * t)])
        v = np.array([-0.8 + 0.25 * np.cos(5 * t), 0.3 * np.cos(3 * t)])
        a = np.array([-1.25 * np.sin(5 * t), -0.9 * np.sin(3 * t)])
        return SimpleNamespace(q=q, v=v, a=a, tau=np.array([1.0, 2.0]))


def test_plan_reference_is_consistent_with_its_own_derivatives():
    from afo_opt.controllers.plan_reference import PlanReference

    ref, h = PlanReference(_AnalyticPlan(), l_m=L), 1e-6
    for t in (0.0, 0.13, 0.4):
        r, rp, rm = ref.sample(t), ref.sample(t + h), ref.sample(t - h)
        assert r.v_lx_mps == pytest.approx((rp.lm_m - rm.lm_m) / (2 * h), abs=1e-8)
        assert r.a_lx_mps2 == pytest.approx((rp.v_lx_mps - rm.v_lx_mps) / (2 * h), abs=1e-7)
        assert r.a_ly_mps2 == pytest.approx((rp.v_ly_mps - rm.v_ly_mps) / (2 * h), abs=1e-7)
        assert r.tau_ff_Nm == (1.0, 2.0)


def test_moving_plan_errors_decay_with_the_assigned_poles():
    from afo_opt.controllers.plan_reference import PlanReference

    ref = PlanReference(_AnalyticPlan(), l_m=L)
    r0 = ref.sample(0.0)
    q0 = np.array([1.78, 0.43])  # off the plan in posture and speed
    v0 = np.array([-0.5, 0.0])
    t, lm, vl = _closed_loop(QPController(MODEL, ref, torque_reg=0.0), q0, v0, 0.06)
    R = [ref.sample(tt) for tt in t]
    e = np.array([r.lm_m for r in R]) - lm
    de0 = r0.v_lx_mps - vl[0, 0]
    ey = np.array([r.v_ly_mps for r in R]) - vl[:, 1]
    assert np.max(np.abs(e - (e[0] + (de0 + W * e[0]) * t) * np.exp(-W * t))) < 1e-8
    assert np.max(np.abs(ey - ey[0] * np.exp(-2 * W * t))) < 1e-7


def test_simulated_stance_qp_tracks_speed_where_the_paper_pd_sags():
    from afo_opt.controllers.factory import make_controller
    from afo_opt.problem_file import parse_problem
    from afo_opt.simulate import simulate_stance

    sc = parse_problem({"qp": {"mu": math.inf, "unilateral": False}})
    q0, v0 = np.array([1.8, 0.4]), np.zeros(2)
    err = {}
    for kind in ("pd", "qp"):
        ctrl = make_controller(kind, MODEL, sc)
        tr = simulate_stance(MODEL, ctrl, q0, v0, reference=REF)
        assert tr.success
        c = tr.columns
        late = c["t_s"] > 0.1  # after the start transient (poles at 50 and 100 rad/s)
        err[kind] = (np.max(np.abs(c["v_ly_mps"][late] - 1.0)), np.max(np.abs(c["lm_m"][late] - P.lm_ref_m)))
    assert tr.counters["qp_fallbacks"] == 0 and tr.counters["qp_ticks"] == tr.counters["ticks"]
    # Under a 1 kHz zero-order hold the QP tracks to a small fraction of the PD's gravity sag.
    # Measured: qp 6e-5 m/s and 1.5e-4 m (the hold's residual), pd 0.043 m/s and 3.6 mm.
    assert err["qp"][0] < 1e-3 < 1e-2 < err["pd"][0]
    assert err["qp"][1] < 3e-4 < 1e-3 < err["pd"][1]


@pytest.mark.parametrize("kind", ["qp", "qp-passive"])
def test_simulated_stance_with_limits_respects_them(kind):
    from afo_opt.controllers.factory import make_controller
    from afo_opt.problem_file import parse_problem
    from afo_opt.simulate import simulate_stance

    sc = parse_problem({"stance": {"torque_limit_Nm": 250.0}, "controller": {"kind": kind}})
    ctrl = make_controller(kind, MODEL, sc)
    tr = simulate_stance(MODEL, ctrl, np.array([1.8, 0.4]), np.zeros(2), reference=REF, torque_limit_Nm=250.0)
    assert tr.success
    c = tr.columns
    assert np.max(np.abs(c["tau1_Nm"])) <= 250.0 * (1 + 1e-9)
    if kind == "qp":
        assert np.max(np.abs(c["tau12_Nm"])) <= 250.0 * (1 + 1e-9)
        assert tr.counters["qp_fallbacks"] == 0
    else:  # the spring is passive: tau12 = K_fix (theta12_0 - theta12) exactly, unclipped
        np.testing.assert_allclose(c["tau12_Nm"], 550.0 * (1.7 - c["theta12_rad"]), rtol=0, atol=1e-9)
    assert tr.counters["qp_saturations"] > 0  # the standing start saturates
    ok = c["grf_y_N"] >= -1e-6  # unilateral and friction cone (mu = 1), except on counted fallback ticks
    fric = np.abs(c["grf_x_N"]) <= c["grf_y_N"] * (1 + 1e-7) + 1e-6
    assert np.count_nonzero(~(ok & fric)) <= tr.counters["qp_fallbacks"] + 1  # +1: the event row


# ---------------------------------------------------------------------- CLI
def _cli(*args, cwd):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-c", "from afo_opt.cli import main; main()", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=240)  # fmt: skip


def test_cli_simulate_tracks_a_plan_with_the_qp(tmp_path):
    import json
    from pathlib import Path

    problem = Path(__file__).resolve().parents[1] / "problems" / "stance-1.0.toml"
    r = _cli("plan", "-p", str(problem), "-o", str(tmp_path / "plan"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = _cli("simulate", "-c", "qp", "--plan", str(tmp_path / "plan"), "--qp-solver", "daqp", "--torque-limit", "300",
             "--no-plots", "-o", str(tmp_path / "sim"), cwd=tmp_path)  # fmt: skip
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "sim" / "trajectory.json").read_text())
    assert s["success"] and s["counters"]["qp_fallbacks"] == 0 and s["counters"]["qp_ticks"] > 100
    # Started on the plan, the QP stays on it: the leg length within 0.1 mm of the planned one.
    assert s["metrics"]["max_abs_lm_error_m"] < 1e-4


@pytest.mark.parametrize(
    "args, message",
    [(("--qp-solver", "nosuch"), "--qp-solver: unknown"), (("--plan", "missing-plan"), "--plan: ")],
)
def test_cli_bad_qp_options_are_one_line_errors(tmp_path, args, message):
    r = _cli("simulate", "-c", "qp", *args, "--no-plots", "-o", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
