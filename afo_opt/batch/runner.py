"""Run a study's cases in parallel: local worker processes or a Dask cluster.

Local (default): a pool of ``workers`` processes started with the ``spawn``
context (Pinocchio and CasADi objects do not survive ``fork`` reliably), so
every worker imports the library afresh and builds its own models. Each case
is independent: a case that raises, or even kills its worker process, is
recorded as a row with status ``error`` and the run goes on (a dead pool is
replaced). ``workers=0`` runs the cases in this process, one after the other.

Dask: with ``scheduler="tcp://host:8786"`` (or the ``AFO_OPT_DASK_SCHEDULER``
environment variable) the same cases are submitted to a Dask distributed
cluster through a ``distributed.Client``; the workers need afo-opt installed
(``pip install afo-opt[dask]``), see ``docs/batch.md``.

Either way the parent process alone writes the report (:class:`ReportStore`),
after each finished case, and only a bounded number of cases are in flight at
once (``2 * workers`` locally), so a killed run loses at most those.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any, Callable, Iterator

from .store import CaseResult, ReportStore
from .sweep import Case, Study

__all__ = ["ENV_SCHEDULER", "BatchError", "StudyRun", "run_case", "run_study", "default_workers"]

#: Environment variable naming a Dask scheduler when --scheduler is not given.
ENV_SCHEDULER = "AFO_OPT_DASK_SCHEDULER"

Progress = Callable[[int, int, CaseResult | None], None]


class BatchError(RuntimeError):
    """The batch cannot run (bad option, unreachable scheduler); one line."""


@dataclass(frozen=True)
class StudyRun:
    """What one call of :func:`run_study` did.

    Attributes:
        csv_path: The report.
        n_cases: Cases in the study.
        n_skipped: Cases already in the report (not rerun).
        n_run: Cases run now.
        counts: Rows per status (``ok``, ``failed``, ``error``) in the whole report.
        elapsed_s: Wall time of this call.
    """

    csv_path: Path
    n_cases: int
    n_skipped: int
    n_run: int
    counts: dict[str, int]
    elapsed_s: float

    @property
    def success(self) -> bool:
        """Every case of the study is recorded with status ``ok``."""
        return self.counts.get("ok", 0) == self.n_cases


def _task(case: Case) -> dict[str, Any]:
    return {"index": case.index, "key": case.key, "job": case.job, "data": case.data}


def run_case(task: dict[str, Any]) -> CaseResult:
    """Run one case (inside a worker): validate, run its job, time it; never raises."""
    from ..problem_file import parse_problem
    from .jobs import get_job

    t0 = time.perf_counter()
    index, key = int(task["index"]), str(task["key"])
    try:
        scenario = parse_problem(task["data"], f"case {index}")
        out = dict(get_job(task["job"])(scenario))
        success = bool(out.pop("success", True))
        message = str(out.pop("message", ""))
        for name, value in out.items():
            if isinstance(value, (list, tuple, dict)) or (hasattr(value, "shape") and getattr(value, "shape", ()) != ()):
                raise TypeError(f"metric {name!r} is not a scalar")
        status = "ok" if success else "failed"
        metrics = out
    except Exception as exc:  # a failing case is a row, not the end of the study
        status, message, metrics = "error", f"{type(exc).__name__}: {exc}", {}
    return CaseResult(index, key, status, message, metrics, time.perf_counter() - t0)


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


def _exit_with_parent(parent_pid: int) -> None:
    """Worker initializer: leave when the parent dies (even by ``kill -9``), not linger as an orphan."""
    import threading

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="afo-parent-watch", daemon=True).start()


def _run_inline(tasks: list[dict[str, Any]]) -> Iterator[list[CaseResult]]:
    for t in tasks:
        yield [run_case(t)]


def _run_local(tasks: list[dict[str, Any]], workers: int) -> Iterator[list[CaseResult]]:
    """Cases on a pool of spawned processes, at most ``2 * workers`` in flight.

    A case that kills its worker breaks the whole pool, and the pool cannot say
    which case did it: every case then in flight becomes a suspect and is rerun
    alone in a fresh pool, so the culprit alone gets an ``error`` row and the
    innocent cases their normal results.
    """
    ctx = get_context("spawn")

    def new_pool() -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=_exit_with_parent, initargs=(os.getpid(),)
        )

    pending = list(reversed(tasks))
    suspects: list[dict[str, Any]] = []
    window = 2 * workers
    pool = new_pool()
    inflight: dict[Future, dict[str, Any]] = {}
    alone = False  # the case in flight runs by itself (a suspect)

    def submit(queue: list[dict[str, Any]]) -> bool:
        nonlocal pool
        t = queue.pop()
        try:
            inflight[pool.submit(run_case, t)] = t
            return True
        except BrokenProcessPool:  # broke since the last wait: its futures will say so
            queue.append(t)
            if not inflight:
                pool.shutdown(wait=True, cancel_futures=True)  # its processes are gone or going
                pool = new_pool()
            return False

    try:
        while pending or suspects or inflight:
            if suspects:
                if not inflight and submit(suspects):
                    alone = True
            else:
                while pending and len(inflight) < window and submit(pending):
                    alone = False
            if not inflight:
                continue
            done, _ = wait(inflight, return_when=FIRST_COMPLETED)
            batch: list[CaseResult] = []
            crashed: list[dict[str, Any]] = []
            for fut in done:
                t = inflight.pop(fut)
                try:
                    batch.append(fut.result())
                except BrokenProcessPool:
                    crashed.append(t)
                except Exception as exc:  # e.g. an unpicklable result
                    batch.append(CaseResult(t["index"], t["key"], "error", f"{type(exc).__name__}: {exc}"))
            if crashed:
                if alone and len(crashed) == 1 and not inflight:
                    t = crashed[0]
                    msg = "worker process died while running this case alone (crash in native code or exit?)"
                    batch.append(CaseResult(t["index"], t["key"], "error", msg))
                else:
                    suspects.extend(crashed + list(inflight.values()))
                    suspects.sort(key=lambda t: -t["index"])  # rerun in sweep order
                inflight.clear()
                pool.shutdown(wait=True, cancel_futures=True)  # its processes are gone or going
                pool = new_pool()
            if batch:
                yield batch
    except BaseException:  # interrupted: do not wait for cases that will not be recorded
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    # Normal end: every future is done; waiting lets the workers exit cleanly (a
    # non-waiting shutdown at interpreter exit can race on the pool's wake-up pipe).
    pool.shutdown(wait=True)


def _connect(scheduler: str) -> Any:
    try:
        from distributed import Client
    except ImportError:
        raise BatchError("--scheduler needs Dask: pip install 'afo-opt[dask]'") from None
    try:
        return Client(scheduler, timeout="10s", set_as_default=False)
    except Exception as exc:
        raise BatchError(f"cannot reach the Dask scheduler at {scheduler}: {type(exc).__name__}: {exc}") from None


def _run_dask(tasks: list[dict[str, Any]], client: Any, window: int | None) -> Iterator[list[CaseResult]]:
    """Cases on a Dask cluster; the client is closed by :func:`run_study` (releasing any future left)."""
    from distributed import as_completed

    if window is None:
        window = 2 * (sum(client.nthreads().values()) or 1)
    pending = list(reversed(tasks))
    keyed: dict[str, dict[str, Any]] = {}

    def submit(t: dict[str, Any]):
        # pure=False: a rerun must run again, not reuse a cached result.
        fut = client.submit(run_case, t, key=f"afo-case-{t['key']}-{t['index']}", pure=False)
        keyed[fut.key] = t
        return fut

    futures = as_completed([submit(pending.pop()) for _ in range(min(window, len(pending)))], loop=client.loop)
    for fut in futures:
        t = keyed.pop(fut.key)
        try:
            res = fut.result()
        except Exception as exc:  # the worker died or lost the task
            res = CaseResult(t["index"], t["key"], "error", f"dask: {type(exc).__name__}: {exc}")
        fut.release()
        if pending:
            futures.add(submit(pending.pop()))
        yield [res]


def run_study(
    study: Study,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
    retry_failed: bool = False,
) -> StudyRun:
    """Run the cases of ``study`` not yet in ``out_dir/results.csv`` and record them.

    Args:
        study: Validated cases (:func:`afo_opt.batch.sweep.load_study`).
        out_dir: The report's directory (created; an earlier report of the same
            study is resumed, one of another study refused).
        workers: Local worker processes (default: CPU count, at most the
            number of cases to run); 0 runs in this process. With a scheduler,
            the number of cases in flight is ``2 * workers`` (default twice the
            cluster's threads).
        scheduler: Address of a Dask scheduler (default ``$AFO_OPT_DASK_SCHEDULER``).
        progress: Called as ``progress(done, total, result_or_None)`` at the start
            and after each case.
        retry_failed: Rerun the cases recorded as ``failed`` or ``error``.

    Raises:
        StoreError, BatchError: the report or the scheduler cannot be used.
    """
    t0 = time.perf_counter()
    if workers is not None and workers < 0:
        raise BatchError(f"--workers: must be >= 0, got {workers}")
    scheduler = scheduler or os.environ.get(ENV_SCHEDULER) or None
    # Connect first: an unreachable scheduler must leave nothing behind, not even DIR.
    client = _connect(scheduler) if scheduler else None
    try:
        return _run(study, out_dir, workers, client, progress, retry_failed, t0)
    finally:
        if client is not None:
            client.close()


def _run(
    study: Study, out_dir: str | Path, workers: int | None, client: Any, progress: Progress | None,
    retry_failed: bool, t0: float,
) -> StudyRun:  # fmt: skip
    total = len(study.cases)
    with ReportStore(out_dir, study) as store:
        skip = store.done_keys(retry_failed)
        tasks = [_task(c) for c in study.cases if c.key not in skip]
        n_skipped = total - len(tasks)
        done = n_skipped
        if progress:
            progress(done, total, None)
        if tasks:
            if client is not None:
                results = _run_dask(tasks, client, None if workers is None else 2 * max(workers, 1))
            else:
                n = min(default_workers() if workers is None else workers, len(tasks))
                results = _run_inline(tasks) if n == 0 else _run_local(tasks, n)
            for batch in results:
                for res in batch:
                    store.add(res)
                store.flush()  # rows are journaled at once; the CSV is rewritten at most every 0.5 s
                for res in batch:
                    done += 1
                    if progress:
                        progress(done, total, res)
        elif not store.csv_path.exists():
            store.flush(force=True)
        store.write_summary()
        return StudyRun(store.csv_path, total, n_skipped, len(tasks), store.counts(), time.perf_counter() - t0)
