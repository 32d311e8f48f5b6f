"""Initial guesses for the collocation problems.

The default guess is kinematic (about 1 ms, and it reaches the same optima as a
simulation of the paper's PD law, :func:`pd_simulation_guess`, which costs
about 80 ms): the leg angle ``alpha`` moves at a constant rate
from its start to its end value while the leg length is interpolated
linearly (eq 3-8 give the joint angles back), and the torques are those that
hold this motion, from inverse dynamics (Pinocchio RNEA) mapped to
``(tau1, tau12)`` (eq 1-2). A previous :class:`~afo_opt.planning.plan.Plan` can
seed a new problem instead (:func:`guess_from_plan`), rescaled in time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import LegModel
from ..params import actuators_from_joint_torques

__all__ = ["Guess", "kinematic_guess", "pd_simulation_guess", "guess_from_plan"]


@dataclass(frozen=True)
class Guess:
    """States ``x = (theta1, theta2, dtheta1, dtheta2)`` and torques ``(tau1, tau12)`` at given times.

    Attributes:
        duration_s: Duration the guess was made for, in seconds.
        t_s: Sample times, shape ``(n,)``.
        x: States, shape ``(n, 4)``.
        u: Actuator torques, shape ``(n, 2)``, N m.
    """

    duration_s: float
    t_s: np.ndarray
    x: np.ndarray
    u: np.ndarray

    def at(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear interpolation of states and torques at ``t_s``."""
        t_s = np.asarray(t_s, dtype=float)
        x = np.stack([np.interp(t_s, self.t_s, self.x[:, i]) for i in range(4)], axis=1)
        u = np.stack([np.interp(t_s, self.t_s, self.u[:, i]) for i in range(2)], axis=1)
        return x, u


def kinematic_guess(
    leg: LegModel,
    duration_s: float,
    alpha_start_rad: float,
    alpha_end_rad: float,
    lm_start_m: float,
    lm_end_m: float,
    samples: int = 201,
) -> Guess:
    """Constant leg-angle rate, linearly interpolated leg length, torques from inverse dynamics."""
    l = leg.params.l_m
    t = np.linspace(0.0, duration_s, samples)
    r = t / duration_s
    alpha = alpha_start_rad + (alpha_end_rad - alpha_start_rad) * r
    lm = np.clip(lm_start_m + (lm_end_m - lm_start_m) * r, 1e-3, 2 * l * (1 - 1e-9))
    dalpha = (alpha_end_rad - alpha_start_rad) / duration_s
    dlm = (lm_end_m - lm_start_m) / duration_s
    thetam = np.arccos(lm / (2 * l))
    dthetam = -dlm / (2 * l * np.sin(thetam))
    theta2, dtheta2 = 2 * thetam, 2 * dthetam
    theta1, dtheta1 = alpha - thetam, dalpha - dthetam
    x = np.stack([theta1, theta2, dtheta1 + 0 * t, dtheta2 + 0 * t], axis=1)
    u = np.empty((samples, 2))
    for k in range(samples):
        T = leg.inverse_dynamics(x[k, :2], x[k, 2:], np.zeros(2))
        u[k] = actuators_from_joint_torques(T[0], T[1])
    return Guess(duration_s, t, x, u)


def pd_simulation_guess(
    leg: LegModel,
    x0: np.ndarray,
    speed_mps: float,
    alpha_end_rad: float | None = None,
    omega_radps: float = 50.0,
    torque_limit_Nm: float | None = 300.0,
) -> Guess | None:
    """A stance simulated under the paper's leg-coordinate PD law (eq 9-12, poles of eq 16).

    From ``x0`` until kick-out (``alpha_end_rad``, default the mirror of the start), with
    the reference ``lm_ref``, ``v_ly_ref = speed_mps``. None when the simulation does
    not reach kick-out (the caller then falls back to :func:`kinematic_guess`).
    """
    from ..controllers.base import ConstantSpeedReference
    from ..controllers.pd import LegPDController
    from ..simulate import simulate_stance

    ref = ConstantSpeedReference(lm_ref_m=leg.params.lm_ref_m, v_ly_ref_mps=speed_mps)
    ctrl = LegPDController(leg, ref, omega_radps=omega_radps)
    x0 = np.asarray(x0, dtype=float)
    try:
        traj = simulate_stance(
            leg, ctrl, x0[:2], x0[2:], reference=ref, alpha_end_rad=alpha_end_rad, torque_limit_Nm=torque_limit_Nm,
            max_duration_s=3.0,
        )  # fmt: skip
    except ValueError:
        return None
    if not traj.success or traj.n_samples < 3:
        return None
    c = traj.columns
    t = np.asarray(c["t_s"], dtype=float)
    t, keep = np.unique(t, return_index=True)
    d12, d1 = np.asarray(c["dtheta12_radps"])[keep], np.asarray(c["dtheta1_radps"])[keep]
    x = np.stack([np.asarray(c["theta1_rad"])[keep], np.asarray(c["theta2_rad"])[keep], d1, d12 - d1], axis=1)
    u = np.stack([np.asarray(c["tau1_Nm"])[keep], np.asarray(c["tau12_Nm"])[keep]], axis=1)
    return Guess(float(t[-1] - t[0]), t - t[0], x, u)


def guess_from_plan(plan, duration_s: float | None = None, samples: int = 201) -> Guess:
    """A previous plan as a guess, stretched in time to ``duration_s`` (rates scaled to match)."""
    T0 = plan.duration_s
    T = T0 if duration_s is None else float(duration_s)
    t0 = np.linspace(0.0, T0, samples)
    xs, us = [], []
    for t in t0:
        s = plan.sample(t)
        xs.append(np.concatenate([s.q, s.v * (T0 / T)]))
        us.append(s.tau)
    if not math.isfinite(T) or T <= 0:
        raise ValueError(f"guess: duration must be > 0, got {T!r}")
    return Guess(T, t0 * (T / T0), np.array(xs), np.array(us))
