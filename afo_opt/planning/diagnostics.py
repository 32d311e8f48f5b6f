"""Checks and figures of a :class:`~afo_opt.planning.plan.Plan`.

- :func:`replay_intervals`: each mesh interval re-simulated from the planned
  knot state under the planned torque interpolant, with an accurate integrator
  (scipy DOP853, Pinocchio ABA), compared with the next planned knot. Whole-stance
  open-loop replay is not a fair test of a plan: the leg is strongly unstable
  open-loop, so small errors grow; per-interval replay measures the
  transcription error alone.
- :func:`plot_plan`: joint angles, leg length and angle, torques, ground
  reaction (matplotlib Agg, PNG).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from ..results import publish_atomic
from .plan import Plan

__all__ = ["replay_intervals", "plot_plan"]


def replay_intervals(plan: Plan, rtol: float = 1e-11, atol: float = 1e-12) -> np.ndarray:
    """Per-interval replay error ``|x_sim(t_{k+1}) - x_{k+1}|_inf``, shape ``(N,)``.

    The torque between knots is the plan's own interpolant (:meth:`Plan.sample`).
    """
    leg = plan.leg
    errs = np.empty(plan.intervals)
    for k in range(plan.intervals):
        t0, t1 = plan.t_s[k], plan.t_s[k + 1]

        def rhs(t, x):
            tau = plan.sample(t).tau
            return np.concatenate([x[2:], leg.forward_dynamics(x[:2], x[2:], tau)])

        sol = solve_ivp(rhs, (t0, t1), plan.x[k], method="DOP853", rtol=rtol, atol=atol)
        errs[k] = np.max(np.abs(sol.y[:, -1] - plan.x[k + 1]))
    return errs


def plot_plan(plan: Plan, path: str | Path, dense_dt_s: float = 0.002) -> Path:
    """A four-panel PNG of the plan (knots marked); returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    d = plan.columns(dense_dt_s)
    m = plan.columns()
    knots = m["node"] == 0
    fig, axs = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax = axs[0, 0]
    for name, lab in (("theta1_rad", r"$\theta_1$"), ("theta12_rad", r"$\theta_{12}$"), ("alpha_rad", r"$\alpha$")):
        ax.plot(d["t_s"], d[name], label=lab)
        ax.plot(m["t_s"][knots], m[name][knots], ".", color=ax.lines[-1].get_color(), ms=3)
    ax.set_ylabel("angle [rad]")
    ax.legend(fontsize=8)
    ax = axs[0, 1]
    ax.plot(d["t_s"], d["lm_m"], label=r"$l_m$ [m]")
    ax.plot(d["t_s"], d["v_ly_mps"], label=r"$v_{ly}$ [m/s]")
    ax.plot(d["t_s"], d["v_lx_mps"], label=r"$v_{lx}$ [m/s]")
    ax.legend(fontsize=8)
    ax.set_ylabel("leg coordinates [m], [m/s]")
    ax = axs[1, 0]
    ax.plot(d["t_s"], d["tau1_Nm"], label=r"$\tau_1$")
    ax.plot(d["t_s"], d["tau12_Nm"], label=r"$\tau_{12}$" + (" (spring)" if plan.spring else ""))
    limit = (plan.options or {}).get("torque_limit_Nm")
    if limit:
        for sgn in (1, -1):
            ax.axhline(sgn * limit, color="k", ls=":", lw=0.8)
    ax.set_ylabel("torque [N m]" + (f" (dotted: +-{limit:g} limit)" if limit else ""))
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    ax = axs[1, 1]
    ax.plot(d["t_s"], d["grf_x_N"], label=r"$F_x$")
    ax.plot(d["t_s"], d["grf_y_N"], label=r"$F_y$")
    ax.set_ylabel("ground reaction [N]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    title = f"{plan.kind}: {plan.status}, J = {plan.objective:.4g} (weighted N^2 m^2 s), T = {plan.duration_s:.3f} s"
    if plan.step_length_m is not None:
        title += f", d = {plan.step_length_m:.3f} m"
    if plan.speed_mps is not None:
        title += f", {plan.speed_mps:.2f} m/s"
    if plan.spring:
        title += f", K = {plan.spring['K_fix_Nmprad']:.0f} N m/rad, th12_0 = {plan.spring['theta12_0_rad']:.3f}"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    # Atomic: a same-directory temporary file renamed over the target.
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        publish_atomic(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
