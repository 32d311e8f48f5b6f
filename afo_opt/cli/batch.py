"""``afo-opt batch``: run a problem file's sweep into one resumable CSV report."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ._app import EXIT_BAD_INPUT, EXIT_FAILED, app, console, err_console, fail


@app.command()
def batch(
    problem: Path = typer.Argument(..., metavar="FILE", help="Problem file (TOML), usually with a sweep section."),
    out: Path = typer.Option(..., "--out", "-o", help="Report directory (results.csv, summary.json); reruns resume."),
    workers: Optional[int] = typer.Option(
        None, "--workers", "-j", help="Local worker processes (default: CPU count; 0 = in this process)."
    ),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", help="Dask scheduler address (tcp://host:8786); default $AFO_OPT_DASK_SCHEDULER."
    ),
    job: Optional[str] = typer.Option(
        None, "--job", help="Override the file's job: simulate, plan, compare, statics, drop or package.module:function."
    ),
    retry_failed: bool = typer.Option(False, "--retry-failed", help="Rerun cases recorded as failed or error."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show a progress bar."),
) -> None:
    """Run every case of FILE's sweep (one CSV row per case); exit 1 if any case failed."""
    from ..batch import BatchError, StoreError, load_study, run_study
    from ..problem_file import ProblemFileError

    if workers is not None and workers < 0:
        fail(f"--workers: must be >= 0, got {workers}")
    try:
        # Every case is validated before anything is written (docs/batch.md).
        study = load_study(problem, job=job)
    except ProblemFileError as exc:
        fail(str(exc))

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
        TextColumn("{task.fields[last]}"), console=err_console, disable=not progress, transient=False,
    )  # fmt: skip
    task_id = bar.add_task(f"{study.name} ({study.job})", total=len(study.cases), last="")

    started = []

    def on_progress(done: int, total: int, result) -> None:
        if not started:  # only once the report and the scheduler are usable
            bar.start()
            started.append(True)
        last = "" if result is None else f"case {result.index}: {result.status}"
        bar.update(task_id, completed=done, last=last)

    try:
        run = run_study(
            study, out, workers=workers, scheduler=scheduler, progress=on_progress, retry_failed=retry_failed
        )
    except (StoreError, BatchError) as exc:
        fail(str(exc), EXIT_BAD_INPUT)
    finally:
        if started:
            bar.stop()
    c = run.counts
    console.print(
        f"{run.csv_path}: {run.n_cases} cases ({run.n_skipped} already done, {run.n_run} run): "
        f"{c.get('ok', 0)} ok, {c.get('failed', 0)} failed, {c.get('error', 0)} error",
        markup=False, highlight=False, soft_wrap=True,
    )  # fmt: skip
    if not run.success:
        fail(f"{c.get('failed', 0) + c.get('error', 0)} case(s) did not succeed; see status and message in {run.csv_path}",
             EXIT_FAILED)  # fmt: skip
