"""Collocation problems on the Pinocchio dynamics: stance, periodic step, passive spring, co-design.

All problems share one NLP (built by :class:`_Builder`, cached per structure):
states ``x = (theta1, theta2, dtheta1, dtheta2)`` and actuator torques at the
knots (and midpoints for Hermite-Simpson), a duration ``T`` (fixed by equal
bounds or free within bounds), and with a passive biarticular element
(eq 13-14) the spring's ``K_fix`` and ``theta12_0`` (fixed, or optimised:
co-design). Dynamics come from :mod:`afo_opt.dynamics_casadi` (Pinocchio's own
model, RNEA + mass matrix). Constraints at every collocation point: torque
limits, knee range, leg length range (``|hip|`` from the model), ankle ground
reaction unilateral and inside a friction cone (from the dynamics), hip above
a floor.

Periodic step (Section V, CONVENTIONS.md E4): the hip's position and velocity
are continuous through the leg change, and the new foot is the step length
``d`` ahead of the old one, so the start state relative to the new foot is
fixed by the end state: ``hip(x_0) = hip(x_N) - (d, 0)`` and
``dhip(x_0) = dhip(x_N)``, with ``d = V T`` for the mean speed ``V``; and the hip
passes over the foot (behind it at touch-down, ahead at kick-out). This is
eq 21-24 (with E4) composed with eq 25-28, written in Cartesian form; the tests
check it through :func:`afo_opt.step_to_step.leg_change`.

Objective: ``integral(w1 tau1^2 + w12 tau12^2) dt`` over the *active*
actuators (a passive ``tau12`` costs nothing), optionally plus ``w_work``
times their positive mechanical work (``tau1 dtheta1``, ``tau12 dtheta12``;
smoothed max) and ``w_rate`` times the integral of the squared torque rate.

Library functions never print; ``options.verbose`` shows the solver's output and
``progress`` (a callable taking a string) reports stages.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
import platform
import threading
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Callable

import casadi as ca
import numpy as np

from ..dynamics_casadi import CasadiLegDynamics
from ..model import LegModel
from ..params import LegParameters
from .guess import Guess, guess_from_plan, kinematic_guess, pd_simulation_guess
from .plan import Plan
from .transcription import get_transcription

__all__ = [
    "LegState",
    "SpringSpec",
    "PlanOptions",
    "PlanningError",
    "plan_stance",
    "plan_periodic_step",
    "stance_1_0",
    "clear_cache",
]


class PlanningError(ValueError):
    """A planning problem that cannot be posed (bad bounds, unknown option): one line."""


@dataclass(frozen=True)
class LegState:
    """A leg state in the problem-file convention: absolute thigh rate ``dtheta12``.

    Attributes:
        theta1_rad: Shank angle from ``+x``.
        theta2_rad: Knee angle relative to the shank.
        dtheta1_radps: Shank rate.
        dtheta12_radps: Absolute thigh rate ``dtheta1 + dtheta2``.
    """

    theta1_rad: float
    theta2_rad: float
    dtheta1_radps: float = 0.0
    dtheta12_radps: float = 0.0

    @property
    def x(self) -> np.ndarray:
        """``(theta1, theta2, dtheta1, dtheta2)`` with relative knee rate."""
        return np.array([self.theta1_rad, self.theta2_rad, self.dtheta1_radps, self.dtheta12_radps - self.dtheta1_radps])

    @property
    def alpha_rad(self) -> float:
        return self.theta1_rad + 0.5 * self.theta2_rad


@dataclass(frozen=True)
class SpringSpec:
    """Passive biarticular element ``tau12 = K_fix (theta12_0 - theta12)`` (eq 13-14).

    With ``optimize=True`` both parameters are decision variables within their
    bounds (co-design) and the given values are only the initial guess.
    """

    K_fix_Nmprad: float = 550.0
    theta12_0_rad: float = 1.7  # the passive controller's default (afo_opt.controllers.passive)
    optimize: bool = False
    K_bounds_Nmprad: tuple[float, float] = (0.0, 3000.0)
    theta12_0_bounds_rad: tuple[float, float] = (0.0, 4.0)


@dataclass(frozen=True)
class PlanOptions:
    """Transcription, solver and constraint options shared by all problems (SI units).

    ``friction_mu=None`` drops the friction cone; ``unilateral=False`` drops
    ``grf_y >= 0``; ``leg_length_bounds_frac`` bounds the leg length ``|hip|`` as
    fractions of the leg's reach ``l1 + l2`` (so it scales with the patient; the
    default (0.75, 0.975) is 0.60-0.78 m for the paper's leg: the knee stays bent, as with the
    paper's ``lm_ref``, so plans stay clear of the leg coordinates' straight-knee singularity);
    ``leg_length_bounds_frac=None`` and ``hip_min_y_m=None`` drop
    those path constraints. ``codegen=True`` compiles the solver's functions to C
    (gcc, 1-2 minutes, once) and caches the compiled solver on disk, keyed by a
    hash of the problem and of the planner's source (see :func:`cache_dir`). ``verbose`` lets the solver print (off by default).
    """

    intervals: int = 50
    transcription: str = "hermite-simpson"
    solver: str = "ipopt"
    torque_limit_Nm: float = 300.0
    w1: float = 1.0
    w12: float = 1.0
    w_work: float = 0.0
    w_rate: float = 0.0
    knee_bounds_rad: tuple[float, float] = (0.1, 2.8)
    leg_length_bounds_frac: tuple[float, float] | None = (0.75, 0.985)
    friction_mu: float | None = 1.0
    unilateral: bool = True
    hip_min_y_m: float | None = 0.2
    tol: float = 1e-8
    max_iter: int = 500
    verbose: bool = False
    codegen: bool = False

    def validated(self) -> "PlanOptions":
        get_transcription(self.transcription)
        if self.solver not in ("ipopt", "fatrop"):
            raise PlanningError(f"solver: unknown {self.solver!r}, expected ipopt or fatrop")
        if not 2 <= int(self.intervals) <= 2000:
            raise PlanningError(f"intervals: must lie in [2, 2000], got {self.intervals!r}")
        if not self.torque_limit_Nm > 0:
            raise PlanningError(f"torque_limit_Nm: must be > 0, got {self.torque_limit_Nm!r}")
        for name in ("knee_bounds_rad", "leg_length_bounds_frac"):
            if getattr(self, name) is None:
                continue
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise PlanningError(f"{name}: lower bound {lo!r} must be below upper bound {hi!r}")
        if self.friction_mu is not None and not self.friction_mu > 0:
            raise PlanningError(f"friction_mu: must be > 0, got {self.friction_mu!r}")
        for name in ("w1", "w12", "w_work", "w_rate"):
            if getattr(self, name) < 0:
                raise PlanningError(f"{name}: weights must be >= 0, got {getattr(self, name)!r}")
        return replace(self, intervals=int(self.intervals), transcription=get_transcription(self.transcription).name)


U_SCALE = 100.0  # torques enter the NLP in units of 100 N m (variables of order one)
_CACHE: dict = {}


def clear_cache() -> None:
    """Forget the built problems (they are reused when only data such as bounds change)."""
    _CACHE.clear()


def _smooth_pos(p, eps: float = 1.0):
    return 0.5 * (p + ca.sqrt(p * p + eps * eps))


#: gcc flags of code generation: -O3 -march=native measured 4.9 ms against 5.8 (-O1) and 7.8 (SX
#: virtual machine) on stance-1.0 with fatrop, for 142 s against 45 s of compilation (once, cached).
JIT_FLAGS = ["-O3", "-march=native"]


def cache_dir() -> Path:
    """Where compiled solvers are kept: ``$AFO_OPT_CACHE`` or ``~/.cache/afo-opt/solvers``."""
    env = os.environ.get("AFO_OPT_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "afo-opt" / "solvers"


def _source_hash() -> str:
    here = Path(__file__).resolve().parent
    h = hashlib.sha256(ca.__version__.encode())
    for f in (here / "problems.py", here / "transcription.py", here.parent / "dynamics_casadi.py"):
        h.update(f.read_bytes())
    return h.hexdigest()


def _sweep_scratch(directory: Path, age_s: float = 600.0) -> None:
    """Remove the JIT's scratch files (sources, extracted libraries) left by earlier processes.

    Loading a serialised solver extracts its library to a temporary file that CasADi does not
    remove at exit; once loaded, a library may be unlinked safely (the mapping stays), so files
    older than ``age_s`` are stale.
    """
    now = time.time()
    for pattern in ("tmp_casadi_compiler_shell*", "jit_*.c"):
        for f in directory.glob(pattern):
            try:
                if now - f.stat().st_mtime > age_s:
                    f.unlink()
            except OSError:
                pass


def _make_solver(name: str, nlp: dict, sopts: dict, opts: "PlanOptions", key: tuple) -> ca.Function:
    """``nlpsol``; with ``opts.codegen`` JIT-compiled once and then loaded from the disk cache."""
    if not opts.codegen:
        return ca.nlpsol("plan", name, nlp, sopts)
    # -march=native binaries belong to this machine: the key names it.
    where = f"{platform.machine()}-{platform.node()}-{JIT_FLAGS}"
    digest = hashlib.sha256((_source_hash() + where + repr(key) + repr(sorted(sopts.items()))).encode()).hexdigest()[:24]
    path = cache_dir() / f"plan-{name}-{digest}.casadi"
    _sweep_scratch(path.parent)
    if path.is_file():
        try:
            return ca.Function.load(str(path))
        except Exception:  # a damaged cache entry is rebuilt, never trusted
            pass
    path.parent.mkdir(parents=True, exist_ok=True)
    # Temporary sources and libraries go to the cache directory, never to the user's working directory.
    jit_opts = {"flags": JIT_FLAGS, "verbose": False, "directory": str(path.parent) + os.sep}
    jit_name = f"jit_{digest}"
    jit = {"jit": True, "compiler": "shell", "jit_options": jit_opts, "jit_serialize": "embed", "jit_name": jit_name}
    # CasADi also writes the generated source to the working directory: build from the cache directory
    # (process-wide, but only for the one-off compilation).
    cwd = os.getcwd()
    try:
        os.chdir(path.parent)
        solver = ca.nlpsol("plan", name, nlp, {**sopts, **jit})
    finally:
        os.chdir(cwd)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    solver.save(str(tmp))
    os.replace(tmp, path)
    return solver


class _Builder:
    """One transcribed NLP; the structure is fixed, data (bounds, speed, weights) come per solve."""

    def __init__(
        self, params: LegParameters, opts: PlanOptions, periodic: bool, passive: bool, end_angle: bool,
        fixed: tuple[bool, bool, bool, bool] = (False, False, False, False),
    ) -> None:
        t0 = time.perf_counter()
        self.params, self.opts, self.periodic, self.passive = params, opts, periodic, passive
        self.scheme = get_transcription(opts.transcription)
        leg = LegModel.from_params(params)
        dyn = CasadiLegDynamics.from_model(leg)
        N = opts.intervals
        nu = 1 if passive else 2
        self.N, self.nu = N, nu
        mid = self.scheme.has_midpoints

        staged = opts.solver == "fatrop"
        self.staged = staged
        # Decision vector, stage by stage. Compact (IPOPT): [x_k, u_k, (x_m, u_m)]_k, x_N, u_N, T,
        # (K, theta12_0). Staged (fatrop, which needs every stage k coupled to k+1 only through an
        # explicit gap x_{k+1} = F(stage k)): z_k = [x_k, u_k, T, (K, theta12_0), (x_0 copy)] and
        # w_k = [(x_m, u_m), x_e, u_e] with the gap z_{k+1} = [x_e, u_e, T, ...]; the globals ride
        # along as constant states. Both are the same transcription with the same optimum.
        # Parameters: speed, w1, w12, w_work, w_rate, then (staged only) fixed x_0, x_N, T, spring.
        p = ca.SX.sym("p", 16)
        V, w1, w12, w_work, w_rate = (p[i] for i in range(5))
        p_x0, p_xN, p_T, p_spring = p[5:9], p[9:13], p[13], p[14:16]
        # fatrop copes badly with variables fixed by equal bounds: there, fixed values equality
        # constraints of their stage, or parameters (T, spring) (the structure key records which are fixed).
        self.fixed = fixed if staged else (False, False, False, False)
        fix_x0, fix_xN, fix_T, fix_spring = self.fixed
        blocks: list[ca.SX] = []
        self.idx: dict[str, list[slice]] = {"x": [], "u": [], "xm": [], "um": [], "T": [], "spring": []}
        off = 0

        def add(name: str, n: int) -> ca.SX:
            nonlocal off
            s = ca.SX.sym(f"{name}{len(self.idx.setdefault(name, []))}", n)
            self.idx[name].append(slice(off, off + n))
            blocks.append(s)
            off += n
            return s

        X, U, XM, UM, XE, UE, Tk, Sk, X0c = [], [], [], [], [], [], [], [], []
        for k in range(N + 1):
            X.append(add("x", 4))
            U.append(add("u", nu))
            if staged:
                Tk.append(p_T if fix_T else add("T", 1))
                Sk.append((p_spring if fix_spring else add("spring", 2)) if passive else None)
                X0c.append(add("x0c", 4) if periodic else None)
            if k < N:
                if mid:
                    XM.append(add("xm", 4))
                    UM.append(add("um", nu))
                if staged:
                    XE.append(add("xe", 4))
                    UE.append(add("ue", nu))
        if not staged:
            T = add("T", 1)
            spring = add("spring", 2) if passive else None
            Tk, Sk = [T] * (N + 1), [spring] * (N + 1)
            XE, UE = X[1:], U[1:]
        T, spring = Tk[0], Sk[0]
        w = ca.vertcat(*blocks)
        self.nw = off

        def torques(x, u, sp):
            if passive:
                tau12 = sp[0] * (sp[1] - (x[0] + x[1]))
                return ca.vertcat(U_SCALE * u[0], tau12)
            return U_SCALE * u

        def point(x, u, sp):
            tau = torques(x, u, sp)
            a = dyn.forward_dynamics_act(x[:2], x[2:], tau)
            return tau, a, ca.vertcat(x[2:], a)

        g, lbg, ubg, self.glabels = [], [], [], []

        def cons(expr, lb, ub, label):
            n = expr.shape[0]
            g.append(expr)
            lbg.extend([lb] * n if np.isscalar(lb) else list(lb))
            ubg.extend([ub] * n if np.isscalar(ub) else list(ub))
            self.glabels.extend([label] * n)

        lim = opts.torque_limit_Nm

        def path(x, tau, a):
            hip = dyn.hip_position(x[:2])
            if opts.leg_length_bounds_frac is not None:
                reach = params.l1_m + params.l2_m
                lo_f, hi_f = opts.leg_length_bounds_frac
                cons(ca.sqrt(ca.sumsqr(hip)), lo_f * reach, hi_f * reach, "leg_length")
            if opts.hip_min_y_m is not None:
                cons(hip[1], opts.hip_min_y_m, ca.inf, "hip_floor")
            grf = dyn.ground_reaction(x[:2], x[2:], a)
            if opts.unilateral:
                cons(grf[1] / 100.0, 0.0, ca.inf, "grf_unilateral")
            if opts.friction_mu is not None:
                mu = opts.friction_mu
                cons(ca.vertcat(mu * grf[1] - grf[0], mu * grf[1] + grf[0]) / 100.0, 0.0, ca.inf, "friction_cone")
            if passive:
                cons(tau[1] / U_SCALE, -lim / U_SCALE, lim / U_SCALE, "torque_limit_tau12")

        def act(dtau):
            # Only motors are charged for torque rate: a passive tau12 is the spring (free).
            return dtau[0] if passive else dtau

        def running(x, tau):
            L = (w12 * tau[1] ** 2 if not passive else 0) + w1 * tau[0] ** 2
            P1 = tau[0] * x[2]
            P12 = tau[1] * (x[2] + x[3])
            work = _smooth_pos(P1) + (0 if passive else _smooth_pos(P12))
            return ca.vertcat(tau[0] ** 2, tau[1] ** 2 if not passive else 0, work, L + w_work * work)

        def glob(k):
            both = ((Tk[k], not fix_T), (Sk[k], not fix_spring), (X0c[k] if staged else None, True))
            return [z for z, var in both if z is not None and var]

        pts = [point(X[k], U[k], Sk[k]) for k in range(N + 1)]
        mids = [point(XM[k], UM[k], Sk[k]) for k in range(N)] if mid else []
        ends = [point(XE[k], UE[k], Sk[k]) for k in range(N)] if staged else pts[1:]
        run_int = ca.SX.zeros(4)
        rate_int = ca.SX.zeros(1)
        for k in range(N):
            if staged:
                cons(ca.vertcat(X[k + 1], U[k + 1], *glob(k + 1)) - ca.vertcat(XE[k], UE[k], *glob(k)), 0.0, 0.0, "gap")
                if k == 0 and periodic:
                    cons(X0c[0] - X[0], 0.0, 0.0, "gap")
                if k == 0 and fix_x0:
                    cons(X[0] - p_x0, 0.0, 0.0, "boundary")
            h = Tk[k] / N
            tau_k, a_k, f_k = pts[k]
            tau_k1, a_k1, f_k1 = ends[k]
            if mid:
                tau_m, a_m, f_m = mids[k]
                d = self.scheme.defects(h, X[k], XE[k], f_k, f_k1, XM[k], f_m)
                cons(d[0], 0.0, 0.0, "defect")
            else:
                d = self.scheme.defects(h, X[k], XE[k], f_k, f_k1)
            cons(d[-1], 0.0, 0.0, "defect")
            path(X[k], tau_k, a_k)
            if mid:
                path(XM[k], tau_m, a_m)
                run_int += self.scheme.quadrature(h, running(X[k], tau_k), running(XE[k], tau_k1), running(XM[k], tau_m))
                rate_int += (ca.sumsqr(act(tau_m - tau_k)) + ca.sumsqr(act(tau_k1 - tau_m))) / (h / 2)
            else:
                run_int += self.scheme.quadrature(h, running(X[k], tau_k), running(XE[k], tau_k1))
                rate_int += ca.sumsqr(act(tau_k1 - tau_k)) / h
        path(X[N], pts[N][0], pts[N][1])
        if fix_xN:
            cons(X[N] - p_xN, 0.0, 0.0, "boundary")
        self.end_angle_row = None
        if end_angle:
            # Leg angle at the end: the kick-out condition of a stance (value per solve).
            self.end_angle_row = len(lbg)
            cons(X[N][0] + 0.5 * X[N][1], 0.0, 0.0, "end_leg_angle")
        if periodic:
            x0 = X0c[N] if staged else X[0]
            hip0, hipN = dyn.hip_position(x0[:2]), dyn.hip_position(X[N][:2])
            cons(hip0 - hipN + ca.vertcat(V * Tk[N], 0.0), 0.0, 0.0, "periodic_hip_position")
            cons(dyn.hip_velocity(x0[:2], x0[2:]) - dyn.hip_velocity(X[N][:2], X[N][2:]), 0.0, 0.0, "periodic_hip_velocity")
            # A walking step vaults over the foot: hip behind it at touch-down, ahead at kick-out.
            cons(ca.vertcat(-hip0[0], hipN[0]), 0.0, ca.inf, "hip_passes_over_foot")
        J = run_int[3] + w_rate * rate_int
        gg = ca.vertcat(*g)
        self.glabel_array = np.array(self.glabels)
        self.bound_groups = {
            "knee": np.array([s.start + 1 for grp in ("x", "xm") for s in self.idx.get(grp, [])], dtype=int),
            "torque_limit_tau1": np.array([s.start for grp in ("u", "um") for s in self.idx.get(grp, [])], dtype=int),
        }
        if not passive:
            self.bound_groups["torque_limit_tau12"] = self.bound_groups["torque_limit_tau1"] + 1
        self.lbg, self.ubg = np.array(lbg, dtype=float), np.array(ubg, dtype=float)
        self.obj_scale = 1.0 / (U_SCALE**2)
        nlp = {"x": w, "p": p, "f": J * self.obj_scale, "g": gg}
        if opts.solver == "ipopt":
            sopts = {
                "ipopt.tol": opts.tol,
                "ipopt.max_iter": opts.max_iter,
                "ipopt.print_level": 5 if opts.verbose else 0,
                "ipopt.sb": "yes",
                "ipopt.bound_relax_factor": 0.0,
                "ipopt.mu_strategy": "adaptive",
                "print_time": bool(opts.verbose),
            }
            self.solver = _make_solver("ipopt", nlp, sopts, opts, (params, opts, periodic, passive, end_angle, self.fixed))
        else:
            sopts = {
                "structure_detection": "auto",
                "equality": [bool(lo == hi) for lo, hi in zip(lbg, ubg)],
                "expand": True,
                "fatrop.tol": opts.tol,
                "fatrop.max_iter": opts.max_iter,
                "fatrop.print_level": 5 if opts.verbose else 0,
                "print_time": bool(opts.verbose),
            }
            self.solver = _make_solver("fatrop", nlp, sopts, opts, (params, opts, periodic, passive, end_angle, self.fixed))
        # Everything the plan needs back, evaluated at the solution.
        outs = [ca.horzcat(*[pt[0] for pt in pts]), ca.horzcat(*[pt[1] for pt in pts])]
        outs += [ca.horzcat(*[m[0] for m in mids]), ca.horzcat(*[m[1] for m in mids])] if mid else [ca.SX(2, 0), ca.SX(2, 0)]
        outs += [run_int, rate_int, J]
        self.post = ca.Function("post", [w, p], outs)
        self.build_time_s = time.perf_counter() - t0

    # ---- per-solve data ----------------------------------------------------------------------
    def bounds(self, x0_fixed, xN_fixed, T_bounds, spring: SpringSpec | None, end_alpha):
        o = self.opts
        lbx, ubx = np.full(self.nw, -np.inf), np.full(self.nw, np.inf)
        ul = o.torque_limit_Nm / U_SCALE
        for name in ("x", "xm"):
            for s in self.idx.get(name, []):
                lbx[s.start + 1], ubx[s.start + 1] = o.knee_bounds_rad
        for name in ("u", "um"):
            for s in self.idx.get(name, []):
                lbx[s], ubx[s] = -ul, ul
        fix_x0, fix_xN, fix_T, fix_spring = self.fixed
        for s, xf, by_cons in ((self.idx["x"][0], x0_fixed, fix_x0), (self.idx["x"][-1], xN_fixed, fix_xN)):
            if xf is not None and not by_cons:
                lbx[s], ubx[s] = xf, xf
            elif by_cons:
                lbx[s.start + 1], ubx[s.start + 1] = -np.inf, np.inf
                lbx[s.start + 2 : s.stop], ubx[s.start + 2 : s.stop] = -np.inf, np.inf
        for sT in self.idx["T"]:
            if not fix_T:
                lbx[sT], ubx[sT] = T_bounds
        for ss in self.idx["spring"] if self.passive else []:
            if fix_spring:
                continue
            if spring.optimize:
                lbx[ss] = [spring.K_bounds_Nmprad[0], spring.theta12_0_bounds_rad[0]]
                ubx[ss] = [spring.K_bounds_Nmprad[1], spring.theta12_0_bounds_rad[1]]
            else:
                lbx[ss] = ubx[ss] = [spring.K_fix_Nmprad, spring.theta12_0_rad]
        lbg, ubg = self.lbg.copy(), self.ubg.copy()
        if self.end_angle_row is not None:
            lbg[self.end_angle_row] = ubg[self.end_angle_row] = end_alpha
        return lbx, ubx, lbg, ubg

    def initial(self, guess: Guess, T0: float, spring: SpringSpec | None) -> np.ndarray:
        N = self.N
        w0 = np.zeros(self.nw)
        tk = np.linspace(0.0, T0, N + 1)
        xk, uk = guess.at(tk * guess.duration_s / T0)
        scale_v = guess.duration_s / T0
        xk[:, 2:] *= scale_v
        for k, s in enumerate(self.idx["x"]):
            w0[s] = xk[k]
        for k, s in enumerate(self.idx["u"]):
            w0[s] = uk[k, : self.nu] / U_SCALE
        if self.scheme.has_midpoints:
            tm = 0.5 * (tk[:-1] + tk[1:])
            xm, um = guess.at(tm * guess.duration_s / T0)
            xm[:, 2:] *= scale_v
            for k, s in enumerate(self.idx["xm"]):
                w0[s] = xm[k]
            for k, s in enumerate(self.idx["um"]):
                w0[s] = um[k, : self.nu] / U_SCALE
        for sT in self.idx["T"]:
            w0[sT] = T0
        for ss in self.idx["spring"] if self.passive else []:
            w0[ss] = [spring.K_fix_Nmprad, spring.theta12_0_rad]
        for k, s in enumerate(self.idx.get("xe", [])):
            w0[s] = xk[k + 1]
        for k, s in enumerate(self.idx.get("ue", [])):
            w0[s] = uk[k + 1, : self.nu] / U_SCALE
        for s in self.idx.get("x0c", []):
            w0[s] = xk[0]
        return w0


_SOLVE_LOCK = threading.Lock()


def _builder(
    params: LegParameters, opts: PlanOptions, periodic: bool, passive: bool, end_angle: bool = False,
    fixed: tuple[bool, bool, bool, bool] = (False, False, False, False),
) -> tuple[_Builder, bool]:
    if opts.solver != "fatrop":
        fixed = (False, False, False, False)
    # The weights are NLP parameters (set per solve): they must not force a rebuild (or a recompile).
    key = (params, replace(opts, w1=0.0, w12=0.0, w_work=0.0, w_rate=0.0), periodic, passive, end_angle, fixed)
    b = _CACHE.get(key)
    if b is not None:
        return b, True
    b = _Builder(params, opts, periodic, passive, end_angle, fixed)
    if len(_CACHE) > 32:
        _CACHE.clear()
    _CACHE[key] = b
    return b, False


def _active(b: _Builder, wopt: np.ndarray, gopt: np.ndarray, lbx, ubx, lbg, ubg) -> dict[str, int]:
    tol = 1e-5
    out: dict[str, int] = {}

    def near(v, lo, hi):
        with np.errstate(invalid="ignore"):
            at_lo = np.isfinite(lo) & (v - lo <= tol * np.maximum(1.0, np.abs(lo)))
            at_hi = np.isfinite(hi) & (hi - v <= tol * np.maximum(1.0, np.abs(hi)))
        return at_lo & (lo != hi), at_hi & (lo != hi)

    # Inequality rows, counted per label (equalities never count as "active").
    lo_g, hi_g = near(gopt, lbg, ubg)
    labels = b.glabel_array
    for lab in np.unique(labels[lo_g | hi_g]):
        out[str(lab)] = int(np.sum((lo_g | hi_g) & (labels == lab)))
    # Variable bounds: torque limits and knee range at the collocation points.
    for name, idx in b.bound_groups.items():
        lo_x, hi_x = near(wopt[idx], lbx[idx], ubx[idx])
        if name == "knee":
            for tag, m in (("knee_min", lo_x), ("knee_max", hi_x)):
                if m.any():
                    out[tag] = int(m.sum())
        elif (lo_x | hi_x).any():
            out[name] = int((lo_x | hi_x).sum())
    sT = b.idx["T"][0] if b.idx["T"] else None
    if sT is not None and lbx[sT][0] != ubx[sT][0]:
        if wopt[sT][0] - lbx[sT][0] <= 1e-6:
            out["duration_min"] = 1
        elif ubx[sT][0] - wopt[sT][0] <= 1e-6:
            out["duration_max"] = 1
    if b.passive and b.idx["spring"] and lbx[b.idx["spring"][0]][0] != ubx[b.idx["spring"][0]][0]:
        ss = b.idx["spring"][0]
        for j, nm in zip(range(ss.start, ss.stop), ("K_fix", "theta12_0")):
            if wopt[j] - lbx[j] <= 1e-6 * max(1, abs(lbx[j])):
                out[f"{nm}_min"] = 1
            elif ubx[j] - wopt[j] <= 1e-6 * max(1, abs(ubx[j])):
                out[f"{nm}_max"] = 1
    return out


def _solve(
    params: LegParameters,
    opts: PlanOptions,
    kind: str,
    periodic: bool,
    spring: SpringSpec | None,
    x0_fixed,
    xN_fixed,
    T_bounds: tuple[float, float],
    T_guess: float,
    guess: Guess,
    end_alpha: float | None,
    speed_mps: float | None,
    progress: Callable[[str], None] | None,
) -> Plan:
    opts = opts.validated()
    say = progress or (lambda _m: None)
    lo, hi = T_bounds
    if not (0 < lo <= hi and math.isfinite(hi)):
        raise PlanningError(f"duration: bounds must satisfy 0 < lower <= upper < inf, got {T_bounds!r}")
    say(f"building {kind} problem ({opts.transcription}, {opts.intervals} intervals, {opts.solver})")
    fixed = (x0_fixed is not None, xN_fixed is not None, lo == hi, spring is not None and not spring.optimize)
    b, cached = _builder(params, opts, periodic, spring is not None, end_alpha is not None, fixed)
    lbx, ubx, lbg, ubg = b.bounds(x0_fixed, xN_fixed, T_bounds, spring, end_alpha)
    w0 = np.clip(b.initial(guess, min(max(T_guess, lo), hi), spring), lbx, ubx)
    pval = [speed_mps or 0.0, opts.w1, opts.w12, opts.w_work, opts.w_rate]
    pval += list(x0_fixed if x0_fixed is not None else np.zeros(4)) + list(xN_fixed if xN_fixed is not None else np.zeros(4))
    pval += [lo] + ([spring.K_fix_Nmprad, spring.theta12_0_rad] if spring is not None else [0.0, 0.0])
    say("solving")
    # Cached solvers are shared by every caller in the process (threads of a Dask worker too),
    # and stats() describes the last call: solve and read them as one.
    with _SOLVE_LOCK:
        t0 = time.perf_counter()
        sol = b.solver(x0=w0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=pval)
        solve_time = time.perf_counter() - t0
        st = b.solver.stats()
    wopt = np.array(sol["x"]).ravel()
    gopt = np.array(sol["g"]).ravel()
    status = st.get("return_status", "unknown")
    if not isinstance(status, str):  # fatrop reports a number; name it with CasADi's unified status
        status = "Solve_Succeeded" if st.get("success") else f"{st.get('unified_return_status', 'failed')} (fatrop return {status})"

    iters = int(st.get("iter_count", -1))
    defect_rows = np.array([lab in ("defect", "gap", "boundary") or lab.startswith("periodic") for lab in b.glabels])
    max_defect = float(np.max(np.abs(gopt[defect_rows]))) if defect_rows.any() else 0.0
    viol_lo = np.where(np.isfinite(lbg), lbg - gopt, 0.0)
    viol_hi = np.where(np.isfinite(ubg), gopt - ubg, 0.0)
    max_viol = float(max(0.0, viol_lo.max(initial=0.0), viol_hi.max(initial=0.0)))
    success = bool(st.get("success", False)) and max_defect < 1e-6 and max_viol < 1e-6
    tau, acc, tau_m, acc_m, run_int, rate_int, J = (np.array(z) for z in b.post(wopt, pval))
    N = b.N
    T = float(wopt[b.idx["T"][0]][0]) if b.idx["T"] else lo
    X = np.array([wopt[s] for s in b.idx["x"]])
    XM = np.array([wopt[s] for s in b.idx.get("xm", [])]).reshape(-1, 4)
    run_int = run_int.ravel()
    work = float(run_int[2])
    terms = {
        "effort_tau1": opts.w1 * float(run_int[0]),
        "effort_tau12": 0.0 if spring is not None else opts.w12 * float(run_int[1]),
        "positive_work": opts.w_work * work,
        "torque_rate": opts.w_rate * float(rate_int.ravel()[0]),
    }
    metrics = {
        "int_tau1_sq_N2m2s": float(run_int[0]),
        "int_tau12_sq_N2m2s": float(run_int[1]) if spring is None else float("nan"),
        "positive_work_active_J": _positive_work(get_transcription(opts.transcription), T / N, X, XM, tau, tau_m, spring is None),
        "peak_abs_tau1_Nm": float(np.max(np.abs(tau[0]))),
        "peak_abs_tau12_Nm": float(np.max(np.abs(tau[1]))),
        "max_constraint_violation": max_viol,
    }
    if spring is not None:
        # The spring's torque over the step (stored in tau12) is reported for the design question.
        metrics["int_tau12_sq_N2m2s"] = float(
            np.sum(get_transcription(opts.transcription).quadrature(T / N, tau[1, :-1] ** 2, tau[1, 1:] ** 2, tau_m[1] ** 2 if tau_m.size else None))
        )
    spring_out = None
    if spring is not None:
        Kv, thv = (wopt[b.idx["spring"][0]] if b.idx["spring"] else (spring.K_fix_Nmprad, spring.theta12_0_rad))
        spring_out = {
            "K_fix_Nmprad": float(Kv),
            "theta12_0_rad": float(thv),
            "optimized": bool(spring.optimize),
        }
    step_length = None
    if periodic:
        step_length = float(speed_mps * T)
    plan = Plan(
        success=success,
        status=status,
        kind=kind,
        transcription=opts.transcription,
        solver=opts.solver,
        iterations=iters,
        solve_time_s=solve_time,
        build_time_s=0.0 if cached else b.build_time_s,
        objective=float(np.array(J).ravel()[0]),
        objective_terms=terms,
        metrics=metrics,
        max_defect=max_defect,
        active_constraints=_active(b, wopt, gopt, lbx, ubx, lbg, ubg),
        spring=spring_out,
        params=params,
        t_s=np.linspace(0.0, T, N + 1),
        x=X,
        u=tau.T.copy(),
        a=acc.T.copy(),
        x_mid=XM,
        u_mid=tau_m.T.reshape(-1, 2).copy(),
        a_mid=acc_m.T.reshape(-1, 2).copy(),
        speed_mps=speed_mps,
        step_length_m=step_length,
        options={k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(opts).items()},
    )
    say(f"{status} after {iters} iterations in {solve_time * 1e3:.1f} ms")
    return plan


def _positive_work(scheme, h, X, XM, tau, tau_m, tau12_active: bool) -> float:
    """Exact (non-smoothed) positive work of the active actuators, by the transcription's quadrature."""

    def pos(x, t):
        P = np.maximum(t[0] * x[:, 2], 0.0)
        if tau12_active:
            P = P + np.maximum(t[1] * (x[:, 2] + x[:, 3]), 0.0)
        return P

    Pk = pos(X, tau)
    Pm = pos(XM, tau_m) if scheme.has_midpoints else None
    return float(np.sum(scheme.quadrature(h, Pk[:-1], Pk[1:], Pm)))


