"""The study's report on disk: one CSV row per finished case, always complete.

Layout of ``DIR``:

- ``results.csv``: header, then one row per finished case in sweep order:
  ``case_index, case_key, job, <swept keys...>, status, message,
  <metrics, sorted by name...>, wall_time_s``. It is only ever replaced
  atomically (:func:`afo_opt.results.write_text_atomic`: temporary file,
  fsync, rename), so at any instant, even after ``kill -9``, it holds a
  parseable header and only complete rows.
- ``.results.journal.jsonl``: every finished row is appended here (one JSON
  line, fsynced) the moment it arrives, so a kill loses at most the cases in
  flight. ``results.csv`` is rewritten from memory at most every
  :data:`FLUSH_INTERVAL_S` (and at the end), which keeps a study of many fast
  cases from rewriting its whole CSV per case. A rerun replays the journal
  (a torn last line from a kill is ignored), rewrites the CSV and empties it;
  the journal is removed when a run ends.
- ``summary.json``: counts per status, written at the end of each run.
- ``.afo-batch.lock``: an advisory lock so two runs cannot write one report.

Rerunning skips the cases whose key is already in ``results.csv`` (cells are
kept as the exact strings on disk, so a resumed report is byte-identical to
an uninterrupted one). Every column except ``wall_time_s`` is a pure function
of the case inputs.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..results import write_json_atomic, write_text_atomic
from .sweep import Study

__all__ = ["RESULTS_CSV", "SUMMARY_JSON", "STATUSES", "CaseResult", "ReportStore", "StoreError", "format_cell"]

RESULTS_CSV = "results.csv"
SUMMARY_JSON = "summary.json"
LOCK_FILE = ".afo-batch.lock"
JOURNAL = ".results.journal.jsonl"
#: Longest time results.csv lags the journal during a run, in seconds.
FLUSH_INTERVAL_S = 0.5
#: ok = the job succeeded; failed = it ran and reported failure; error = it raised.
STATUSES = ("ok", "failed", "error")
_MESSAGE_MAX = 500


class StoreError(RuntimeError):
    """The output directory cannot hold this study's report (one line)."""


@dataclass(frozen=True)
class CaseResult:
    """What one case produced (the worker's return value)."""

    index: int
    key: str
    status: str
    message: str = ""
    metrics: dict[str, Any] = field(default_factory=dict)
    wall_time_s: float = math.nan


def format_cell(x: Any) -> str:
    """One CSV cell: floats by ``repr`` (exact round trip), lists as JSON, None empty."""
    if x is None:
        return ""
    if type(x).__module__ == "numpy" and hasattr(x, "item"):  # np.float64 subclasses float
        x = x.item()
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if math.isfinite(x):
            return repr(x)
        return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, (list, tuple)):
        return json.dumps([float(v) if isinstance(v, float) else v for v in x])
    return str(x)


def _one_line(msg: str) -> str:
    msg = " ".join(str(msg).split())
    return msg if len(msg) <= _MESSAGE_MAX else msg[: _MESSAGE_MAX - 3] + "..."


