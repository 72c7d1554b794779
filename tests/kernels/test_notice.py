"""The compile notice is printed only when numba compiles, never for a load from the disk cache (issue 16,
item 45: warm runs whose first call took > 0.5 s printed "compiling kernels once" though nothing compiled).

The delay is replaced by a timer that fires as soon as it is started, so nothing here depends on timing:
what is tested is *whether* the notice's clock starts, which is numba's ``numba:compile`` event.
"""

import io

import numba
import pytest
from numba.core import event

from nedyn.kernels import notice


class _Immediate:
    """threading.Timer's stand-in: runs the function when started (the delay taken as elapsed)."""

    def __init__(self, delay, function):
        self.function, self.started = function, False
        self.finished = type("Flag", (), {"is_set": lambda _self: self.started})()
        self.daemon = False

    def is_alive(self):
        return False

    def start(self):
        self.started = True
        self.function()

    def cancel(self):
        pass


@pytest.fixture
def stream(monkeypatch):
    out = io.StringIO()
    monkeypatch.setattr(notice.threading, "Timer", _Immediate)
    monkeypatch.setattr(notice, "_state", {"enabled": False, "shown": False, "seconds": None, "stream": None})
    notice.enable(seconds=15, stream=out)
    return out


def test_a_slow_call_that_compiles_nothing_prints_nothing(stream):
    with notice.compiling():
        pass                # a load from the cache: no numba:compile event, however long it takes
    assert stream.getvalue() == ""


def test_a_compilation_prints_the_notice_once(stream):
    @numba.njit
    def fresh(x):
        return x + 1

    with notice.compiling():
        assert fresh(1) == 2                    # numba compiles here: the event fires
    assert stream.getvalue() == "nedyn: compiling kernels once (about 15 s; cached for later runs) ...\n"
    with notice.compiling(), event.trigger_event("numba:compile", data={}):
        pass
    assert stream.getvalue().count("\n") == 1   # once per process


def test_an_already_compiled_function_prints_nothing(stream):
    @numba.njit
    def done(x):
        return x * 2

    done(1)                                     # compiled outside the watch
    with notice.compiling():
        assert done(3) == 6
    assert stream.getvalue() == ""


def test_disabled_it_never_prints(monkeypatch):
    monkeypatch.setattr(notice, "_state", {"enabled": False, "shown": False, "seconds": None, "stream": None})
    with notice.compiling(), event.trigger_event("numba:compile", data={}):
        pass
    assert not notice._state["shown"]


def test_a_command_enables_it_for_its_own_run_only(monkeypatch):
    monkeypatch.setattr(notice, "_state", {"enabled": False, "shown": False, "seconds": None, "stream": None})
    with notice.enabled(seconds=15):
        assert notice._state["enabled"]
    assert not notice._state["enabled"]        # main() called again in the same process: off