@functools.lru_cache(maxsize=64)
def _cached_kinematic_guess(params: LegParameters, T: float, a0: float, a1: float, lm0: float, lm1: float) -> Guess:
    return kinematic_guess(LegModel.from_params(params), T, a0, a1, lm0, lm1)


@functools.lru_cache(maxsize=64)
def _cached_pd_guess(params: LegParameters, x0: tuple, speed_mps: float, alpha_end: float) -> Guess | None:
    return pd_simulation_guess(LegModel.from_params(params), np.array(x0), speed_mps, alpha_end)


def _T_bounds(duration_s) -> tuple[tuple[float, float], float]:
    if isinstance(duration_s, (tuple, list)):
        lo, hi = float(duration_s[0]), float(duration_s[1])
        return (lo, hi), 0.5 * (lo + hi)
    T = float(duration_s)
    return (T, T), T


def stance_1_0(params: LegParameters | None = None) -> tuple[LegState, LegState, float]:
    """The canonical ``stance-1.0`` problem of CONVENTIONS.md: ``(start, end, duration_s)``.

    Start ``(1.8, 0.4)``, end ``(pi - 2.2, 0.4)``, both with
    ``dtheta1 = dtheta12 = -1 / (2 l cos 0.2)`` (hip forward at 1 m/s), and
    ``T = 2 l cos(0.2) (2.0 - (pi - 2.0)) / 1.0``.
    """
    params = params or LegParameters()
    l = params.l_m
    rate = -1.0 / (2 * l * math.cos(0.2))
    T = 2 * l * math.cos(0.2) * (2.0 - (math.pi - 2.0)) / 1.0
    return LegState(1.8, 0.4, rate, rate), LegState(math.pi - 2.2, 0.4, rate, rate), T


