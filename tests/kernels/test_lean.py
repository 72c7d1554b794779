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


def test_a_float32_vector_is_checked_before_the_dispatcher(monkeypatch):
    # a refused call costs numba ~80 us; the fast path's own checks send float32 and 2-D arrays to the
    # conversion without calling the lean entry
    arm = nedyn.lecture_arm()
    q = np.zeros(2)
    nedyn.inverse_dynamics(arm, q, q, q)
    calls = []
    real = TORQUES.single.call
    monkeypatch.setattr(TORQUES.single, "call", lambda *args: calls.append(args) or real(*args))
    expected = nedyn.inverse_dynamics(arm, q, q, q)
    assert len(calls) == 1
    for bad in (q.astype(np.float32), q[None], np.zeros(2, dtype=int)):
        calls.clear()
        np.testing.assert_array_equal(np.reshape(nedyn.inverse_dynamics(arm, bad, q, q), -1), expected)
        assert all(args[1].dtype == np.float64 and args[1].ndim == 1 for args in calls)
