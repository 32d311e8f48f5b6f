"""Job registry: a job name -> ``function(scenario) -> dict`` of metrics.

A job function takes a validated :class:`~afo_opt.problem_file.Scenario` and
returns a flat dict of scalar metrics (float, int, bool or str). Two keys are
reserved: ``success`` (bool, default True) and ``message`` (str), which become
the row's status (``ok`` / ``failed``) and message. A job that raises gives a
row with status ``error`` and the exception as its message. Jobs import their
heavy modules inside the function, so that each worker process builds its
own models.

A job may also be named ``"package.module:function"`` (``--job``), to run
one's own function on the workers.

Built-in jobs:

- ``simulate``: the scenario's stance (``walk.steps == 1``) or walk
  (``steps > 1``) with its controller; metrics from the trajectory.
- ``plan``: the trajectory optimisation of the scenario (a periodic step at
  ``stance.speed_mps``); metrics from the plan.
- ``compare``: controller comparison (needs ``afo_opt.metrics``).
- ``statics``: cheap, closed form: PD gains (eq 16), the start posture in leg
  coordinates (eq 3-4), and the actuator torques and leg-frame force (eq 5)
  that hold it against gravity.
- ``drop``: the leg released from its start state with only the passive
  biarticular spring (eq 13, no actuation), integrated for
  ``stance.max_duration_s`` by an adaptive Runge-Kutta method; its energy drift
  checks the integration (the system is conservative).

Trajectory metrics come from :func:`afo_opt.metrics.compute_metrics`, the
function ``compare`` uses too.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

__all__ = ["JOBS", "JobUnavailable", "register_job", "get_job", "job_names"]

JobFn = Callable[[Any], dict[str, Any]]

JOBS: dict[str, JobFn] = {}


class JobUnavailable(RuntimeError):
    """A job whose library part does not exist in this installation."""


def register_job(name: str) -> Callable[[JobFn], JobFn]:
    """Decorator: register ``function(scenario) -> dict`` under ``name``."""

    def deco(fn: JobFn) -> JobFn:
        JOBS[name] = fn
        return fn

    return deco


def get_job(name: str) -> JobFn:
    """The job function of ``name``: a registered name, or ``"package.module:function"``.

    The import-path form lets a study run a user's own job on spawned or Dask
    workers (each worker imports the module itself).

    Raises:
        KeyError: unknown name or unimportable path (the message names it).
    """
    if name in JOBS:
        return JOBS[name]
    if ":" in name:
        import importlib

        module, _, attr = name.partition(":")
        try:
            fn = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError, ValueError) as exc:
            raise KeyError(f"cannot import job {name!r}: {type(exc).__name__}: {exc}") from None
        if not callable(fn):
            raise KeyError(f"job {name!r} is not callable")
        return fn
    raise KeyError(f"unknown job {name!r} (known: {', '.join(job_names())}, or package.module:function)")


def job_names() -> list[str]:
    return sorted(JOBS)


# ---------------------------------------------------------------------------
# Cheap, closed-form and passive jobs (no controller, no planner).


@register_job("statics")
def statics_job(scenario: Any) -> dict[str, Any]:
    """Gains and the static holding effort of the start posture."""
    from .. import leg_coords as lc
    from ..gains import pd_gains_from_pole
    from ..model import LegModel
    from ..params import actuators_from_joint_torques

    params = scenario.leg_params()
    s = scenario.start
    gains = pd_gains_from_pole(scenario.stance.omega_radps, params.m0_kg)
    model = LegModel.from_params(params)
    q = np.array([s.theta1_rad, s.theta2_rad])
    T_grav = model.gravity_torques(q)  # joint torques (T1, T2) that balance gravity
    tau1, tau12 = (float(t) for t in actuators_from_joint_torques(*T_grav))  # eq 1-2 inverted
    f_lx, f_ly = lc.leg_force_from_torques(s.theta2_rad, tau1, tau12, params.l_m)
    return {
        "Kp_Npm": gains.Kp_Npm,
        "Kd_Nspm": gains.Kdy_Nspm,
        "lm_m": lc.leg_length_m(s.theta2_rad, params.l_m),
        "alpha_rad": lc.leg_angle_rad(s.theta1_rad, s.theta2_rad),
        "hold_tau1_Nm": tau1,
        "hold_tau12_Nm": tau12,
        "hold_f_lx_N": float(f_lx),
        "hold_f_ly_N": float(f_ly),
        "total_mass_kg": params.total_mass_kg,
    }


def mechanical_energy_J(params: Any, K_fix: float, theta12_0: float, q: np.ndarray, v: np.ndarray, M: np.ndarray) -> float:
    """Kinetic + gravitational + spring energy of the leg (spring of eq 13)."""
    th1, th2 = q
    th12 = th1 + th2
    y_c1 = params.com1_frac * params.l1_m * math.sin(th1)
    y_knee = params.l1_m * math.sin(th1)
    y_c2 = y_knee + params.com2_frac * params.l2_m * math.sin(th12)
    y_hip = y_knee + params.l2_m * math.sin(th12)
    potential = params.g_mps2 * (params.m1_kg * y_c1 + params.m2_kg * y_c2 + params.m0_kg * y_hip)
    return 0.5 * float(v @ M @ v) + potential + 0.5 * K_fix * (theta12_0 - th12) ** 2


@register_job("drop")
def drop_job(scenario: Any) -> dict[str, Any]:
    """Passive release: spring torque only (eq 13), energy drift as the self-check."""
    from scipy.integrate import solve_ivp

    from ..model import LegModel

    params = scenario.leg_params()
    model = LegModel.from_params(params)
    K = scenario.controller.K_fix_Nmprad
    th0 = scenario.controller.theta12_0_rad
    s = scenario.start
    # dtheta2 = dtheta12 - dtheta1 (relative knee rate of the Pinocchio model).
    x0 = np.array([s.theta1_rad, s.theta2_rad, s.dtheta1_radps, s.dtheta12_radps - s.dtheta1_radps])

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        tau12 = K * (th0 - (x[0] + x[1]))
        return np.concatenate([x[2:], model.forward_dynamics(x[:2], x[2:], np.array([0.0, tau12]))])

    T = scenario.stance.max_duration_s
    sol = solve_ivp(rhs, (0.0, T), x0, method="RK45", rtol=1e-10, atol=1e-10)
    if not sol.success:
        return {"success": False, "message": f"integration failed: {sol.message}"}
    xT = sol.y[:, -1]
    E0 = mechanical_energy_J(params, K, th0, x0[:2], x0[2:], model.mass_matrix(x0[:2]))
    ET = mechanical_energy_J(params, K, th0, xT[:2], xT[2:], model.mass_matrix(xT[:2]))
    return {
        "duration_s": T,
        "n_rhs": int(sol.nfev),
        "theta1_end_rad": float(xT[0]),
        "theta2_end_rad": float(xT[1]),
        "energy_start_J": E0,
        "energy_drift_J": ET - E0,
    }


# ---------------------------------------------------------------------------
# Library jobs: simulate, plan, compare.


def _run_metrics(traj: Any, scenario: Any) -> dict[str, Any]:
    """The run's row: :func:`afo_opt.metrics.metrics_of`, exactly as ``afo-opt compare`` scores it."""
    from ..metrics import metrics_of

    row = metrics_of(traj, scenario).as_row()
    row["run_status"] = row.pop("status")
    return row


