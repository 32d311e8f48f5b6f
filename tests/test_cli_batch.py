"""``afo-opt batch`` as a real process: reports, exit codes, bad files, kill -9 and resume, Dask."""

from __future__ import annotations

import csv
import io
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

CMD = [sys.executable, "-c", "from afo_opt.cli import main; main()"]


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([*CMD, *args], capture_output=True, text=True, timeout=timeout)


def rows_of(path: Path) -> list[list[str]]:
    return list(csv.reader(io.StringIO(path.read_text())))


def without_wall_time(path: Path) -> list[list[str]]:
    rows = rows_of(path)
    assert rows[0][-1] == "wall_time_s"
    return [r[:-1] for r in rows]


STATICS = """
name = "gains"
[sweep]
"stance.omega_radps" = [20.0, 50.0]
"model.m0_kg" = { start = 40.0, stop = 60.0, num = 3 }
"""


def test_batch_writes_one_row_per_case(tmp_path):
    f = tmp_path / "gains.toml"
    f.write_text(STATICS)
    r = run("batch", str(f), "--out", str(tmp_path / "out"), "--job", "statics", "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert "6 cases (0 already done, 6 run): 6 ok, 0 failed, 0 error" in r.stdout
    rows = list(csv.DictReader(open(tmp_path / "out" / "results.csv")))
    assert [(r["stance.omega_radps"], r["model.m0_kg"]) for r in rows] == [
        ("20.0", "40.0"), ("20.0", "50.0"), ("20.0", "60.0"), ("50.0", "40.0"), ("50.0", "50.0"), ("50.0", "60.0")
    ]  # fmt: skip
    for row in rows:  # eq 16: Kp = m0 omega^2
        assert float(row["Kp_Npm"]) == float(row["model.m0_kg"]) * float(row["stance.omega_radps"]) ** 2
    assert (tmp_path / "out" / "summary.json").exists()
    again = run("batch", str(f), "--out", str(tmp_path / "out"), "--job", "statics")
    assert again.returncode == 0 and "(6 already done, 0 run)" in again.stdout


def test_failed_cases_exit_1_with_the_report_written(tmp_path):
    f = tmp_path / "short.toml"
    f.write_text('[sweep]\n"stance.max_duration_s" = [3.0, 0.02]\n')
    r = run("batch", str(f), "--out", str(tmp_path / "out"), "--workers", "0", "--no-progress")
    assert r.returncode == 1
    assert r.stderr.strip().splitlines()[-1].startswith("error: 1 case(s) did not succeed")
    rows = list(csv.DictReader(open(tmp_path / "out" / "results.csv")))
    assert [row["status"] for row in rows] == ["ok", "failed"] and rows[1]["run_status"] == "max_duration"


BAD = [
    ("[stance]\nsped_mps = 1.0\n", "stance.sped_mps: unknown key"),
    ('[stance]\nspeed_mps = "fast"\n', "stance.speed_mps: Input should be a valid number"),
    ("[stance]\nspeed_mps = 9.0\n", "stance.speed_mps: walking speed must lie in (0, 5] m/s, got 9.0"),
    ("[model]\nm0_kg = -50.0\n", "model.m0_kg: must be > 0, got -50.0"),
    ('[sweep]\n"model.lm_ref_m" = [0.78, 0.81]\n', "sweep.model.lm_ref_m = 0.81 (case 1): model.lm_ref_m: must lie in (0, 0.8) m"),
    ("[sweep]\n", "sweep: empty sweep"),
    ('[sweep]\n"stance.speed_mps" = []\n', "sweep.stance.speed_mps: empty list of values"),
    ('job = "dance"\n', "job: Input should be 'simulate', 'plan' or 'compare'"),
    ("[stance\n", "not valid TOML"),
]  # fmt: skip


@pytest.mark.parametrize("text,reason", BAD)
def test_bad_problem_file_one_line_exit_2_nothing_written(tmp_path, text, reason):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "out"
    r = run("batch", str(f), "--out", str(out))
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {f}: "), r.stderr
    assert reason in lines[0]
    assert not out.exists()


def test_missing_file_and_bad_options_exit_2(tmp_path):
    r = run("batch", str(tmp_path / "none.toml"), "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and r.stderr.strip() == f"error: {tmp_path / 'none.toml'}: no such problem file"
    f = tmp_path / "ok.toml"
    f.write_text(STATICS)
    r = run("batch", str(f), "--out", str(tmp_path / "out"), "--workers", "-1")
    assert r.returncode == 2 and r.stderr.strip() == "error: --workers: must be >= 0, got -1"
    assert not (tmp_path / "out").exists()
    (tmp_path / "file").write_text("mine")
    r = run("batch", str(f), "--out", str(tmp_path / "file"), "--job", "statics")
    assert r.returncode == 2 and r.stderr.strip() == f"error: --out: {tmp_path / 'file'} exists and is not a directory"
    assert (tmp_path / "file").read_text() == "mine"


def test_report_of_another_study_is_refused_and_kept(tmp_path):
    f = tmp_path / "a.toml"
    f.write_text(STATICS)
    out = tmp_path / "out"
    assert run("batch", str(f), "--out", str(out), "--job", "statics", "-j", "0").returncode == 0
    before = (out / "results.csv").read_bytes()
    g = tmp_path / "b.toml"
    g.write_text('[sweep]\n"stance.omega_radps" = [30.0]\n"model.m0_kg" = [45.0]\n')
    r = run("batch", str(g), "--out", str(out), "--job", "statics")
    assert r.returncode == 2 and "is not in this study" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert (out / "results.csv").read_bytes() == before


# Passive drops of 25 simulated seconds: ~0.4 s of work per case, so a run can be killed midway.
SLOW = """
name = "slow-drops"
[stance]
max_duration_s = 25.0
[sweep]
"controller.theta12_0_rad" = { start = 1.6, stop = 2.6, num = 10 }
"""


def test_kill_9_loses_only_cases_in_flight_and_rerun_completes_identically(tmp_path):
    f = tmp_path / "slow.toml"
    f.write_text(SLOW)
    ref, out = tmp_path / "ref", tmp_path / "out"
    args = ["batch", str(f), "--job", "drop", "--workers", "2", "--no-progress"]
    first = run(*args, "--out", str(ref))
    assert first.returncode == 0, first.stderr
    proc = subprocess.Popen([*CMD, *args, "--out", str(out)], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            p = out / "results.csv"
            if p.exists() and len(rows_of(p)) >= 3:  # header and at least two finished cases
                break
            time.sleep(0.02)
        children = psutil.Process(proc.pid).children(recursive=True)
        os.kill(proc.pid, signal.SIGKILL)  # the CLI process only, as a crash would
        proc.wait(timeout=30)
        _, alive = psutil.wait_procs(children, timeout=15)
        assert not alive, "worker processes outlive a killed parent"
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # the orphaned workers of the process we started
        except ProcessLookupError:
            pass
    rows = rows_of(out / "results.csv")  # parses: always written whole
    header, body = rows[0], rows[1:]
    assert 2 <= len(body) < 10, "the kill should land mid-run"
    assert all(len(r) == len(header) and r[header.index("status")] == "ok" for r in body)
    ref_rows = {r[1]: r for r in without_wall_time(ref / "results.csv")[1:]}
    assert all(r[:-1] == ref_rows[r[1]] for r in body)  # complete rows, the same numbers
    r = run(*args, "--out", str(out))
    assert r.returncode == 0, (r.stdout, r.stderr)
    # Done = the CSV's rows plus those only journaled when the kill came (the CSV may lag 0.5 s).
    done, ran = map(int, re.search(r"\((\d+) already done, (\d+) run\)", r.stdout).groups())
    assert len(body) <= done < 10 and done + ran == 10
    assert without_wall_time(out / "results.csv") == without_wall_time(ref / "results.csv")


def test_scheduler_option_runs_on_a_dask_cluster(tmp_path):
    from distributed import LocalCluster

    f = tmp_path / "gains.toml"
    f.write_text(STATICS)
    assert run("batch", str(f), "--out", str(tmp_path / "ref"), "--job", "statics", "-j", "0").returncode == 0
    # Workers are threads of this test process, reached over TCP on loopback.
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp", host="127.0.0.1",
                      dashboard_address=None) as cluster:  # fmt: skip
        addr = cluster.scheduler_address
        assert addr.startswith("tcp://127.0.0.1:")
        r = run("batch", str(f), "--out", str(tmp_path / "dask"), "--job", "statics", "--scheduler", addr)
    assert r.returncode == 0, r.stderr
    assert without_wall_time(tmp_path / "dask" / "results.csv") == without_wall_time(tmp_path / "ref" / "results.csv")
