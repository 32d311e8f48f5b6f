"""Command-line interface ``afo-opt`` (Typer): a thin layer over the library."""

from __future__ import annotations

import sys

from ._app import CLIError, app, err_console

# Each command module registers itself on `app` when imported.
from . import info  # noqa: F401,E402

__all__ = ["app", "main"]


def main() -> None:
    """Entry point of the ``afo-opt`` console script: one-line errors, no tracebacks."""
    from ..leg_coords import SingularPostureError
    from ..params import ParameterError
    from ..problem_file import ProblemFileError

    try:
        rv = app(standalone_mode=False)
    except CLIError as exc:
        err_console.print(f"error: {exc}", markup=False, highlight=False)
        sys.exit(exc.code)
    except (ParameterError, ProblemFileError, SingularPostureError) as exc:
        err_console.print(f"error: {exc}", markup=False, highlight=False)
        sys.exit(2)
    except KeyboardInterrupt:
        err_console.print("interrupted", markup=False)
        sys.exit(130)
    except SystemExit:
        raise
    except Exception as exc:  # usage errors and anything else: one line, no traceback
        # Typer vendors click, so match its usage errors by shape rather than class.
        if hasattr(exc, "format_message") and hasattr(exc, "exit_code"):
            err_console.print(f"error: {exc.format_message()}", markup=False, highlight=False)
            sys.exit(exc.exit_code)
        if type(exc).__name__ == "Abort":
            sys.exit(130)
        err_console.print(f"error: {type(exc).__name__}: {exc}", markup=False, highlight=False)
        sys.exit(1)
    sys.exit(rv if isinstance(rv, int) else 0)
