"""The ``nedyn`` command line: one module per command, each with ``register(subparsers)``.

Errors in input (bad files, bad values, existing outputs) print one line
``nedyn: error: ...`` on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import TYPE_CHECKING

from nedyn.cli.common import CLIError, joined_negative_vectors

if TYPE_CHECKING:
    from collections.abc import Sequence

# Modules under nedyn.cli, in the order `nedyn --help` lists them.
COMMANDS = ("lecture", "loads", "eom", "simulate", "calibrate", "trajectory", "design", "codegen")


class Terminated(BaseException):
    """SIGTERM or SIGHUP, raised where the process is so that cleanup (staging folders) runs."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum, frame):
    raise Terminated(signum)


def _install_signal_handlers():
    """SIGTERM and SIGHUP end the run like Ctrl-C does: by an exception, so that ``finally`` blocks clean up."""
    import signal
    import threading

    previous = {}
    if threading.current_thread() is not threading.main_thread():
        return previous
    for name in ("SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signum = getattr(signal, name)
            previous[signum] = signal.signal(signum, _raise_terminated)
    return previous


def build_parser() -> argparse.ArgumentParser:
    """The ``nedyn`` parser with every command of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(
        prog="nedyn",
        description="Dynamics of robot manipulators by the recursive Newton-Euler method.")
    from nedyn import __version__

    parser.add_argument("--version", action="version", version=f"nedyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def _one_line_warnings():
    """nedyn's own warnings (ModelWarning, IdentificationWarning) as one line each, like its errors."""
    import warnings

    from nedyn.errors import ModelWarning

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        # IdentificationWarning only where its module is loaded: importing it here would load SciPy and the
        # kernels for every command (0.6 s of a symbolic one)
        payload = sys.modules.get("nedyn.identification.payload")
        ours = (ModelWarning,) + ((payload.IdentificationWarning,) if payload is not None else ())
        if issubclass(category, ours):
            print(f"nedyn: warning: {message}", file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    return default


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``nedyn`` with the arguments ``argv`` (default ``sys.argv[1:]``) and return its exit status.

    0 on success; 2 for bad input (bad files, values, existing outputs), with one line
    ``nedyn: error: ...`` on stderr; 130 or 128 + the signal number when interrupted or
    terminated.  argparse's own usage errors and ``--help`` raise ``SystemExit`` (status 2 and 0).
    The caller's signal handlers and warning display are restored on return.
    """
    parser = build_parser()
    argv = joined_negative_vectors(sys.argv[1:] if argv is None else list(argv))
    for name in COMMANDS:               # a command may rewrite its arguments first (nedyn check: "-2*x")
        argv = getattr(importlib.import_module(f"{__name__}.{name}"), "prepare_argv", lambda a: a)(argv)
    args = parser.parse_args(argv)
    import signal
    import warnings

    handlers = _install_signal_handlers()
    shown = _one_line_warnings()
    try:
        return _run(args)
    finally:                      # a caller of main() (a test, a script) gets its own handlers back
        warnings.showwarning = shown
        for signum, handler in handlers.items():
            signal.signal(signum, handler)


def _run(args: argparse.Namespace) -> int:
    """The command, its user errors and interruptions turned into one line and an exit status."""
    from nedyn.errors import DataFileError, ModelError, OutputExistsError

    try:
        status = args.func(args)
    except (CLIError, ModelError, DataFileError, OutputExistsError, ValueError, OSError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"nedyn: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("nedyn: interrupted; no output was written", file=sys.stderr)
        return 130
    except Terminated as stop:
        print(f"nedyn: terminated by signal {stop.signum}; no output was written", file=sys.stderr)
        return 128 + stop.signum
    return 0 if status is None else int(status)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
