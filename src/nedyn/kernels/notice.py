"""One line on the terminal while kernels compile for the first time, instead of silence.

Numba compiles each kernel on its first call and caches it on disk; a later process loads
it in milliseconds.  When numba actually compiles (not a load from the cache) for longer than
``DELAY`` seconds, and the notice is enabled (the command line enables it), one line is
printed, once per process::

    nedyn: compiling kernels once (about 20 s; cached for later runs) ...
"""

from __future__ import annotations

import contextlib
import sys
import threading
from collections.abc import Iterator
from typing import Any, TextIO

DELAY = 0.5     # s: loading from the disk cache takes less; compiling takes seconds

_state: dict[str, Any] = {"enabled": False, "shown": False, "seconds": None, "stream": None}


def enable(seconds: float | None = None, stream: TextIO | None = None) -> None:
    """Print the notice from now on when a compilation is slow; ``seconds`` is the estimate shown."""
    _state.update(enabled=True, seconds=seconds, stream=stream)


@contextlib.contextmanager
def enabled(seconds: float | None = None, stream: TextIO | None = None) -> Iterator[None]:
    """:func:`enable` for the duration of one command: a process that runs several (a test session calling
    ``nedyn.cli.main``) does not keep it on for the next."""
    before = {key: _state[key] for key in ("enabled", "seconds", "stream")}
    enable(seconds, stream)
    try:
        yield
    finally:
        _state.update(before)


def _show() -> None:
    if _state["shown"]:
        return
    _state["shown"] = True
    about = f"about {_state['seconds']:.0f} s; " if _state["seconds"] else ""
    stream = _state["stream"] or sys.stderr
    print(f"nedyn: compiling kernels once ({about}cached for later runs) ...", file=stream, flush=True)


@contextlib.contextmanager
def compiling() -> Iterator[None]:
    """Around a call that may compile a kernel: show the notice if numba compiles for longer than DELAY.

    The delay counts from numba's ``numba:compile`` event, which a load from the disk cache never
    fires: a warm run whose first call is slow (a busy machine, a cold file cache) prints nothing."""
    if not _state["enabled"] or _state["shown"]:
        yield
        return
    from numba.core import event

    timer = threading.Timer(DELAY, _show)
    timer.daemon = True

    class Started(event.Listener):
        def on_start(self, ev: Any) -> None:
            if not timer.is_alive() and not timer.finished.is_set():     # once, at the first compilation
                timer.start()

        def on_end(self, ev: Any) -> None:
            pass

    try:
        with event.install_listener("numba:compile", Started()):
            yield
    finally:
        timer.cancel()