def _resolve_guess(guess: Any, T_s: float, *, pd: Callable[[], Guess | None], kinematic: Callable[[], Guess]) -> Guess:
    """The initial guess a caller asked for: a Plan (rescaled to ``T_s``), a Guess, ``"pd"`` or ``"kinematic"``.

    ``"pd"`` falls back to the kinematic guess when the simulated PD law does not reach kick-out.
    """
    if isinstance(guess, Plan):
        return guess_from_plan(guess, T_s)
    if isinstance(guess, Guess):
        return guess
    if guess not in (None, "kinematic", "pd"):
        raise PlanningError(f"guess: expected a Plan, a Guess, 'kinematic' or 'pd', got {guess!r}")
    g = pd() if guess == "pd" else None
    return g if g is not None else kinematic()


#: Duration bounds of a stance from a start of one's own when none is given, in seconds.
DEFAULT_STANCE_DURATION_BOUNDS_S = (0.2, 2.0)


def plan_stance(
    params: LegParameters | None = None,
    start: LegState | None = None,
    end: LegState | None = None,
    duration_s: float | tuple[float, float] | None = None,
    end_leg_angle_rad: float | None = None,
    options: PlanOptions | None = None,
    spring: SpringSpec | None = None,
    guess: Plan | Guess | str | None = None,
    progress: Callable[[str], None] | None = None,
) -> Plan:
    """One stance from ``start`` to ``end`` (or a free end posture within the bounds).

    With no ``start`` the defaults give ``stance-1.0`` (:func:`stance_1_0`: its end
    state and duration). With a ``start`` of your own nothing of stance-1.0 is
    borrowed: the duration defaults to free in ``DEFAULT_STANCE_DURATION_BOUNDS_S``.
    ``duration_s`` a number fixes the duration; a ``(lo, hi)`` pair frees it.
    ``end=None`` leaves the end state free (within the path bounds);
    ``end_leg_angle_rad`` then fixes the kick-out leg angle. ``spring`` makes ``tau12`` passive (eq 13-14), optimised if
    ``spring.optimize``. Never prints; ``progress`` gets stage messages.
    """
    params = params or LegParameters()
    opts = options or PlanOptions()
    s0, e0, T0 = stance_1_0(params)
    if start is None:
        start = s0
        if end is None and end_leg_angle_rad is None and duration_s is None:
            end = e0
        if duration_s is None:
            duration_s = T0
    elif duration_s is None:
        duration_s = DEFAULT_STANCE_DURATION_BOUNDS_S
    Tb, Tg = _T_bounds(duration_s)
    a_end = end.alpha_rad if end is not None else (end_leg_angle_rad if end_leg_angle_rad is not None else math.pi - start.alpha_rad)
    lm0 = 2 * params.l_m * math.cos(0.5 * start.theta2_rad)
    lm1 = 2 * params.l_m * math.cos(0.5 * end.theta2_rad) if end is not None else lm0
    g = _resolve_guess(
        guess, Tg,
        pd=lambda: _cached_pd_guess(params, tuple(start.x), lm0 * abs(start.alpha_rad - a_end) / Tg, a_end),
        kinematic=lambda: _cached_kinematic_guess(params, Tg, start.alpha_rad, a_end, lm0, lm1),
    )  # fmt: skip
    return _solve(
        params, opts, "stance", False, spring, start.x, None if end is None else end.x, Tb, Tg, g,
        end_leg_angle_rad, None, progress,
    )  # fmt: skip


