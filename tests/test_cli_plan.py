"""``afo-opt plan`` end to end (subprocess: exit codes and files as a user sees them)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from afo_opt.planning import Plan

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    code = "from afo_opt.cli import main; main()"
    return subprocess.run([sys.executable, "-c", code, "plan", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_periodic_step_writes_plan_files(tmp_path):
    r = run("--speed", "1.0", "--intervals", "16", "--out", "res", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "res"
    for name in ("plan.json", "plan_mesh.csv", "plan_dense.csv", "plan.png"):
        assert (out / name).is_file(), name
    assert "Solve_Succeeded" in r.stdout and "step length" in r.stdout
    meta = json.loads((out / "plan.json").read_text())
    assert meta["success"] and meta["kind"] == "periodic-step" and meta["intervals"] == 16
    plan = Plan.load(out)
    assert plan.step_length_m == pytest.approx(plan.duration_s * 1.0, abs=1e-9)
    # The written plan is a valid plan for a tracker: --guess reads it back.
    r2 = run("--speed", "1.0", "--intervals", "16", "--guess", str(out), "--out", "res2", "--no-plots", cwd=tmp_path)
    assert r2.returncode == 0, r2.stderr
    assert not (tmp_path / "res2" / "plan.png").exists()


def test_infeasible_speed_is_exit_1_and_keeps_earlier_files(tmp_path):
    out = tmp_path / "keep"
    out.mkdir()
    (out / "plan.json").write_text("earlier results")
    r = run("--speed", "5", "--intervals", "10", "--out", str(out), cwd=tmp_path)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "planning failed: solver status" in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert (out / "plan.json").read_text() == "earlier results"
    assert sorted(p.name for p in out.iterdir()) == ["plan.json"]


def test_bad_input_is_exit_2(tmp_path):
    for args in (("--speed", "-1"), ("--kind", "hop"), ("--transcription", "euler"), ("--guess", "missing")):
        r = run(*args, "--out", "x", cwd=tmp_path)
        assert r.returncode == 2, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
        assert not (tmp_path / "x").exists()


def test_stance_problem_file_and_passive_codesign(tmp_path):
    r = run("--problem", str(ROOT / "problems" / "stance-1.0.toml"), "--out", "s", "--no-plots", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    p = Plan.load(tmp_path / "s")
    assert p.kind == "stance" and p.intervals == 50 and p.success
    assert p.objective == pytest.approx(4441.8885, rel=1e-6)
    r = run("--optimize-spring", "--intervals", "16", "--step-time", "0.6", "--out", "c", "--no-plots", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "c" / "plan.json").read_text())
    assert meta["spring"]["optimized"] and meta["duration_s"] == pytest.approx(0.6)
    assert "spring K_fix" in r.stdout


def test_output_that_cannot_be_a_directory_and_incomplete_plans(tmp_path):
    blocker = tmp_path / "taken"
    blocker.write_text("a file")
    r = run("--out", str(blocker), "--no-plots", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.strip() == f"error: --out: {blocker} exists and is not a directory"
    stub = tmp_path / "plan.json"
    stub.write_text('{"format": "afo-opt-plan/1"}')
    with pytest.raises(ValueError, match="not a complete plan"):
        Plan.load(stub)


def test_a_plan_without_plots_removes_the_stale_picture(tmp_path):
    assert run("--intervals", "10", "--out", "o", cwd=tmp_path).returncode == 0
    assert (tmp_path / "o" / "plan.png").is_file()
    assert run("--intervals", "12", "--out", "o", "--no-plots", cwd=tmp_path).returncode == 0
    assert not (tmp_path / "o" / "plan.png").exists()
