"""``afo-opt plan``: trajectory design by direct collocation (periodic step by default)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ._app import EXIT_BAD_INPUT, EXIT_FAILED, app, check_out_dir, console, err_console, fail, load_scenario


@app.command()
def plan(
    speed: Optional[float] = typer.Option(None, "--speed", help="Mean forward speed of the periodic step, m/s (default: problem file, 1.0)."),
    passive: bool = typer.Option(False, "--passive", help="tau12 is the biarticular spring K_fix (theta12_0 - theta12) (eq 13-14)."),
    optimize_spring: bool = typer.Option(False, "--optimize-spring", help="Co-design: optimise K_fix and theta12_0 with the trajectory."),
    problem: Optional[Path] = typer.Option(None, "--problem", "-p", help="Problem file (TOML) with a \\[plan] section."),
    out: Path = typer.Option(Path("out/plan"), "--out", "-o", help="Output directory (plan.json, CSVs, plan.png)."),
    kind: Optional[str] = typer.Option(None, "--kind", help="periodic-step | stance (default: problem file, periodic-step)."),
    intervals: Optional[int] = typer.Option(None, "--intervals", "-n", help="Mesh intervals (default 50)."),
    transcription: Optional[str] = typer.Option(None, "--transcription", help="hermite-simpson | trapezoidal."),
    solver: Optional[str] = typer.Option(None, "--solver", help="ipopt | fatrop."),
    step_time: Optional[float] = typer.Option(None, "--step-time", help="Fix the step time (cadence), s; default free in bounds."),
    guess: Optional[str] = typer.Option(None, "--guess", help="Initial guess: kinematic (default), pd (simulated paper PD law) or a previous plan (directory or plan.json)."),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="Write plan.png."),
    codegen: bool = typer.Option(False, "--codegen", help="Compile the solver to C once (1-2 minutes) and reuse it from the disk cache."),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="Show the solver's output."),
) -> None:
    """Design a stance or periodic step minimising actuator effort; write CSV, JSON and plots."""
    from dataclasses import replace

    from ..planning import Plan, PlanningError
    from ..planning.scenario import options_from_scenario, plan_from_scenario

    import math

    if out.exists() and not out.is_dir():
        fail(f"--out: {out} exists and is not a directory")
    scenario = load_scenario(problem)
    if speed is not None and not (0.0 < speed <= 5.0):
        fail(f"--speed: must lie in (0, 5] m/s, got {speed!r}", EXIT_BAD_INPUT)
    if kind is not None and kind not in ("periodic-step", "stance"):
        fail(f"--kind: expected periodic-step or stance, got {kind!r}")
    if step_time is not None:
        if not (step_time > 0 and math.isfinite(step_time)):
            fail(f"--step-time: must be a positive number of seconds, got {step_time!r}")
        scenario = scenario.model_copy(update={"plan": scenario.plan.model_copy(update={"step_time_s": step_time})})
    opts = options_from_scenario(scenario)
    changes = {k: v for k, v in (("intervals", intervals), ("transcription", transcription), ("solver", solver)) if v is not None}
    opts = replace(opts, verbose=verbose, codegen=codegen or opts.codegen, **changes)
    try:
        opts = opts.validated()
    except ValueError as exc:  # PlanningError or an unknown transcription
        fail(str(exc))
    seed = guess if guess in ("kinematic", "pd") else None
    if guess is not None and seed is None:
        try:
            seed = Plan.load(Path(guess))
        except ValueError as exc:
            fail(str(exc))
    progress = (lambda m: err_console.print(m, markup=False, highlight=False)) if verbose else None
    check_out_dir(out)  # every input checked: make sure the plan can be written before solving
    try:
        result = plan_from_scenario(
            scenario, kind=kind, speed_mps=speed, passive=passive or None, optimize_spring=optimize_spring or None,
            options=opts, guess=seed, progress=progress,
        )  # fmt: skip
    except (PlanningError, ValueError) as exc:
        fail(str(exc), EXIT_BAD_INPUT)
    if not result.success:
        fail(
            f"planning failed: solver status {result.status} after {result.iterations} iterations "
            f"(max defect {result.max_defect:.2e}); no plan written to {out}",
            EXIT_FAILED,
        )
    paths = result.write(out)
    png = out / "plan.png"
    if plots:
        from ..planning.diagnostics import plot_plan

        paths["png"] = plot_plan(result, png)
    elif png.is_file():
        png.unlink()  # it drew the plan this one replaces: a stale picture beside new numbers misleads
    _print_summary(result, paths)


def _print_summary(p, paths) -> None:
    from rich.table import Table

    t = Table(title=f"afo-opt plan: {p.kind} ({p.transcription}, {p.intervals} intervals, {p.solver})")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_row("status", p.status)
    t.add_row("iterations", str(p.iterations))
    t.add_row("solve time", f"{p.solve_time_s * 1e3:.1f} ms (build {p.build_time_s * 1e3:.0f} ms)")
    t.add_row("objective", f"{p.objective:.6g}")
    for name, value in p.objective_terms.items():
        if value:
            t.add_row(f"  {name}", f"{value:.6g}")
    t.add_row("max dynamics defect", f"{p.max_defect:.2e}")
    t.add_row("duration / step time", f"{p.duration_s:.4f} s")
    if p.step_length_m is not None:
        t.add_row("step length", f"{p.step_length_m:.4f} m")
        t.add_row("mean speed", f"{p.speed_mps:.4f} m/s")
    t.add_row("peak |tau1|, |tau12|", f"{p.metrics['peak_abs_tau1_Nm']:.1f}, {p.metrics['peak_abs_tau12_Nm']:.1f} N m")
    t.add_row("positive work (active)", f"{p.metrics['positive_work_active_J']:.3f} J")
    if p.spring:
        t.add_row("spring K_fix", f"{p.spring['K_fix_Nmprad']:.2f} N m/rad" + (" (optimised)" if p.spring["optimized"] else ""))
        t.add_row("spring theta12_0", f"{p.spring['theta12_0_rad']:.4f} rad")
    active = ", ".join(f"{k} ({v})" for k, v in p.active_constraints.items()) or "none"
    t.add_row("active constraints", active)
    console.print(t)
    for bound in ("duration_min", "duration_max"):
        if bound in p.active_constraints:
            console.print(
                f"note: the step time sits on its {'lower' if bound.endswith('min') else 'upper'} bound "
                f"({p.duration_s:.3f} s). The model has no swing leg, so shorter steps always cost less: "
                "give --step-time (or [plan] step_time_s) to design for a cadence.",
                markup=False, highlight=False,
            )
    for name, path in paths.items():
        console.print(f"wrote {path}", highlight=False)
