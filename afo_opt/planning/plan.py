"""The result of a trajectory design: :class:`Plan` (frozen, self-checking, file round trip).

How a tracker uses a plan (the QP controller and ``afo-opt compare``)::

    plan = Plan.load("out/plan")          # the directory (or its plan.json) `afo-opt plan --out` wrote
    s = plan.sample(t_s)                  # t_s from the stance start, clamped to [0, duration_s]
    s.q, s.v, s.a, s.tau                  # (theta1, theta2) rad, (dtheta1, dtheta2) rad/s,
                                          # (ddtheta1, ddtheta2) rad/s^2, (tau1, tau12) N m

``sample`` evaluates the transcription's own interpolant (Hermite-Simpson: the
state is the cubic whose derivative is quadratic through the dynamics at the
knots and midpoint, the torques quadratic through ``u_k, u_m, u_{k+1}``;
trapezoidal: quadratic state, linear torques), so between the knots the plan is
what the solver actually optimised. Velocities are relative joint rates
``(dtheta1, dtheta2)``, as :class:`~afo_opt.model.LegModel` uses; the CSV also
has ``dtheta12_radps``.

Files written by :meth:`Plan.write` (atomically, only for a successful plan):

- ``plan.json``: summary (solver status, iterations, solve time, objective and
  terms, max defect, active constraints, spring parameters, step length/time)
  and everything needed to rebuild the plan with ``plan_mesh.csv``;
- ``plan_mesh.csv``: CONVENTIONS.md columns at the knots and (HS) midpoints,
  plus ``node`` (0 knot, 1 midpoint), ``dtheta2_radps``, ``ddtheta1_radps2``,
  ``ddtheta2_radps2`` (the exact numbers :meth:`load` reads back);
- ``plan_dense.csv``: the same columns sampled every ``dense_dt_s``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ..model import LegModel
from ..params import LegParameters
from ..results import TIME_SERIES_COLUMNS, read_csv_columns, time_series_columns, write_csv_atomic, write_json_atomic
from .transcription import get_transcription

__all__ = ["Plan", "PlanSample", "PLAN_JSON", "PLAN_MESH_CSV", "PLAN_DENSE_CSV"]

PLAN_JSON = "plan.json"
PLAN_MESH_CSV = "plan_mesh.csv"
PLAN_DENSE_CSV = "plan_dense.csv"
FORMAT = "afo-opt-plan/1"


@dataclass(frozen=True)
class PlanSample:
    """The plan at one instant: ``q``, ``v`` (relative rates), acceleration ``a``, torques ``(tau1, tau12)``."""

    t_s: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray


@dataclass(frozen=True, eq=False)
class Plan:
    """A planned stance (or periodic step), with how the solver got there.

    Attributes:
        success: The solver converged and the dynamics defects are small; the
            values are meaningful only then (a failed plan keeps the last iterate).
        status: The solver's own return status (e.g. ``Solve_Succeeded``).
        kind: ``"stance"`` or ``"periodic-step"``.
        transcription: ``"hermite-simpson"`` or ``"trapezoidal"``.
        solver: ``"ipopt"`` or ``"fatrop"``.
        iterations: Solver iterations.
        solve_time_s: Wall time of the solve (problem already built).
        build_time_s: Wall time to build the problem (0 when reused from cache).
        objective: Objective value (unscaled).
        objective_terms: Weighted contributions that sum to ``objective``.
        metrics: Unweighted integrals (``int_tau1_sq_N2m2s``, positive work, peaks).
        max_defect: Largest dynamics defect of the transcription, as the solver saw it.
        active_constraints: Constraint name -> number of collocation points at a bound.
        spring: ``None`` (active ``tau12``) or ``{"K_fix_Nmprad", "theta12_0_rad", "optimized"}``.
        params: The leg's parameters.
        t_s: Knot times, shape ``(N+1,)``, from 0 to ``duration_s``.
        x: Knot states ``(theta1, theta2, dtheta1, dtheta2)``, ``(N+1, 4)``.
        u: Knot actuator torques ``(tau1, tau12)`` (the spring's torque when passive), ``(N+1, 2)``.
        a: Knot accelerations ``(ddtheta1, ddtheta2)`` from the dynamics, ``(N+1, 2)``.
        x_mid, u_mid, a_mid: The same at interval midpoints (HS), ``(N, .)``; empty for trapezoidal.
        speed_mps: Mean forward speed asked for (periodic step) or ``None``.
        step_length_m: Foot-to-foot distance of the periodic step, or ``None``.
        options: The options the problem was solved with (JSON-able).
    """

    success: bool
    status: str
    kind: str
    transcription: str
    solver: str
    iterations: int
    solve_time_s: float
    build_time_s: float
    objective: float
    objective_terms: dict[str, float]
    metrics: dict[str, float]
    max_defect: float
    active_constraints: dict[str, int]
    spring: dict[str, Any] | None
    params: LegParameters
    t_s: np.ndarray
    x: np.ndarray
    u: np.ndarray
    a: np.ndarray
    x_mid: np.ndarray
    u_mid: np.ndarray
    a_mid: np.ndarray
    speed_mps: float | None = None
    step_length_m: float | None = None
    options: dict[str, Any] = field(default_factory=dict)

    # ---- derived -------------------------------------------------------------------------------
    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1])

    @property
    def intervals(self) -> int:
        return int(self.t_s.shape[0] - 1)

    @cached_property
    def _scheme(self):
        return get_transcription(self.transcription)

    @cached_property
    def leg(self) -> LegModel:
        return LegModel.from_params(self.params)

    def _f(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        return np.concatenate([x[..., 2:], a], axis=-1)

    # ---- self-checks ---------------------------------------------------------------------------
    def defects(self) -> np.ndarray:
        """Transcription defects recomputed with Pinocchio (numpy, independent of CasADi).

        Shape ``(N, 4)`` (trapezoidal) or ``(N, 8)`` (HS: midpoint then end defect).
        The torques are the stored ones, so passive plans are checked too.
        """
        leg = self.leg
        f = np.array([np.concatenate([x[2:], leg.forward_dynamics(x[:2], x[2:], u)]) for x, u in zip(self.x, self.u)])
        out = []
        for k in range(self.intervals):
            h = self.t_s[k + 1] - self.t_s[k]
            if self._scheme.has_midpoints:
                xm, um = self.x_mid[k], self.u_mid[k]
                fm = np.concatenate([xm[2:], leg.forward_dynamics(xm[:2], xm[2:], um)])
                d = self._scheme.defects(h, self.x[k], self.x[k + 1], f[k], f[k + 1], xm, fm)
            else:
                d = self._scheme.defects(h, self.x[k], self.x[k + 1], f[k], f[k + 1])
            out.append(np.concatenate(d))
        return np.array(out)

    # ---- sampling ------------------------------------------------------------------------------
    def sample(self, t_s: float) -> PlanSample:
        """Planned ``q, v, a, tau`` at ``t_s`` seconds after the stance start (clamped to the plan)."""
        t = min(max(float(t_s), 0.0), self.duration_s)
        k = int(np.searchsorted(self.t_s, t, side="right") - 1)
        k = min(max(k, 0), self.intervals - 1)
        h = self.t_s[k + 1] - self.t_s[k]
        fk, fk1 = self._f(self.x[k], self.a[k]), self._f(self.x[k + 1], self.a[k + 1])
        if self._scheme.has_midpoints:
            fm = self._f(self.x_mid[k], self.a_mid[k])
            x, xd, u = self._scheme.interpolate(t - self.t_s[k], h, self.x[k], fk, fk1, self.u[k], self.u[k + 1], fm, self.u_mid[k])
        else:
            x, xd, u = self._scheme.interpolate(t - self.t_s[k], h, self.x[k], fk, fk1, self.u[k], self.u[k + 1])
        return PlanSample(t, x[:2].copy(), x[2:].copy(), xd[2:].copy(), np.asarray(u, dtype=float).copy())

    def sample_many(self, t_s: np.ndarray) -> dict[str, np.ndarray]:
        """``sample`` at many times: arrays ``t_s, q, v, a, tau`` of shape ``(n, .)``."""
        ss = [self.sample(t) for t in np.asarray(t_s, dtype=float)]
        return {
            "t_s": np.array([s.t_s for s in ss]),
            "q": np.array([s.q for s in ss]),
            "v": np.array([s.v for s in ss]),
            "a": np.array([s.a for s in ss]),
            "tau": np.array([s.tau for s in ss]),
        }

    def columns(self, dense_dt_s: float | None = None) -> dict[str, np.ndarray]:
        """CONVENTIONS.md columns (via :func:`afo_opt.results.time_series_columns`).

        ``dense_dt_s=None``: the mesh (knots and midpoints in time order) with the
        extra columns ``node``, ``dtheta2_radps``, ``ddtheta1_radps2``, ``ddtheta2_radps2``.
        Otherwise the interpolant every ``dense_dt_s`` (and at the end).
        """
        if dense_dt_s is None:
            t = list(self.t_s)
            x, u, a, node = list(self.x), list(self.u), list(self.a), [0] * len(t)
            if self._scheme.has_midpoints:
                t += list(0.5 * (self.t_s[:-1] + self.t_s[1:]))
                x += list(self.x_mid)
                u += list(self.u_mid)
                a += list(self.a_mid)
                node += [1] * self.intervals
            order = np.argsort(np.array(t), kind="stable")
            t, x, u, a, node = (np.asarray(z)[order] for z in (t, x, u, a, node))
        else:
            n = max(int(math.floor(self.duration_s / dense_dt_s + 1e-9)), 1)
            ts = np.arange(n + 1) * dense_dt_s
            # The end itself, unless the grid already lands on it up to round-off (no near-duplicate row).
            ts = ts[ts < self.duration_s - 1e-6 * dense_dt_s]
            ts = np.append(ts, self.duration_s)
            s = self.sample_many(ts)
            t, x, u, a = s["t_s"], np.hstack([s["q"], s["v"]]), s["tau"], s["a"]
            node = np.full(t.shape, 2)
        cols = time_series_columns(self.leg, t, x[:, :2], x[:, 2:], u)
        cols["node"] = node.astype(int)
        cols["dtheta2_radps"] = x[:, 3]
        cols["ddtheta1_radps2"] = a[:, 0]
        cols["ddtheta2_radps2"] = a[:, 1]
        return cols

    # ---- files ---------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The JSON summary (without the trajectory)."""
        return {
            "format": FORMAT,
            "success": bool(self.success),
            "status": self.status,
            "kind": self.kind,
            "transcription": self.transcription,
            "solver": self.solver,
            "intervals": self.intervals,
            "iterations": int(self.iterations),
            "solve_time_s": self.solve_time_s,
            "build_time_s": self.build_time_s,
            "objective": self.objective,
            "objective_terms": dict(self.objective_terms),
            "metrics": dict(self.metrics),
            "max_defect": self.max_defect,
            "active_constraints": dict(self.active_constraints),
            "spring": self.spring,
            "duration_s": self.duration_s,
            "speed_mps": self.speed_mps,
            "step_length_m": self.step_length_m,
            "params": asdict(self.params),
            "options": self.options,
            "files": {"mesh": PLAN_MESH_CSV, "dense": PLAN_DENSE_CSV},
            "t_knots_s": self.t_s,
        }

    def write(self, out_dir: str | Path, dense_dt_s: float = 0.001) -> dict[str, Path]:
        """Write ``plan_mesh.csv``, ``plan_dense.csv`` and then ``plan.json`` atomically.

        Raises:
            ValueError: for a failed plan (a failed solve never produces plan files).
        """
        if not self.success:
            raise ValueError(f"plan: refusing to write a failed plan (solver status {self.status})")
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {
            "mesh": write_csv_atomic(out / PLAN_MESH_CSV, self.columns(), TIME_SERIES_COLUMNS),
            "dense": write_csv_atomic(out / PLAN_DENSE_CSV, self.columns(dense_dt_s), TIME_SERIES_COLUMNS),
        }
        # The JSON goes last: its presence means the CSVs next to it are complete.
        paths["json"] = write_json_atomic(out / PLAN_JSON, self.summary())
        return paths

    @classmethod
    def load(cls, path: str | Path) -> "Plan":
        """Read a plan written by :meth:`write` (its directory or its ``plan.json``).

        Raises:
            ValueError: a missing or malformed plan (one line naming the file).
        """
        path = Path(path)
        js = path / PLAN_JSON if path.is_dir() else path
        try:
            meta = json.loads(js.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ValueError(f"{js}: no such plan file") from None
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"{js}: not a plan file: {exc}") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            raise ValueError(f"{js}: not a plan file (format {meta.get('format') if isinstance(meta, dict) else None!r})")
        try:
            mesh_path = js.parent / meta["files"]["mesh"]
            try:
                cols = read_csv_columns(mesh_path)
            except FileNotFoundError:
                raise ValueError(f"{mesh_path}: missing (plan incomplete)") from None
            node = cols["node"].astype(int)
            X = np.stack([cols["theta1_rad"], cols["theta2_rad"], cols["dtheta1_radps"], cols["dtheta2_radps"]], axis=1)
            U = np.stack([cols["tau1_Nm"], cols["tau12_Nm"]], axis=1)
            A = np.stack([cols["ddtheta1_radps2"], cols["ddtheta2_radps2"]], axis=1)
            k, m = node == 0, node == 1
            t_knots = np.asarray(meta["t_knots_s"], dtype=float)
            if int(k.sum()) != t_knots.shape[0]:
                raise ValueError(f"{mesh_path}: {int(k.sum())} knots but the summary lists {t_knots.shape[0]}")
            none = lambda v: None if v is None else float(v)  # noqa: E731
            return cls(
                success=bool(meta["success"]),
                status=str(meta["status"]),
                kind=str(meta["kind"]),
                transcription=str(meta["transcription"]),
                solver=str(meta["solver"]),
                iterations=int(meta["iterations"]),
                solve_time_s=float(meta["solve_time_s"]),
                build_time_s=float(meta["build_time_s"]),
                objective=float(meta["objective"]),
                objective_terms={k2: float(v) for k2, v in meta["objective_terms"].items()},
                metrics={k2: (float("nan") if v is None else float(v)) for k2, v in meta["metrics"].items()},
                max_defect=float(meta["max_defect"]),
                active_constraints=dict(meta["active_constraints"]),
                spring=meta["spring"],
                params=LegParameters(**meta["params"]),
                t_s=t_knots,
                x=X[k],
                u=U[k],
                a=A[k],
                x_mid=X[m].reshape(-1, 4),
                u_mid=U[m].reshape(-1, 2),
                a_mid=A[m].reshape(-1, 2),
                speed_mps=none(meta.get("speed_mps")),
                step_length_m=none(meta.get("step_length_m")),
                options=dict(meta.get("options", {})),
            )
        except (KeyError, TypeError, IndexError) as exc:
            raise ValueError(f"{js}: not a complete plan (missing or malformed {exc})") from None
