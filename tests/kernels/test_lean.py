"""The lean single-call entry and the fast path in front of it: numba's dispatcher is used as numba ships it
(no method of it replaced), and the fast path is hand-written code in nedyn's source that a debugger can
step into."""

import inspect

import numpy as np
import pytest

import nedyn
from nedyn.dynamics import batch
from nedyn.dynamics.inverse import TORQUES
from nedyn.dynamics.terms import MASS_MATRIX


def test_the_dispatcher_is_numbas_own():
    arm = nedyn.lecture_arm()
    q = np.zeros(2)
    nedyn.inverse_dynamics(arm, q, q, q)                    # compiles (or loads) the lean entry
    entry = TORQUES.single.call
    assert entry is TORQUES.single.kernel
    replaced = [name for name in ("_search_new_conversions", "_explain_matching_error") if name in vars(entry)]
    assert replaced == []
    with pytest.raises(TypeError):                          # numba's own refusal of another signature
        entry(arm.compiled.array, q.astype(np.float32), q, q, np.empty(2))


@pytest.mark.parametrize("kernel", [TORQUES, MASS_MATRIX])
def test_the_fast_path_is_nedyns_source(kernel):
    for path in (kernel.fast, kernel.generic):
        assert path.__code__.co_filename == batch.__file__
        assert inspect.getsource(path)      # readable: it has source lines, not generated text
    assert "exec(" not in inspect.getsource(batch) and "eval(" not in inspect.getsource(batch)


def test_what_the_entry_point_does_not_check_is_checked_before_it(monkeypatch):
    # the compiled entry point's unboxing checks only an array's item size: float32, integer, 2-D and
    # strided states must reach it (or the dispatcher) only after their conversion to float64 vectors
    arm = nedyn.lecture_arm()
    q = np.zeros(2)
    expected = nedyn.inverse_dynamics(arm, q + 1.0, q, q)
    calls = []
    for way in ("entry", "call"):
        real = getattr(TORQUES.single, way)
        monkeypatch.setattr(TORQUES.single, way, lambda *args, real=real: calls.append(args) or real(*args))
    np.testing.assert_array_equal(nedyn.inverse_dynamics(arm, q + 1.0, q, q), expected)
    assert len(calls) == 1
    strided = np.full(4, 1.0)[::2]
    for bad in ((q + 1.0).astype(np.float32), (q + 1.0)[None], np.ones(2, dtype=int), strided):
        calls.clear()
        np.testing.assert_array_equal(np.reshape(nedyn.inverse_dynamics(arm, bad, q, q), -1), expected)
        assert calls and all(a[1].dtype == np.float64 and a[1].strides == (8,) for a in calls)
