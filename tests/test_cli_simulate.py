"""`afo-opt simulate` and `afo-opt reproduce` through the console entry point (exit codes, files)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from afo_opt.results import TIME_SERIES_COLUMNS, read_csv_columns


def _run(*args, cwd):
    return subprocess.run([sys.executable, "-c", "from afo_opt.cli import main; main()", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=240)  # fmt: skip


def test_simulate_pd_stance_writes_csv_json_and_plots(tmp_path):
    r = _run("simulate", "--controller", "pd", "--steps", "1", "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    cols = read_csv_columns(tmp_path / "o" / "trajectory.csv")
    assert all(k in cols for k in TIME_SERIES_COLUMNS)
    summary = json.loads((tmp_path / "o" / "trajectory.json").read_text())
    assert summary["success"] and summary["status"] == "kicked_out"
    assert len(list((tmp_path / "o").glob("trajectory_*.png"))) == 6
    assert "kicked_out" in r.stdout


def test_simulate_walk_with_options(tmp_path):
    # The passive walk's foot placement of the paper reproduction (docs/simulation.md).
    problem = tmp_path / "walk.toml"
    problem.write_text('[walk]\nfixed_point = "pendulum"\nstep_angle_rad = 0.8\n')
    r = _run("simulate", "-c", "passive", "--steps", "3", "--kfix", "550", "--theta12-0", "1.72", "--omega", "50",
             "--control-rate", "500", "--torque-limit", "400", "--problem", str(problem), "--out", str(tmp_path),
             "--no-plots", cwd=tmp_path)  # fmt: skip
    summary = json.loads((tmp_path / "trajectory.json").read_text())
    assert r.returncode == 0 and summary["success"], r.stderr
    assert summary["n_steps"] == 3 and summary["counters"]["leg_changes"] == 2
    assert summary["meta"]["control_rate_Hz"] == 500.0 and summary["meta"]["torque_limit_Nm"] == 400.0
    cols = read_csv_columns(tmp_path / "trajectory.csv")
    assert np.max(np.abs(cols["tau1_Nm"])) <= 400.0
    assert np.all(cols["tau12_Nm"] == 550.0 * (1.72 - cols["theta12_rad"]))


def test_failed_run_keeps_its_data_and_exits_1(tmp_path):
    r = _run("simulate", "-c", "passive", "--theta12-0", "1.6", "--steps", "3", "--out", str(tmp_path), "--no-plots",
             cwd=tmp_path)  # fmt: skip
    assert r.returncode == 1
    assert r.stderr.strip().count("\n") == 0 and "leg change" in r.stderr and "Traceback" not in r.stderr
    summary = json.loads((tmp_path / "trajectory.json").read_text())
    assert summary["success"] is False and summary["status"] == "leg_change_failed"
    assert len(read_csv_columns(tmp_path / "trajectory.csv")["t_s"]) > 100


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--controller", "nope"], "controller"),
        (["--speed", "-1"], "speed"),
        (["--steps", "0"], "--steps"),
        (["--kfix", "-5"], "K_fix"),
        (["--omega", "nan"], "--omega"),
        (["--problem", "missing.toml"], "missing.toml"),
    ],
)
def test_bad_options_one_line_exit_2_no_files(tmp_path, args, needle):
    r = _run("simulate", *args, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert needle in r.stderr and r.stderr.strip().count("\n") == 0 and "Traceback" not in r.stderr
    assert not (tmp_path / "o").exists()


def test_reproduce_writes_every_figure_beside_its_csv(tmp_path):
    r = _run("reproduce", "--out", str(tmp_path), "--steps", "4", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    names = {p.name for p in tmp_path.iterdir()}
    for fig in ("fig06_stick", "fig07_joint_angles", "fig08_leg_length", "fig09_v_lx", "fig10_v_ly",
                "fig11_leg_forces", "fig14_leg_length", "fig15_joint_angles", "fig16_velocities",
                "fig17_forces_torques"):  # fmt: skip
        assert f"{fig}.png" in names
    for run in ("stance_pd", "stance_passive", "walk_passive"):
        assert f"{run}.csv" in names and f"{run}.json" in names
    index = json.loads((tmp_path / "index.json").read_text())
    assert all(r["success"] for r in index["runs"].values())
