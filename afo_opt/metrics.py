"""The comparison metrics of one run, from its time series (one function for compare and batch).

Everything is computed from the CONVENTIONS.md columns of a run (``t_s``,
``hip_x_m``, ``v_ly_mps``, ``lm_m``, torques, joint rates, ground reaction),
so a plan, a simulation or a CSV read back from disk give the same numbers.
Integrals use the trapezoidal rule on the samples.

Actuator work. Power is ``tau1 * dtheta1`` for the monoarticular pair and
``tau12 * dtheta12`` for the biarticular pair (they are conjugate to the
absolute angles, :mod:`afo_opt.params`). A controller that commands joint
torques directly (``cartesian``: an ankle motor and a monoarticular knee
motor) has actuators ``T1 * dtheta1`` and ``T2 * dtheta2`` instead. Only
positive work is counted (a motor that brakes is not assumed to regenerate).
When ``tau12`` is the passive spring its work is reported apart: it is free.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal, Mapping

import numpy as np

__all__ = ["Actuation", "RunMetrics", "compute_metrics", "metrics_of"]

#: How the run's torques are produced (see the module docstring).
Actuation = Literal["mono-bi", "passive-spring", "joint"]

# A torque within this fraction of its limit counts as "at the limit".
_AT_LIMIT_REL = 1e-6

#: Friction use is measured where the normal force is at least this fraction of the weight:
#: near zero load the ratio |grf_x| / grf_y says nothing about slipping but blows up.
LOADED_FRAC = 0.05


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    if len(t) < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def _rms(x: np.ndarray, t: np.ndarray) -> float:
    """Time-weighted root mean square (trapezoidal), NaN for an empty run."""
    duration = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    if duration <= 0.0:
        return float(np.sqrt(np.mean(x**2))) if len(x) else math.nan
    return math.sqrt(max(_trapz(x**2, t), 0.0) / duration)


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of one run (a stance or a walk), all in SI units named by suffix.

    Attributes:
        success: Whether the run reached its end (kick-out / all steps) without failure.
        status: Short machine-readable end state (e.g. ``"completed"``, ``"leg_collapse"``).
        message: Human-readable reason for the status.
        steps: Number of stances begun.
        duration_s: Simulated time, in seconds.
        mean_speed_mps: Mean forward hip speed (world ``x`` displacement / time), in m/s.
        speed_error_mps: ``mean_speed_mps - speed_ref_mps``, in m/s.
        rms_v_ly_error_mps: RMS of ``v_ly - speed_ref`` over the run, in m/s.
        rms_lm_error_m: RMS of ``lm - lm_ref`` over the run, in metres.
        peak_tau1_Nm, rms_tau1_Nm: Peak of ``|tau1|`` and its RMS, in N m.
        peak_tau12_Nm, rms_tau12_Nm: Peak of ``|tau12|`` and its RMS, in N m.
        active_positive_work_per_step_J: Positive work of the active actuators per step, in J.
        active_mean_power_W: Active positive work divided by duration, in W.
        spring_work_J: Net work done by the passive spring (0 without one), in J.
        time_at_limit_frac: Fraction of the run with an active actuator at its torque limit.
        peak_grf_N: Peak magnitude of the ankle's ground reaction, in N.
        min_grf_y_N: Smallest normal ground reaction (negative means the foot would lift), in N.
        peak_friction_use: Peak ``|grf_x| / grf_y``, the friction coefficient the run needs, over the
            samples where the foot is loaded (``grf_y`` at least :data:`LOADED_FRAC` of the
            leg's weight; NaN if it never is). A foot that would lift shows in ``min_grf_y_N``.
        qp_fallbacks: QP ticks that fell back to the saturated PD law (0 for other controllers).
    """

    success: bool
    status: str
    message: str
    steps: int
    duration_s: float
    mean_speed_mps: float
    speed_error_mps: float
    rms_v_ly_error_mps: float
    rms_lm_error_m: float
    peak_tau1_Nm: float
    rms_tau1_Nm: float
    peak_tau12_Nm: float
    rms_tau12_Nm: float
    active_positive_work_per_step_J: float
    active_mean_power_W: float
    spring_work_J: float
    time_at_limit_frac: float
    peak_grf_N: float
    min_grf_y_N: float
    peak_friction_use: float
    qp_fallbacks: int

    def as_row(self) -> dict[str, Any]:
        """The metrics as one flat CSV row (unit-suffixed column names)."""
        return asdict(self)


