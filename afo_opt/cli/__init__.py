"""Command-line interface ``afo-opt`` (Typer): a thin layer over the library."""

from __future__ import annotations

import sys

from ._app import CLIError, app

# Each command module registers itself on `app` when imported.
from . import info  # noqa: F401,E402
from . import batch  # noqa: F401,E402
from . import plan  # noqa: F401,E402
from . import simulate  # noqa: F401,E402
from . import reproduce  # noqa: F401,E402
from . import compare  # noqa: F401,E402

__all__ = ["app", "main"]


def main() -> None:
    """Entry point of the ``afo-opt`` console script: one-line errors, no tracebacks."""
    def say(message: str) -> None:
        # Plain stderr (not rich): one line, never wrapped, whatever the terminal width.
        if message:
            sys.stderr.write(f"error: {message}\n")

    from ..leg_coords import SingularPostureError
    from ..params import ParameterError
    from ..problem_file import ProblemFileError

    try:
        rv = app(standalone_mode=False)
    except CLIError as exc:
        say(f"{exc}")
        sys.exit(exc.code)
    except (ParameterError, ProblemFileError, SingularPostureError) as exc:
        say(f"{exc}")
        sys.exit(2)
    except KeyboardInterrupt:
        say("interrupted")
        sys.exit(130)
    except SystemExit:
        raise
    except Exception as exc:  # usage errors and anything else: one line, no traceback
        # Typer vendors click, so match its usage errors by shape rather than class.
        if hasattr(exc, "format_message") and hasattr(exc, "exit_code"):
            say(f"{exc.format_message()}")
            sys.exit(exc.exit_code)
        if type(exc).__name__ == "Abort":
            sys.exit(130)
        say(f"{type(exc).__name__}: {exc}")
        sys.exit(1)
    sys.exit(rv if isinstance(rv, int) else 0)
