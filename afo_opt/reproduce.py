"""Regenerate the paper's figures (Fig 6-11 stance, Fig 14-17 walking) from runs written as CSV.

The simulations run here; :mod:`afo_opt.plots` only draws, from the CSVs as
written, so every figure can be checked against the numbers beside it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .plots import Cols, paper_stance_figures, paper_walk_figures
from .problem_file import Scenario
from .results import read_csv_columns
from .walking import simulate_scenario

__all__ = ["PAPER_WALK_THETA12_0_RAD", "PAPER_WALK_STEP_ANGLE_RAD", "PAPER_WALK_FIXED_POINT", "reproduce_paper"]

#: The configuration of the paper reproduction (see docs/simulation.md for why).
PAPER_WALK_THETA12_0_RAD = 1.72
PAPER_WALK_STEP_ANGLE_RAD = 0.8
PAPER_WALK_FIXED_POINT = "pendulum"


def reproduce_paper(out_dir: str | Path, *, steps: int = 10) -> dict[str, Any]:
    """Simulate the paper's runs, write each as CSV + JSON, and draw Fig 6-11 and 14-17 from those CSVs.

    Runs: the PD stance (``stance_pd``), the passive stance with ``K_fix = 550``
    and the default ``theta12_0`` (``stance_passive``), and a ``steps``-step walk
    with the passive element (``walk_passive``: ``K_fix = 550``,
    ``theta12_0 = PAPER_WALK_THETA12_0_RAD``, nominal step angle
    ``PAPER_WALK_STEP_ANGLE_RAD``, the free pendulum's fixed point). Returns a
    JSON-able index: per run its status and files, and the figure paths.
    """

    out_dir = Path(out_dir)
    runs = {
        "stance_pd": (Scenario(), "pd", 1),
        "stance_passive": (Scenario(), "passive", 1),
        "walk_passive": (
            Scenario(
                controller={"theta12_0_rad": PAPER_WALK_THETA12_0_RAD, "K_fix_Nmprad": 550.0},
                walk={"step_angle_rad": PAPER_WALK_STEP_ANGLE_RAD, "fixed_point": PAPER_WALK_FIXED_POINT},
            ),
            "passive",
            steps,
        ),
    }
    index: dict[str, Any] = {"runs": {}, "figures": []}
    cols: dict[str, Cols] = {}
    l_m = Scenario().leg_params().l_m
    for name, (scenario, kind, n) in runs.items():
        traj = simulate_scenario(scenario, kind, n)
        csv_path, json_path = traj.write(out_dir, name)
        index["runs"][name] = {"status": traj.status, "success": traj.success, "message": traj.message,
                               "csv": str(csv_path), "json": str(json_path)}  # fmt: skip
        cols[name] = read_csv_columns(csv_path)  # the figures are drawn from the CSVs as written
    figs = paper_stance_figures(cols["stance_pd"], cols["stance_passive"], out_dir, l_m=l_m)
    figs += paper_walk_figures(cols["walk_passive"], out_dir, l_m=l_m)
    index["figures"] = [str(p) for p in figs]
    return index
