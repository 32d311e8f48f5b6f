"""Problem files: the shipped ones load, and every kind of bad file is one precise line."""

from __future__ import annotations

from pathlib import Path

import pytest

from afo_opt.params import LegParameters
from afo_opt.problem_file import ProblemFileError, Scenario, load_problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def test_paper_file_is_the_paper():
    sc = load_problem(PROBLEMS / "paper.toml")
    assert sc.leg_params() == LegParameters()
    assert (sc.start.theta1_rad, sc.start.theta2_rad) == (1.8, 0.4)
    assert sc.stance.speed_mps == 1.0 and sc.stance.omega_radps == 50.0
    assert sc.controller.K_fix_Nmprad == 550.0


@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.toml")), ids=lambda p: p.name)
def test_every_shipped_problem_file_loads(path):
    assert isinstance(load_problem(path), Scenario)


@pytest.mark.parametrize(
    "text, expected",
    [
        ("[model]\nm0_kg = -50.0\n", "model.m0_kg: must be > 0"),
        ("[model]\nlm_ref_m = 0.95\n", "model.lm_ref_m: must lie in (0, 0.8)"),
        ("[model]\nmass = 3\n", "model.mass: unknown key"),
        ("colour = 'red'\n", "colour: unknown key"),
        ("[stance]\nspeed_mps = 'fast'\n", "stance.speed_mps: Input should be a valid number"),
        ("[stance]\nspeed_mps = -1.0\n", "stance.speed_mps: walking speed must lie in (0, 5]"),
        ("[stance]\nomega_radps = 0\n", "stance.omega_radps: Input should be greater than 0"),
        ("[controller]\nkind = 'magic'\n", "controller.kind: Input should be"),
        ("[start]\ntheta2_rad = 0.0\n", "start.theta2_rad: knee angle must lie in (0, pi)"),
        ("[walk]\nsteps = 0\n", "walk.steps: Input should be greater than or equal to 1"),
        ("[model\n", "not valid TOML"),
        ("[stance]\nfloor_m = nan\n", "stance.floor_m: must be finite"),
        ("[stance]\nkick_out_alpha_rad = inf\n", "stance.kick_out_alpha_rad: must be finite"),
        ("[start]\ntheta1_rad = nan\n", "start.theta1_rad: must be a number, got nan"),
        ("[controller]\ntheta12_0_rad = inf\n", "controller.theta12_0_rad: must be finite"),
        ("[plan]\nw1 = inf\n", "plan.w1: must be finite"),
        ("[plan]\nhip_min_y_m = -inf\n", "plan.hip_min_y_m: must be finite"),
        ("[plan]\nend_leg_angle_rad = 1.1\nend_theta1_rad = 1.0\nend_theta2_rad = 0.4\nend_dtheta1_radps = 0.0\n"
         "end_dtheta12_radps = 0.0\n", "plan.end_leg_angle_rad: give an end leg angle or a full end state"),
    ],
)
def test_bad_files_give_one_line_naming_file_and_key(tmp_path, text, expected):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ProblemFileError) as info:
        load_problem(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: ")
    assert expected in msg
    assert "\n" not in msg


def test_missing_file(tmp_path):
    with pytest.raises(ProblemFileError, match="no such problem file"):
        load_problem(tmp_path / "nothing.toml")


def test_defaults_are_the_paper():
    sc = Scenario()
    assert sc.leg_params() == LegParameters()
    assert sc.controller.kind == "pd"
