"""The Typer application and the helpers every command shares.

Commands live in one module each (``afo_opt/cli/<command>.py``) and only parse
options, call the library and print: no physics here.
"""

from __future__ import annotations

from pathlib import Path
from typing import NoReturn, Optional

import typer
from rich.console import Console

from .. import __version__

app = typer.Typer(
    name="afo-opt",
    help="Plan, control and compare walk assistance with a biarticular ankle-foot orthosis (Mono-Bi leg).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

console = Console()
err_console = Console(stderr=True, soft_wrap=True)

#: Exit codes: 1 = the computation failed (solver, simulation), 2 = bad input.
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


class CLIError(Exception):
    """An error to report as one line and exit with ``code``."""

    def __init__(self, message: str, code: int = EXIT_BAD_INPUT) -> None:
        super().__init__(message)
        self.code = code


def fail(message: str, code: int = EXIT_BAD_INPUT) -> NoReturn:
    """Stop the command with a one-line error and an exit code."""
    raise CLIError(message, code)


def check_out_dir(out: Path, option: str = "--out") -> None:
    """Make sure ``out`` is a directory we can write, before any work is done (else exit 2).

    It creates the (empty) directory; the outputs themselves are written
    atomically, only once there is something to write.
    """
    import os
    import tempfile

    if out.exists() and not out.is_dir():
        fail(f"{option}: {out} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        # Permission bits say nothing for root or on special file systems: try a real file.
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        fail(f"{option}: cannot write to {out}: {exc.strerror or exc}")
    if not os.access(out, os.W_OK):
        fail(f"{option}: cannot write to {out}")


def load_scenario(problem: Optional[Path]):
    """The scenario of ``--problem FILE``, or the built-in defaults (the paper's)."""
    from ..problem_file import ProblemFileError, Scenario, load_problem

    if problem is None:
        return Scenario()
    try:
        return load_problem(problem)
    except ProblemFileError as exc:
        fail(str(exc))


def _version(value: bool) -> None:
    if value:
        console.print(f"afo-opt {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version and exit."),
) -> None:
    """Plan, control and compare walk assistance with a biarticular ankle-foot orthosis."""
