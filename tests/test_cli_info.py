"""The CLI's shell: version, help, and one-line errors with exit codes (run as a real process)."""

from __future__ import annotations

import subprocess
import sys

import afo_opt


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", "from afo_opt.cli import main; main()", *args], capture_output=True, text=True, timeout=120
    )


def test_version():
    r = run("--version")
    assert r.returncode == 0
    assert r.stdout.strip() == f"afo-opt {afo_opt.__version__}"


def test_help_lists_commands():
    r = run("--help")
    assert r.returncode == 0
    assert "info" in r.stdout


def test_info_shows_paper_gains(tmp_path):
    urdf = tmp_path / "leg.urdf"
    r = run("info", "--urdf", str(urdf))
    assert r.returncode == 0, r.stderr
    assert "125000" in r.stdout and "5000" in r.stdout
    assert urdf.read_text().startswith("<?xml")


def test_bad_problem_file_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[model]\nm0_kg = -1\n")
    r = run("info", "--problem", str(bad))
    assert r.returncode == 2
    assert r.stderr.strip() == f"error: {bad}: model.m0_kg: must be > 0, got -1.0"
    assert "Traceback" not in r.stderr


def test_unknown_option_is_exit_2_without_traceback():
    r = run("info", "--bogus")
    assert r.returncode == 2
    assert "No such option" in r.stderr and "Traceback" not in r.stderr


def test_unwritable_output_is_exit_2_before_any_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    r = run("info", "--urdf", str(blocker / "leg.urdf"))
    assert r.returncode == 2
    assert r.stderr.startswith("error: --urdf: ") and len(r.stderr.strip().splitlines()) == 1
