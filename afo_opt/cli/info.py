"""``afo-opt info``: the model a scenario describes, with its derived quantities."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from ._app import app, check_out_dir, console, load_scenario


@app.command()
def info(
    problem: Optional[Path] = typer.Option(None, "--problem", "-p", help="Problem file (TOML); default: the paper's."),
    urdf: Optional[Path] = typer.Option(None, "--urdf", help="Also write the model as a URDF file here."),
) -> None:
    """Show the leg's parameters, PD gains (eq 16) and start posture in leg coordinates."""
    from .. import leg_coords as lc
    from ..gains import pd_gains_from_pole
    from ..model import LegModel, model_to_urdf
    from ..results import write_text_atomic

    if urdf is not None:
        check_out_dir(urdf.parent, "--urdf")
    scenario = load_scenario(problem)
    params = scenario.leg_params()
    model = LegModel.from_params(params)
    gains = pd_gains_from_pole(scenario.stance.omega_radps, params.m0_kg)
    s = scenario.start
    table = Table(title=f"afo-opt model: {scenario.name}")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for name, value in vars(params).items():
        table.add_row(name, f"{value:g}")
    table.add_row("Kp_Npm", f"{gains.Kp_Npm:g}")
    table.add_row("Kd_Nspm", f"{gains.Kdy_Nspm:g}")
    table.add_row("start lm_m", f"{lc.leg_length_m(s.theta2_rad, params.l_m):.4f}")
    table.add_row("start alpha_rad", f"{lc.leg_angle_rad(s.theta1_rad, s.theta2_rad):.4f}")
    table.add_row("nq (Pinocchio)", str(model.model.nq))
    console.print(table)
    if urdf is not None:
        write_text_atomic(urdf, model_to_urdf(params))
        console.print(f"wrote {urdf}")