@register_job("simulate")
def simulate_job(scenario: Any) -> dict[str, Any]:
    """The scenario's stance (``walk.steps == 1``) or walk, with its controller.

    Runs :func:`afo_opt.walking.simulate_scenario`, the one entry point the
    ``simulate`` and ``reproduce`` commands share.
    """
    from ..walking import simulate_scenario

    traj = simulate_scenario(scenario)
    return _run_metrics(traj, scenario)


@register_job("plan")
def plan_job(scenario: Any) -> dict[str, Any]:
    """The scenario's ``[plan]`` problem (periodic step at ``stance.speed_mps`` by default)."""
    from ..planning.scenario import plan_from_scenario

    plan = plan_from_scenario(scenario)
    ok = bool(plan.success)
    nan = float("nan")
    # A failed solve's last iterate is not a result: its numbers stay blank (NaN) in the row.
    value = (lambda v: nan if v is None else float(v)) if ok else (lambda v: nan)
    out: dict[str, Any] = {
        "success": ok,
        "message": f"{plan.kind}: {plan.status}",
        "solver_status": plan.status,
        "iterations": int(plan.iterations),
        "objective": value(plan.objective),
        "max_defect": value(plan.max_defect),
        "duration_s": value(plan.duration_s),
        "step_length_m": value(plan.step_length_m),
    }
    # solve_time_s / build_time_s are timings (depend on the machine and the
    # per-process problem cache): the row's wall_time_s covers them.
    out.update({f"plan_{k}": value(v) for k, v in sorted(plan.metrics.items())})
    if plan.spring:
        out["spring_K_fix_Nmprad"] = value(plan.spring["K_fix_Nmprad"])
        out["spring_theta12_0_rad"] = value(plan.spring["theta12_0_rad"])
    return out


@register_job("compare")
def compare_job(scenario: Any) -> dict[str, Any]:
    """Every controller variant on the scenario (:func:`afo_opt.compare.compare_scenario`).

    One row per case with ``<variant>.<metric>`` columns; ``success`` only when
    every variant succeeded.
    """
    try:
        from ..compare import compare_scenario
    except ImportError:
        raise JobUnavailable("the compare job needs afo_opt.compare (not available)") from None
    return dict(compare_scenario(scenario).as_row())
