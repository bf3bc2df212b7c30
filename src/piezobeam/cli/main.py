"""The ``piezobeam`` command: a thin layer over the library.

Exit status, the same for every command (docs/json.md):

* 0 -- success;
* 1 -- a computation that failed (a solver that diverged or did not converge, a report
  step that failed, an unexpected error);
* 2 -- bad input or usage (an option, a system or measurement file, a file that cannot be
  read or written);
* 130 -- interrupted (Ctrl-C).

Every failure is one line on standard error starting ``error:`` (``interrupted`` for
Ctrl-C), never a traceback; warnings of the numerical libraries are not shown.
"""

from __future__ import annotations

import importlib
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from types import FrameType
from typing import Any, NoReturn, TypeVar

import click

from ..errors import ConfigError, PiezobeamError, SolverError

__all__ = ["cli", "main", "EXIT_OK", "EXIT_FAILED", "EXIT_USAGE", "EXIT_INTERRUPTED"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

T = TypeVar("T")

# Each module defines ``command``, a click command or group of the module's name.  They
# are imported when used, so that a command loads only the libraries it needs.
_COMMANDS = ("config", "modes", "response", "frf", "simulate", "fem", "identify", "synth", "report",
             "study", "rom", "harmonics", "rod", "design-experiment", "backbone")


def _say(message: str) -> None:
    if message:
        click.echo(" ".join(str(message).split()), err=True)


def _silence_stdout() -> None:
    """After the reader closed the pipe (``| head``): drop what is still buffered, quietly."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _usage_line(err: click.UsageError) -> str:
    where = f" (see '{err.ctx.command_path} --help')" if err.ctx is not None else ""
    return f"error: {err.format_message()}{where}"


def _exit_code(err: BaseException, source: str | None = None) -> tuple[int, str]:
    """The exit status and the one line for an exception raised by a command.

    ``source`` is the system file the command read: it names a ConfigError that has none.
    """
    if isinstance(err, ConfigError) and err.source is None and source is not None:
        return EXIT_USAGE, f"error: {source}: {err}"
    if isinstance(err, (KeyboardInterrupt, click.exceptions.Abort)):
        return EXIT_INTERRUPTED, "interrupted"
    no_args = getattr(click.exceptions, "NoArgsIsHelpError", ())
    if no_args and isinstance(err, no_args):  # a group called without a command: its help
        click.echo(err.ctx.get_help())
        return EXIT_OK, ""
    if isinstance(err, click.UsageError):
        return EXIT_USAGE, _usage_line(err)
    if isinstance(err, click.ClickException):
        return err.exit_code, f"error: {err.format_message()}"
    if isinstance(err, SolverError):
        return EXIT_FAILED, f"error: {err}"
    if isinstance(err, PiezobeamError):
        return EXIT_USAGE, f"error: {err}"
    if isinstance(err, BrokenPipeError):  # the reader stopped reading (| head): not a failure
        _silence_stdout()
        return EXIT_OK, ""
    if isinstance(err, OSError):  # a file that cannot be read or written (--plot, --out, ...)
        where = f"{err.filename}: " if err.filename else ""
        return EXIT_USAGE, f"error: {where}{err.strerror or err}"
    if isinstance(err, MemoryError):
        return EXIT_FAILED, "error: out of memory"
    return EXIT_FAILED, f"error: unexpected {type(err).__name__}: {err} (please report this)"


def _guarded(call: Callable[[], T], ctx: click.Context | None = None) -> T:
    """Run ``call()``: exceptions become one line and an exit status; numerical warnings hidden."""
    import numpy as np

    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            return call()
        except click.exceptions.Exit:
            raise
        except (Exception, KeyboardInterrupt, click.exceptions.Abort) as err:  # noqa: BLE001
            if os.environ.get("PIEZOBEAM_TRACEBACK"):
                raise
            source = ctx.meta.get("piezobeam.system_file") if ctx is not None else None
            code, line = _exit_code(err, source)
            _say(line)
            raise click.exceptions.Exit(code) from None


class _LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(_COMMANDS)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name not in _COMMANDS:
            return None
        return importlib.import_module(f"{__package__}.{name.replace('-', '_')}").command

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        return _guarded(lambda: super(_LazyGroup, self).parse_args(ctx, args), ctx)

    def invoke(self, ctx: click.Context) -> Any:
        return _guarded(lambda: super(_LazyGroup, self).invoke(ctx), ctx)


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="piezobeam")
def cli() -> None:
    """Model, simulate and identify piezo-beam systems with non-linear piezoceramics.

    Commands take a system FILE (TOML, docs/file-format.md; for identify: --config FILE);
    without it the paper's set-up (von Wagner & Hagedorn 2002) is used.  Run
    ``piezobeam COMMAND --help`` for details.  Exit status: 0 success, 1 a computation that
    failed, 2 bad input or usage, 130 interrupted.
    """


def _interrupt(signum: int, frame: FrameType | None) -> NoReturn:
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: sys.argv[1:]); returns the exit status.

    A termination request (SIGTERM) is handled like Ctrl-C, so that a report being written
    is cleaned up and the earlier one left in place.
    """
    import signal
    import threading

    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        rv = cli.main(args=argv, prog_name="piezobeam", standalone_mode=False)
    except click.exceptions.Exit as err:
        return err.exit_code
    except (click.ClickException, click.exceptions.Abort, KeyboardInterrupt) as err:
        code, line = _exit_code(err)
        _say(line)
        return code
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return rv if isinstance(rv, int) else EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
