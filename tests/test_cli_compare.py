"""`afo-opt compare` as a user runs it: files, table, exit codes, bad options."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

from afo_opt.cli.compare import default_scenario
from afo_opt.problem_file import load_problem


def run(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", "from afo_opt.cli import main; main()", "compare", *args],
        capture_output=True, text=True, timeout=600, cwd=cwd,
    )  # fmt: skip


def test_compare_writes_table_and_files(tmp_path):
    out = tmp_path / "cmp"
    r = run("--steps", "2", "--controllers", "qp,pd,passive", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "qp" in r.stdout and "passive" in r.stdout
    rows = list(csv.DictReader(open(out / "compare.csv")))
    assert [row["variant"] for row in rows] == ["qp", "pd", "passive"]
    assert all(row["steps"] == "2" for row in rows)
    for name in ("qp.csv", "pd.json", "compare.json", "compare_v_ly.png", "compare_hip_path.png"):
        assert (out / name).is_file()


def test_a_falling_variant_still_exits_0(tmp_path):
    r = run("--steps", "1", "--controllers", "pd", "--torque-limit", "100", "--no-plots", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    row = next(csv.DictReader(open(tmp_path / "compare.csv")))
    assert row["success"] == "0" and row["status"] != "completed"
    assert "pd fell" in r.stdout


def test_bad_options_are_one_line_and_write_nothing(tmp_path):
    out = tmp_path / "nothing"
    for args, expected in (
        (("--controllers", "pd,lqr"), "--controllers: unknown variant 'lqr'"),
        (("--speed", "-1"), "stance.speed_mps: walking speed must lie in (0, 5]"),
        (("--steps", "0"), "--steps: must be >= 1"),
        (("--plan", str(tmp_path / "missing.json")), "--plan:"),
        (("--problem", str(tmp_path / "missing.toml")), "no such problem file"),
    ):
        r = run(*args, "--out", str(out))
        assert r.returncode == 2, (args, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and expected in lines[0], (args, r.stderr)
        assert not out.exists()


def test_built_in_default_is_the_shipped_problem_file():
    shipped = load_problem(Path(__file__).resolve().parents[1] / "problems" / "compare.toml")
    assert default_scenario() == shipped