class ReportStore:
    """The rows of one study in ``out_dir/results.csv``; use as a context manager (locks)."""

    def __init__(self, out_dir: str | Path, study: Study) -> None:
        self.out_dir = Path(out_dir)
        self.study = study
        self.csv_path = self.out_dir / RESULTS_CSV
        self.head = ["case_index", "case_key", "job", *study.sweep_keys, "status", "message"]
        self.rows: dict[str, dict[str, str]] = {}
        self._index = {c.key: c.index for c in study.cases}
        self._lock_fh: Any = None
        self._journal_fh: Any = None
        self._last_flush = -math.inf
        self.journal_path = self.out_dir / JOURNAL

    # -- locking ---------------------------------------------------------
    def __enter__(self) -> "ReportStore":
        import fcntl

        if self.out_dir.exists() and not self.out_dir.is_dir():
            raise StoreError(f"--out: {self.out_dir} exists and is not a directory")
        self.out_dir.mkdir(parents=True, exist_ok=True)
        fh = open(self.out_dir / LOCK_FILE, "a+")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise StoreError(f"{self.out_dir}: another afo-opt batch is writing this directory") from None
        self._lock_fh = fh
        try:
            self.load()
            if self.journal_path.exists():  # a killed run: make its rows part of the CSV
                self.flush(force=True)
            self._journal_fh = open(self.journal_path, "a", encoding="utf-8")
            self._truncate_journal()
        except BaseException:
            self._release()
            raise
        return self

    def __exit__(self, *exc: Any) -> None:
        try:
            if self._journal_fh is not None:
                self.flush(force=True)  # also on an exception: every kept row is complete
                self._journal_fh.close()
                self._journal_fh = None
                self.journal_path.unlink(missing_ok=True)
        finally:
            self._release()

    def _release(self) -> None:
        if self._journal_fh is not None:
            self._journal_fh.close()
            self._journal_fh = None
        if self._lock_fh is not None:
            self._lock_fh.close()  # closing releases the flock
            self._lock_fh = None

    def _truncate_journal(self) -> None:
        self._journal_fh.truncate(0)
        self._journal_fh.flush()
        os.fsync(self._journal_fh.fileno())

    # -- reading ---------------------------------------------------------
    def load(self) -> None:
        """Read the rows already on disk (CSV, then journal); refuse a report of another study."""
        self._load_csv()
        self._load_journal()

    def _keep(self, row: dict[str, str], where: str) -> None:
        key = row.get("case_key", "")
        if key not in self._index:
            raise StoreError(f"{where}: case {key} is not in this study (problem file changed?); use another --out")
        row["case_index"] = str(self._index[key])  # the sweep order may have changed
        self.rows[key] = {k: v for k, v in row.items() if v != "" or k in self.head}

    def _load_journal(self) -> None:
        if not self.journal_path.exists():
            return
        try:
            lines = self.journal_path.read_text(encoding="utf-8").split("\n")
        except (OSError, UnicodeDecodeError) as exc:
            raise StoreError(f"{self.journal_path}: cannot read: {exc}") from None
        for lineno, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line torn by a kill: its case was in flight, it will run again
            if not isinstance(row, dict) or any(not isinstance(v, str) for v in row.values()):
                continue
            if [k for k in self.head if k not in row] or "wall_time_s" not in row:
                raise StoreError(f"{self.journal_path}: line {lineno}: written by a different study; use another --out")
            self._keep(row, f"{self.journal_path}: line {lineno}")

    def _load_csv(self) -> None:
        if not self.csv_path.exists():
            return
        try:
            with open(self.csv_path, newline="", encoding="utf-8") as fh:
                table = list(csv.reader(fh))
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise StoreError(f"{self.csv_path}: cannot read the existing report: {exc}") from None
        if not table:
            raise StoreError(f"{self.csv_path}: existing report is empty; move it away or use another --out")
        header = table[0]
        n = len(self.head)
        if header[:n] != self.head or not header or header[-1] != "wall_time_s":
            raise StoreError(
                f"{self.csv_path}: written by a different study (columns {header[:n]} differ from {self.head}); "
                "use another --out"
            )
        for lineno, cells in enumerate(table[1:], start=2):
            if len(cells) != len(header):
                raise StoreError(f"{self.csv_path}: line {lineno}: {len(cells)} cells, header has {len(header)}")
            self._keep(dict(zip(header, cells)), f"{self.csv_path}: line {lineno}")

    def done_keys(self, retry_failed: bool = False) -> set[str]:
        """Keys of the cases to skip (all recorded ones; only ``ok`` ones with ``retry_failed``)."""
        if not retry_failed:
            return set(self.rows)
        return {k for k, r in self.rows.items() if r.get("status") == "ok"}

    # -- writing ---------------------------------------------------------
    def add(self, result: CaseResult) -> None:
        """Keep one finished case and journal it durably (:meth:`flush` writes the CSV)."""
        case = self.study.cases[result.index]
        if case.key != result.key:
            raise ValueError(f"case {result.index}: key {result.key} does not match the study ({case.key})")
        if result.status not in STATUSES:
            raise ValueError(f"case {result.index}: unknown status {result.status!r}")
        row = {
            "case_index": str(case.index),
            "case_key": case.key,
            "job": case.job,
            **{k: format_cell(v) for k, v in case.inputs.items()},
            "status": result.status,
            "message": _one_line(result.message),
        }
        for name, value in result.metrics.items():
            if name in row or name == "wall_time_s":
                raise ValueError(f"case {result.index}: metric name {name!r} clashes with a report column")
            row[name] = format_cell(value)
        row["wall_time_s"] = format_cell(float(result.wall_time_s))
        self.rows[case.key] = row
        if self._journal_fh is not None:
            self._journal_fh.write(json.dumps(row, separators=(",", ":")) + "\n")
            self._journal_fh.flush()
            os.fsync(self._journal_fh.fileno())

    def columns(self) -> list[str]:
        metrics = sorted({k for r in self.rows.values() for k in r} - set(self.head) - {"wall_time_s"})
        return [*self.head, *metrics, "wall_time_s"]

    def render(self) -> str:
        cols = self.columns()
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(cols)
        for row in sorted(self.rows.values(), key=lambda r: int(r["case_index"])):
            writer.writerow([row.get(c, "") for c in cols])
        return buf.getvalue()

    def flush(self, force: bool = False) -> Path:
        """Rewrite ``results.csv`` atomically with every row kept so far.

        Without ``force`` only if :data:`FLUSH_INTERVAL_S` has passed since the
        last rewrite (the journal holds the rows meanwhile). Empties the journal.
        """
        import time

        now = time.monotonic()
        if force or now - self._last_flush >= FLUSH_INTERVAL_S:
            write_text_atomic(self.csv_path, self.render())
            self._last_flush = now
            if self._journal_fh is not None:
                self._truncate_journal()  # after the rename: a kill in between only duplicates rows
        return self.csv_path

    def counts(self) -> dict[str, int]:
        out = {s: 0 for s in STATUSES}
        for r in self.rows.values():
            out[r["status"]] = out.get(r["status"], 0) + 1
        return out

    def write_summary(self) -> Path:
        counts = self.counts()
        return write_json_atomic(
            self.out_dir / SUMMARY_JSON,
            {
                "study": self.study.name,
                "problem_file": os.path.basename(self.study.source),
                "job": self.study.job,
                "study_key": self.study.key,
                "sweep_mode": self.study.mode,
                "sweep_keys": list(self.study.sweep_keys),
                "n_cases": len(self.study.cases),
                "n_recorded": len(self.rows),
                "complete": len(self.rows) == len(self.study.cases),
                "counts": counts,
                "results_csv": RESULTS_CSV,
                "note": "all columns of results.csv except wall_time_s are reproducible",
            },
        )
