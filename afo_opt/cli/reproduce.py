"""``afo-opt reproduce``: regenerate the paper's figures (Fig 6-11, 14-17) as PNG, each beside its CSV."""

from __future__ import annotations

from pathlib import Path

import typer

from ._app import EXIT_FAILED, app, check_out_dir, console, fail


@app.command()
def reproduce(
    out: Path = typer.Option(Path("out/reproduce"), "--out", "-o", help="Output directory."),
    steps: int = typer.Option(10, "--steps", "-n", help="Steps of the walking run (Fig 14-17)."),
) -> None:
    """Simulate the paper's stances (with and without the passive element) and walk, and draw its figures."""
    if steps < 2:
        fail(f"--steps: a walk needs at least 2 steps, got {steps}")
    check_out_dir(out)
    from ..reproduce import reproduce_paper
    from ..results import write_json_atomic

    index = reproduce_paper(out, steps=steps)
    write_json_atomic(out / "index.json", index)
    for name, run in index["runs"].items():
        mark = "ok" if run["success"] else "FAILED"
        console.print(f"{name}: {mark} ({run['status']}): {run['message']}", markup=False, highlight=False, soft_wrap=True)
    console.print(f"wrote {len(index['figures'])} figures and their CSVs to {out}", markup=False, highlight=False, soft_wrap=True)
    failed = [n for n, r in index["runs"].items() if not r["success"]]
    if failed:
        fail(f"run(s) failed: {', '.join(failed)}", EXIT_FAILED)
