"""Planning benchmark: stance-1.0, the 1.0 m/s periodic step and the spring co-design.

Prints medians (after a warm-up; stance-1.0 variants in interleaved rounds) side by side with the same stance-1.0 problem
written in rockit (``rockit-meco``, a peer users would pick: its direct
collocation, and its multiple shooting, both on IPOPT), and the whole-process
time of ``afo-opt plan --speed 1.0``. Each solve starts from the same kinematic
guess; build (symbolic problem + solver creation) is reported apart from the solve.

Usage::

    python benchmarks/bench_plan.py [--repeat 9] [--quick]

``solve`` is the wall time of the solver call alone (what ``Plan.solve_time_s``
reports); ``call`` is the whole library call from a warm cache (guess, solve,
packaging of the Plan). Code generation (CasADi C + gcc) was measured apart
(docs/planning.md): compiling the 9 MB of C of the periodic step takes ~90 s
with gcc -O1/-O2; codegen is opt-in (`--codegen`), compiled once and cached on disk.
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from afo_opt.dynamics_casadi import CasadiLegDynamics  # noqa: E402
from afo_opt.model import LegModel  # noqa: E402
from afo_opt.planning import PlanOptions, SpringSpec, plan_periodic_step, stance_1_0  # noqa: E402
from afo_opt.planning.guess import kinematic_guess  # noqa: E402
from afo_opt.planning.scenario import plan_from_scenario  # noqa: E402
from afo_opt.problem_file import load_problem  # noqa: E402


def med(xs):
    return statistics.median(xs)


def p99(xs):
    return float(np.percentile(xs, 99))


def time_ours(fn, repeat):
    fn()  # warm-up (builds and caches the problem)
    solve, call, plan = [], [], None
    for _ in range(repeat):
        t = time.perf_counter()
        plan = fn()
        call.append(time.perf_counter() - t)
        solve.append(plan.solve_time_s)
    return plan, solve, call


def rockit_stance(method: str):
    """stance-1.0 in rockit; returns (build_s, solve) with ``solve() -> (objective, iterations)``."""
    import casadi as ca
    from rockit import DirectCollocation, MultipleShooting, Ocp

    leg = LegModel.from_params()
    dyn = CasadiLegDynamics.from_model(leg)
    start, end, T = stance_1_0()
    N = 50
    t0 = time.perf_counter()
    ocp = Ocp(T=T)
    q = ocp.state(2)
    v = ocp.state(2)
    tau = ocp.control(2)
    ocp.set_der(q, v)
    ocp.set_der(v, dyn.forward_dynamics_act(q, v, tau))
    ocp.subject_to(ocp.at_t0(ca.vertcat(q, v)) == start.x)
    ocp.subject_to(ocp.at_tf(ca.vertcat(q, v)) == end.x)
    ocp.subject_to(-300 <= (tau <= 300))
    ocp.add_objective(ocp.integral(ca.sumsqr(tau)))
    ocp.solver("ipopt", {"expand": True, "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-8})
    if method == "collocation":
        ocp.method(DirectCollocation(N=N, degree=3, scheme="radau"))
    else:
        ocp.method(MultipleShooting(N=N, M=1, intg="rk"))
    # The same kinematic guess as ours. (rockit 0.6.7's DirectCollocation fails on numeric initial
    # matrices, NameError 'kron', so it goes in as expressions of ocp.t: exact for q and v, a
    # degree-8 fit of the torques.)
    lm = 2 * 0.4 * math.cos(0.2)
    g = kinematic_guess(leg, T, start.alpha_rad, end.alpha_rad, lm, lm)
    xk, uk = g.at(g.t_s)
    ocp.set_initial(q, ca.vertcat(*[float(xk[0, i]) + float((xk[-1, i] - xk[0, i]) / T) * ocp.t for i in range(2)]))
    ocp.set_initial(v, ca.DM(xk[0, 2:]))
    fits = [np.polyfit(g.t_s, uk[:, i], 8) for i in range(2)]
    ocp.set_initial(tau, ca.vertcat(*[sum(float(c) * ocp.t ** (8 - j) for j, c in enumerate(f)) for f in fits]))
    ocp.solve()
    build = time.perf_counter() - t0

    def solve():
        sol = ocp.solve()
        return float(sol.sol.sol.value(sol.sol.opti_wrapper.f)), int(sol.stats["iter_count"])

    return build, solve


def whole_process(repeat: int):
    times = []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(repeat):
            t = time.perf_counter()
            r = subprocess.run([sys.executable, "-c", "from afo_opt.cli import main; main()", "plan", "--speed", "1.0", "--out", str(Path(d) / "p")],
                               capture_output=True, text=True, cwd=d)  # fmt: skip
            times.append(time.perf_counter() - t)
            if r.returncode != 0:
                raise SystemExit(f"afo-opt plan failed: {r.stderr.strip()}")
    return times


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--quick", action="store_true", help="fewer repeats, no rockit multiple shooting")
    args = ap.parse_args()
    rep = 3 if args.quick else args.repeat
    sc = load_problem(ROOT / "problems" / "stance-1.0.toml")
    rows = []

    def row(name, J, iters, solve, call, build=None):
        rows.append((name, J, iters, med(solve) * 1e3, p99(solve) * 1e3, med(call) * 1e3, None if build is None else build * 1e3))

    # stance-1.0: every variant built first, then solved in interleaved rounds, so that the load of
    # this shared machine affects all of them alike (the ratios are the robust numbers).
    variants: dict[str, tuple[float, object]] = {}
    for solver in ("fatrop", "ipopt"):
        for tr in ("hermite-simpson", "trapezoidal"):
            for cg in (False, True) if tr == "hermite-simpson" else (False,):
                kw = dict(solver=solver, transcription=tr, codegen=cg)
                t = time.perf_counter()
                plan_from_scenario(sc, **kw)  # codegen: compiles once (minutes), then the disk cache
                name = f"stance-1.0 afo-opt {tr} {solver}" + (" codegen" if cg else "")
                variants[name] = (time.perf_counter() - t, lambda kw=kw: plan_from_scenario(sc, **kw))
    for method in ("collocation",) + (() if args.quick else ("shooting",)):
        build, solve = rockit_stance(method)
        label = "DirectCollocation radau3" if method == "collocation" else "MultipleShooting rk4"
        variants[f"stance-1.0 rockit {label} ipopt"] = (build, solve)
    times = {k: ([], []) for k in variants}
    last = {}
    for _ in range(rep):
        for name, (_, fn) in variants.items():
            t = time.perf_counter()
            r = fn()
            wall = time.perf_counter() - t
            if isinstance(r, tuple):  # rockit: its solve() is the solver call
                times[name][0].append(wall)
                last[name] = r
            else:
                times[name][0].append(r.solve_time_s)
                last[name] = (r.objective, r.iterations)
            times[name][1].append(wall)
    # Then each variant in its own block of consecutive solves (warm caches, as in a batch of cases).
    block = {}
    for name, (_, fn) in variants.items():
        fn()
        ts = []
        for _ in range(rep):
            t = time.perf_counter()
            r = fn()
            ts.append(time.perf_counter() - t if isinstance(r, tuple) else r.solve_time_s)
        block[name] = med(ts) * 1e3
    for name, (build, _) in variants.items():
        J, it = last[name]
        row(name, J, it, times[name][0], times[name][1], build)
    for solver in ("ipopt", "fatrop"):
        o = PlanOptions(solver=solver)
        p, s, c = time_ours(lambda: plan_periodic_step(speed_mps=1.0, options=o), rep)
        row(f"periodic step 1.0 m/s {solver} (T={p.duration_s:.3f} s)", p.objective, p.iterations, s, c)
        p, s, c = time_ours(lambda: plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=o, spring=SpringSpec(optimize=True)), rep)
        row(f"co-design K, theta12_0, T=0.6 s {solver} (K={p.spring['K_fix_Nmprad']:.0f})", p.objective, p.iterations, s, c)
        p, s, c = time_ours(lambda: plan_periodic_step(speed_mps=1.0, step_time_s=0.6, options=o, spring=SpringSpec()), rep)
        row(f"passive paper spring, T=0.6 s {solver}", p.objective, p.iterations, s, c)

    print(f"{'problem':62s} {'objective':>12s} {'iter':>5s} {'solve med':>10s} {'p99':>8s} {'call med':>9s} {'build':>8s}  [ms]")
    for name, J, it, s, sp, c, b in rows:
        print(f"{name:62s} {J:12.6g} {it:5d} {s:10.2f} {sp:8.2f} {c:9.2f} {'' if b is None else f'{b:8.0f}'}")
    by = {r[0]: r for r in rows}
    ours_cg = by["stance-1.0 afo-opt hermite-simpson fatrop codegen"]
    ours = by["stance-1.0 afo-opt hermite-simpson fatrop"]
    ours_ip = by["stance-1.0 afo-opt hermite-simpson ipopt"]
    rk = by["stance-1.0 rockit DirectCollocation radau3 ipopt"]
    print(f"\ninterleaved rounds (caches cold for every solve): stance-1.0 speed-up vs rockit DirectCollocation (solver time): fatrop HS {rk[3] / ours[3]:.1f}x, "
          f"IPOPT HS {rk[3] / ours_ip[3]:.1f}x; (whole call): fatrop HS {rk[5] / ours[5]:.1f}x, IPOPT HS {rk[5] / ours_ip[5]:.1f}x")  # fmt: skip
    print(f"stance-1.0 speed-up vs rockit DirectCollocation, fatrop HS codegen: solver {rk[3] / ours_cg[3]:.1f}x, whole call {rk[5] / ours_cg[5]:.1f}x"
          f" (build column of codegen rows = first call, including compilation unless already cached)")
    print("\nstance-1.0 solver time in consecutive blocks (warm caches) [ms], and speed-up vs rockit DirectCollocation:")
    rkb = block["stance-1.0 rockit DirectCollocation radau3 ipopt"]
    for name, t in block.items():
        print(f"  {name:60s} {t:8.2f}  {rkb / t:5.1f}x")
    wp = whole_process(2 if args.quick else 5)
    print(f"whole process `afo-opt plan --speed 1.0` (import, build, solve, CSV/JSON/PNG): median {med(wp):.2f} s over {len(wp)}")


if __name__ == "__main__":
    main()
