"""``afo-opt compare``: every controller variant on one scenario, one table, one set of plots."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import typer

from ._app import EXIT_FAILED, app, check_out_dir, console, fail, load_scenario

def default_scenario():
    """The default comparison: the values of ``problems/compare.toml`` (documented there).

    Built in, so an installed package needs no data file; ``tests/test_cli_compare.py``
    checks that the two stay equal.
    """
    from ..problem_file import parse_problem

    return parse_problem(BUILTIN_SCENARIO, "built-in compare scenario")


BUILTIN_SCENARIO = {
    "job": "compare",
    "name": "compare",
    "stance": {"speed_mps": 1.0, "omega_radps": 50.0, "control_rate_Hz": 1000.0, "torque_limit_Nm": 200.0},
    "controller": {"K_fix_Nmprad": 550.0, "theta12_0_rad": 1.72},
    "walk": {"steps": 10, "fixed_point": "pendulum", "step_angle_rad": 0.8},
}


@app.command()
def compare(
    speed: Optional[float] = typer.Option(None, "--speed", help="Reference forward speed, m/s (default 1.0)."),
    steps: Optional[int] = typer.Option(None, "--steps", "-n", help="Steps to walk (default 10)."),
    torque_limit: Optional[float] = typer.Option(None, "--torque-limit", help="Per-actuator limit, N m (default 200)."),
    kfix: Optional[float] = typer.Option(None, "--kfix", help="Passive spring stiffness K_fix, N m/rad (default 550)."),
    theta12_0: Optional[float] = typer.Option(None, "--theta12-0", help="Spring equilibrium theta12_0, rad (default 1.72)."),
    controllers: Optional[str] = typer.Option(
        None, "--controllers", help="Comma-separated subset of: qp, qp-passive, pd, passive, cartesian."
    ),
    plan: Optional[Path] = typer.Option(None, "--plan", help="The qp variant tracks this plan (directory or plan.json of `afo-opt plan`)."),
    make_plan: bool = typer.Option(False, "--make-plan", help="Plan the periodic step at --speed first and let qp track it."),
    problem: Optional[Path] = typer.Option(None, "--problem", "-p", help="Problem file (TOML); default: the values of problems/compare.toml."),
    out: Path = typer.Option(Path("out/compare"), "--out", "-o", help="Output directory."),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="Write the overlay PNGs."),
) -> None:
    """QP, paper PD, passive spring and the conventional controller, side by side.

    Writes compare.csv (one row per variant), compare.json, each variant's time
    series (VARIANT.csv/.json) and overlay plots into OUT. A variant that falls is
    a result (its row says why); the exit code is non-zero only if the run itself failed.
    """
    from ..compare import VARIANTS, compare_scenario
    from .simulate import scenario_with_overrides

    for name, value in (("--speed", speed), ("--torque-limit", torque_limit), ("--kfix", kfix), ("--theta12-0", theta12_0)):
        if value is not None and not math.isfinite(value):
            fail(f"{name}: must be finite, got {value}")
    if steps is not None and steps < 1:
        fail(f"--steps: must be >= 1, got {steps}")
    variants = list(VARIANTS)
    if controllers is not None:
        variants = [v.strip() for v in controllers.split(",") if v.strip()]
        bad = [v for v in variants if v not in VARIANTS]
        if bad or not variants:
            fail(f"--controllers: unknown variant {bad[0]!r}; valid: {', '.join(VARIANTS)}" if bad else "--controllers: empty list")
        if len(set(variants)) != len(variants):
            fail(f"--controllers: a variant is listed twice in {controllers!r}")
    if plan is not None and make_plan:
        fail("--plan and --make-plan: give one of them")
    if out.exists() and not out.is_dir():
        fail(f"--out: {out} exists and is not a directory")

    scenario = load_scenario(problem) if problem is not None else default_scenario()
    scenario = scenario_with_overrides(
        scenario,
        stance={"speed_mps": speed, "torque_limit_Nm": torque_limit},
        controller={"K_fix_Nmprad": kfix, "theta12_0_rad": theta12_0},
        walk={"steps": steps},
    )

    the_plan = None
    if plan is not None:
        from ._qp_options import apply_qp_options

        # Only the plan is wanted here (compare_scenario starts every variant where it starts).
        _, reference = apply_qp_options(scenario, None, plan)
        the_plan = reference.plan
    check_out_dir(out)  # every input checked: now make sure the results can be written
    if make_plan:
        from ..planning.scenario import plan_from_scenario

        with console.status(f"planning the periodic step at {scenario.stance.speed_mps:g} m/s"):
            the_plan = plan_from_scenario(scenario, kind="periodic-step")
        if not the_plan.success:
            fail(f"--make-plan: the planner failed ({the_plan.status}); nothing written", EXIT_FAILED)

    from rich.progress import Progress

    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("comparing", total=len(variants))

        def progress(name: str, index: int, total: int) -> None:
            bar.update(task, completed=index, description=f"simulating {name}")

        try:
            comparison = compare_scenario(scenario, variants, plan=the_plan, progress=progress)
        except ValueError as exc:
            fail(str(exc))
        bar.update(task, completed=len(variants))
    written = comparison.write(out, plots=plots)
    _print_table(comparison)
    console.print(
        f"wrote {written['compare.csv']} and {len(written) - 1} more files in {out}", markup=False, highlight=False,
        soft_wrap=True,
    )
    if not any(r.metrics is not None for r in comparison.results):
        fail("no variant could run", EXIT_FAILED)


def _print_table(comparison) -> None:
    from rich import box
    from rich.table import Table

    sc = comparison.scenario
    lim = sc.stance.torque_limit_Nm
    title = f"afo-opt compare: {sc.name}, {sc.walk.steps} steps at {sc.stance.speed_mps:g} m/s" + (
        f", |tau| <= {lim:g} N m" if lim is not None else ""
    )
    table = Table(title=title, box=box.SIMPLE_HEAD, pad_edge=False, collapse_padding=True)
    columns = [
        ("variant", "variant", None),
        ("status", "status", None),
        ("mean_speed_mps", "m/s", ".3f"),
        ("rms_v_ly_error_mps", "v_ly\nRMS\nm/s", ".3f"),
        ("rms_lm_error_m", "lm\nRMS\nmm", "mm"),
        ("peak_tau1_Nm", "tau1\npeak\nN m", ".0f"),
        ("peak_tau12_Nm", "tau12\npeak\nN m", ".0f"),
        ("active_positive_work_per_step_J", "motor\nJ/step", ".1f"),
        ("time_at_limit_frac", "at\nlimit\n%", "pct"),
        ("peak_friction_use", "mu\nneed", ".2f"),
        ("qp_fallbacks", "QP\nfall-\nbacks", None),
    ]
    rows = []
    for row in comparison.rows():
        cells = []
        for key, _, fmt in columns:
            value = row[key]
            if key == "status":
                cells.append("ok" if row["success"] else "fell")
            elif fmt is None:
                cells.append(str(value))
            elif isinstance(value, float) and not math.isfinite(value):
                cells.append("-")
            elif fmt == "mm":
                cells.append(f"{1000 * value:.1f}")
            elif fmt == "pct":
                cells.append(f"{100 * value:.1f}")
            else:
                cells.append(format(value, fmt))
        rows.append(cells)
    # A number is never cut short: each column is at least as wide as its widest cell
    # (rich would otherwise shrink columns with an ellipsis to fit an 80-column terminal).
    for c, (key, header, _fmt) in enumerate(columns):
        width = max([len(r[c]) for r in rows] + [max(len(h) for h in header.split("\n"))])
        table.add_column(header, justify="left" if key in ("variant", "status") else "right", no_wrap=True,
                         min_width=width)  # fmt: skip
    for cells in rows:
        cells[1] = ("[green]" if cells[1] == "ok" else "[red]") + cells[1]
        table.add_row(*cells)
    # Wider than the terminal rather than cut: every column keeps its numbers whole.
    needed = sum(col.min_width + 3 for col in table.columns)
    console.print(table, width=max(console.width, needed), crop=False)
    console.print(
        "m/s: mean forward speed; RMS errors against the reference; tau12 of the passive variants is the "
        "spring (never limited); motor: positive work of the active actuators (a passive spring's is free); "
        "at limit: share of time at the torque limit; mu need: friction the foot needs. "
        "All columns and more in compare.csv.",
        markup=False, highlight=False,
    )
    for r in comparison.results:
        if not r.success:
            reason = r.error or (f"{r.metrics.status}: {r.metrics.message}" if r.metrics else "")
            console.print(f"{r.name} fell: {reason}", markup=False, highlight=False, soft_wrap=True)