def compute_metrics(
    columns: Mapping[str, np.ndarray],
    *,
    speed_ref_mps: float,
    lm_ref_m: float,
    actuation: Actuation = "mono-bi",
    torque_limit_Nm: float | None = None,
    success: bool = True,
    status: str = "completed",
    message: str = "",
    counters: Mapping[str, float] | None = None,
    weight_N: float | None = None,
) -> RunMetrics:
    """Metrics of a run from its time-series columns (CONVENTIONS.md names).

    Args:
        columns: At least ``t_s, step, hip_x_m, v_ly_mps, lm_m, tau1_Nm,
            tau12_Nm, T1_Nm, T2_Nm, dtheta1_radps, dtheta12_radps, grf_x_N, grf_y_N``.
        speed_ref_mps: The forward speed the run was asked for, in m/s.
        lm_ref_m: The reference leg length, in metres.
        actuation: Which actuators do the work (module docstring).
        torque_limit_Nm: Per-actuator limit, for the time-at-limit fraction.
        success, status, message: The run's end state, copied into the result.
        counters: Controller counters; ``"fallbacks"`` (or ``"qp_fallbacks"``) is reported.
        weight_N: The leg's weight ``m g`` in N, for the loaded-foot threshold of the friction
            use; default: the mean normal force of the run.
    """
    t = np.asarray(columns["t_s"], dtype=float)
    if len(t) == 0:
        raise ValueError("metrics of an empty run: no samples")
    hip_x = np.asarray(columns["hip_x_m"], dtype=float)
    v_ly = np.asarray(columns["v_ly_mps"], dtype=float)
    lm = np.asarray(columns["lm_m"], dtype=float)
    tau1 = np.asarray(columns["tau1_Nm"], dtype=float)
    tau12 = np.asarray(columns["tau12_Nm"], dtype=float)
    d1 = np.asarray(columns["dtheta1_radps"], dtype=float)
    d12 = np.asarray(columns["dtheta12_radps"], dtype=float)
    grf_x = np.asarray(columns["grf_x_N"], dtype=float)
    grf_y = np.asarray(columns["grf_y_N"], dtype=float)
    steps = int(np.max(columns["step"])) + 1 if "step" in columns else 1

    duration = float(t[-1] - t[0])
    mean_speed = (float(hip_x[-1] - hip_x[0]) / duration) if duration > 0 else math.nan

    spring_work = 0.0
    if actuation == "joint":
        T1 = np.asarray(columns["T1_Nm"], dtype=float)
        T2 = np.asarray(columns["T2_Nm"], dtype=float)
        active = [(T1, d1), (T2, d12 - d1)]
    elif actuation == "passive-spring":
        active = [(tau1, d1)]
        spring_work = _trapz(tau12 * d12, t)
    elif actuation == "mono-bi":
        active = [(tau1, d1), (tau12, d12)]
    else:
        raise ValueError(f"actuation: expected mono-bi, passive-spring or joint, got {actuation!r}")
    positive_work = sum(_trapz(np.maximum(torque * rate, 0.0), t) for torque, rate in active)

    if torque_limit_Nm is None or len(t) < 2:
        at_limit = 0.0
    else:
        tol = torque_limit_Nm * (1.0 - _AT_LIMIT_REL)
        flag = np.zeros(len(t), dtype=bool)
        for torque, _ in active:
            flag |= np.abs(torque) >= tol
        # Time-weighted: each interval counts when it starts at the limit (zero-order hold).
        at_limit = float(np.sum(np.diff(t)[flag[:-1]]) / duration) if duration > 0 else 0.0

    grf_mag = np.hypot(grf_x, grf_y)
    loaded = grf_y >= LOADED_FRAC * (weight_N if weight_N is not None else abs(float(np.mean(grf_y))))
    loaded &= grf_y > 0.0
    peak_use = float(np.max(np.abs(grf_x[loaded]) / grf_y[loaded])) if np.any(loaded) else math.nan
    counters = counters or {}
    fallbacks = int(counters.get("qp_fallbacks", counters.get("fallbacks", 0)))

    return RunMetrics(
        success=bool(success),
        status=status,
        message=message,
        steps=steps,
        duration_s=duration,
        mean_speed_mps=mean_speed,
        speed_error_mps=mean_speed - speed_ref_mps,
        rms_v_ly_error_mps=_rms(v_ly - speed_ref_mps, t),
        rms_lm_error_m=_rms(lm - lm_ref_m, t),
        peak_tau1_Nm=float(np.max(np.abs(tau1))),
        rms_tau1_Nm=_rms(tau1, t),
        peak_tau12_Nm=float(np.max(np.abs(tau12))),
        rms_tau12_Nm=_rms(tau12, t),
        active_positive_work_per_step_J=positive_work / steps,
        active_mean_power_W=positive_work / duration if duration > 0 else math.nan,
        spring_work_J=spring_work,
        time_at_limit_frac=at_limit,
        peak_grf_N=float(np.max(grf_mag)),
        min_grf_y_N=float(np.min(grf_y)),
        peak_friction_use=peak_use,
        qp_fallbacks=fallbacks,
    )


def metrics_of(trajectory: Any, scenario: Any) -> RunMetrics:
    """:func:`compute_metrics` of a simulated run in its scenario: the one call compare and batch share.

    The actuation comes from the run itself (``trajectory.meta["actuation"]``,
    recorded from the controller), the references, limit and weight from the
    scenario (:class:`afo_opt.problem_file.Scenario`).
    """
    params = scenario.leg_params()
    return compute_metrics(
        trajectory.columns,
        speed_ref_mps=scenario.stance.speed_mps,
        lm_ref_m=params.lm_ref_m,
        actuation=trajectory.meta.get("actuation", "mono-bi"),
        torque_limit_Nm=scenario.stance.torque_limit_Nm,
        success=trajectory.success,
        status=trajectory.status,
        message=trajectory.message,
        counters=trajectory.counters,
        weight_N=params.total_mass_kg * params.g_mps2,
    )