def plan_periodic_step(
    params: LegParameters | None = None,
    speed_mps: float = 1.0,
    step_time_s: float | None = None,
    step_time_bounds_s: tuple[float, float] = (0.5, 1.0),
    options: PlanOptions | None = None,
    spring: SpringSpec | None = None,
    guess: Plan | Guess | str | None = None,
    progress: Callable[[str], None] | None = None,
) -> Plan:
    """A periodic step at mean speed ``speed_mps`` (step length / step time), Section V with E4.

    The end state mapped through the leg change (continuous hip position and
    velocity, new foot ``d = V T`` ahead) is the start state. ``step_time_s``
    fixes the cadence; otherwise ``T`` is free within ``step_time_bounds_s``.
    ``spring`` as in :func:`plan_stance` (``SpringSpec(optimize=True)`` is the
    co-design of the orthosis spring with the gait).
    """
    params = params or LegParameters()
    opts = options or PlanOptions()
    if not (math.isfinite(speed_mps) and speed_mps > 0):
        raise PlanningError(f"speed_mps: must be > 0, got {speed_mps!r}")
    Tb, Tg = _T_bounds(step_time_s if step_time_s is not None else step_time_bounds_s)
    if step_time_s is None:
        Tg = min(max(0.65, Tb[0]), Tb[1])
    lm = params.lm_ref_m
    d = min(speed_mps * Tg, 1.6 * lm)
    alpha0 = math.acos(-0.5 * d / lm)
    thm = math.acos(lm / (2 * params.l_m))
    rate = -speed_mps / (2 * params.l_m * math.cos(thm))
    g = _resolve_guess(
        guess, Tg,
        pd=lambda: _cached_pd_guess(params, (alpha0 - thm, 2 * thm, rate, 0.0), speed_mps, math.pi - alpha0),
        kinematic=lambda: _cached_kinematic_guess(params, Tg, alpha0, math.pi - alpha0, lm, lm),
    )  # fmt: skip
    return _solve(params, opts, "periodic-step", True, spring, None, None, Tb, Tg, g, None, speed_mps, progress)
