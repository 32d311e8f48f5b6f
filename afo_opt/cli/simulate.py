"""``afo-opt simulate``: one stance or a multi-step walk under a stance controller."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ._app import EXIT_FAILED, app, check_out_dir, console, fail, load_scenario


def scenario_with_overrides(scenario, **sections: dict):
    """The scenario with some keys replaced, validated again (bad values -> one-line error)."""
    from ..problem_file import ProblemFileError, parse_problem

    data = scenario.model_dump()
    for section, values in sections.items():
        for key, value in values.items():
            if value is not None:
                data[section][key] = value
    try:
        return parse_problem(data, "options")
    except ProblemFileError as exc:
        fail(str(exc))


@app.command()
def simulate(
    controller: Optional[str] = typer.Option(
        None, "--controller", "-c", help="Stance controller: pd, passive, cartesian, qp, qp-passive (default: the problem file's)."
    ),
    steps: Optional[int] = typer.Option(None, "--steps", "-n", help="Stances to walk (1 = one stance)."),
    speed: Optional[float] = typer.Option(None, "--speed", help="Reference forward speed v_ly_ref, m/s."),
    out: Path = typer.Option(Path("out/simulate"), "--out", "-o", help="Output directory."),
    problem: Optional[Path] = typer.Option(None, "--problem", "-p", help="Problem file (TOML); default: the paper's."),
    torque_limit: Optional[float] = typer.Option(None, "--torque-limit", help="Per-actuator torque limit, N m."),
    kfix: Optional[float] = typer.Option(None, "--kfix", help="Passive spring stiffness K_fix, N m/rad."),
    theta12_0: Optional[float] = typer.Option(None, "--theta12-0", help="Passive spring equilibrium theta12_0, rad."),
    omega: Optional[float] = typer.Option(None, "--omega", help="PD pole omega (eq 16), rad/s."),
    control_rate: Optional[float] = typer.Option(None, "--control-rate", help="Controller rate, Hz."),
    max_duration: Optional[float] = typer.Option(None, "--max-duration", help="Longest stance, s."),
    stem: str = typer.Option("trajectory", "--stem", help="File name stem of the CSV, JSON and PNGs."),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="Write PNG figures."),
    qp_solver: Optional[str] = typer.Option(
        None, "--qp-solver", help="QP back-end of qp/qp-passive: osqp (in place), daqp, proxqp, quadprog, clarabel."
    ),
    plan: Optional[Path] = typer.Option(
        None, "--plan", help="Track this plan (directory or plan.json of `afo-opt plan`), from its start state."
    ),
) -> None:
    """Simulate from the problem's start state (default: the paper stance (1.8, 0.4) at rest).

    Writes STEM.csv (time series), STEM.json (summary) and STEM_*.png into OUT.
    A failed run (e.g. leg collapse) still writes its data up to the failure,
    marked failed in the JSON, and exits with code 1.
    """
    import math

    if steps is not None and steps < 1:
        fail(f"--steps: must be >= 1, got {steps}")
    for name, value in (("--speed", speed), ("--torque-limit", torque_limit), ("--kfix", kfix),
                        ("--theta12-0", theta12_0), ("--omega", omega), ("--control-rate", control_rate),
                        ("--max-duration", max_duration)):  # fmt: skip
        if value is not None and not math.isfinite(value):
            fail(f"{name}: must be finite, got {value}")
    if not stem or "/" in stem:
        fail(f"--stem: must be a plain file name, got {stem!r}")
    if out.exists() and not out.is_dir():
        fail(f"--out: {out} exists and is not a directory")

    from ..controllers.factory import controller_kinds

    if controller is not None and controller not in controller_kinds():
        fail(f"--controller: unknown kind {controller!r}; valid kinds: {', '.join(controller_kinds())}")
    scenario = load_scenario(problem)
    scenario = scenario_with_overrides(
        scenario,
        stance={"speed_mps": speed, "torque_limit_Nm": torque_limit, "omega_radps": omega,
                "control_rate_Hz": control_rate, "max_duration_s": max_duration},
        controller={"K_fix_Nmprad": kfix, "theta12_0_rad": theta12_0, "kind": controller},
        walk={"steps": steps},
    )  # fmt: skip
    kind = scenario.controller.kind
    if kind not in controller_kinds():
        fail(f"--controller: unknown kind {kind!r}; valid kinds: {', '.join(controller_kinds())}")
    reference = None
    if qp_solver is not None or plan is not None:
        from ._qp_options import apply_qp_options

        scenario, reference = apply_qp_options(scenario, qp_solver, plan)

    from ..walking import simulate_scenario

    check_out_dir(out)  # every input checked: now make sure the results can be written

    try:
        traj = simulate_scenario(scenario, reference=reference)
    except ValueError as exc:
        fail(str(exc))
    csv_path, json_path = traj.write(out, stem)
    pngs = []
    if plots:
        from ..plots import standard_plots

        pngs = standard_plots(traj, out, stem, l_m=scenario.leg_params().l_m, label=f"{kind}, {scenario.name}")
    _print_summary(traj, kind, csv_path, json_path, len(pngs))
    if not traj.success:
        fail(f"simulation failed: {traj.message} (data up to the failure in {csv_path})", EXIT_FAILED)


def _print_summary(traj, kind: str, csv_path: Path, json_path: Path, n_png: int) -> None:
    from rich.table import Table

    s = traj.summary()
    table = Table(title=f"afo-opt simulate: {kind}", show_header=True)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_row("status", ("[green]" if traj.success else "[red]") + traj.status)
    limit = traj.meta.get("torque_limit_Nm")
    table.add_row("torque limit", "none (unlimited actuators)" if limit is None else f"{limit:g} N m per actuator")
    table.add_row("duration_s", f"{s['duration_s']:.4f}")
    table.add_row("steps", str(s["n_steps"]))
    speeds = [st["mean_speed_mps"] for st in s["steps"] if st.get("mean_speed_mps") is not None]
    if speeds:
        table.add_row("last step mean speed_mps", f"{speeds[-1]:.4f}")
    m = s.get("metrics", {})
    for key in ("max_abs_lm_error_m", "max_abs_v_ly_error_mps", "max_abs_tau1_Nm", "max_abs_tau12_Nm", "effort_Nm2s"):
        if key in m and m[key] is not None:
            table.add_row(key, f"{m[key]:.4g}")
    for key in ("saturations", "guard_activations", "leg_changes", "qp_fallbacks"):
        if key in s["counters"]:
            table.add_row(key, str(s["counters"][key]))
    console.print(table)
    if s["counters"].get("guard_activations"):
        console.print(
            "guard_activations: control ticks at which eq 15's variable gain left its bounds (its denominator "
            "vanishes when the velocity is tracked, erratum E2) and the guard rule acted (docs/simulation.md).",
            markup=False, highlight=False,
        )
    console.print(f"{traj.message}", markup=False, highlight=False, soft_wrap=True)
    console.print(f"wrote {csv_path}, {json_path} and {n_png} figures", markup=False, highlight=False, soft_wrap=True)
