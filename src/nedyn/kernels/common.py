"""What every kernel shares: compile options, the columns of the compiled model, status codes.

The model array
---------------
Every kernel takes the robot as one C-contiguous float64 array ``model`` (``CompiledModel.array``,
built by :mod:`nedyn.model`): row ``i < n`` describes body ``i`` and the joint that carries it,
in the columns named below; row ``n`` holds gravity (m/s^2, world axes) in its first three
columns.  One array, because numba's dispatch costs per argument.  The accessors below are
the only code that knows the column numbers.

Compile options
---------------
``JIT`` (entry points called from Python): cached to disk, GIL released (the batch runner runs
chunks on Python threads), fast-math without the no-NaN/no-Inf assumptions (those would let
LLVM delete the finiteness checks), and numpy's error model (a division by zero gives inf or
NaN, caught by the checks, instead of an exception path in every division).

``HELPER`` (everything called only from compiled code): the same, without the Python and C
wrappers numba would otherwise build for each function -- about two thirds of the fixed cost
of compiling a small function.  LLVM inlines these small functions into their callers.

``INLINE`` (the two passes over the tree only): inlined in numba's own IR.  LLVM does not
inline functions that large, and a call that passes a dozen arrays costs as much as the
arithmetic of a body; inlining in the IR costs compile time at every call site, so it is kept
for the few functions that need it (measured in ``docs/architecture.md``).

Scratch layouts
---------------
Each kernel family's scratch array is declared once, as one table of named offsets made by
:func:`offsets` (``rne.py``: rows of the (rows, n + 1, 3) workspace; ``rne_lanes.py``: rows of the
(n + 1, rows, LANES) lane workspace; ``passes.py``: rows of the world-frame workspace; ``crba.py``:
columns of a composite inertia and of a joint axis; ``derivatives.py``: forward dynamics' matrices and
vectors), and the kernels index the scratch by those names only.
"""

import math
from typing import Any

import numpy as np
from numba import njit

from nedyn.model.compiled import COLUMNS, PRISMATIC, REVOLUTE, REVOLUTE_X, REVOLUTE_Y, REVOLUTE_Z  # noqa: F401 (shared)

FASTMATH = frozenset({"contract", "reassoc", "nsz", "arcp", "afn"})
# Any: numba's stubs list only its documented options, not the two wrapper switches
JIT: dict[str, Any] = dict(cache=True, nogil=True, fastmath=set(FASTMATH), error_model="numpy")
HELPER: dict[str, Any] = dict(JIT, no_cpython_wrapper=True, no_cfunc_wrapper=True)
INLINE: dict[str, Any] = dict(HELPER, inline="always")


def offsets(*sizes: int | np.int64) -> tuple[np.int64, ...]:
    """The first row of each entry of a scratch layout whose entries span ``sizes`` rows, in order, and then
    the total: ``P, R, ROWS = offsets(1, 3)`` gives 0, 1, 4.

    The offsets are numpy integers, not Python ints: numba types a Python int constant passed to a helper
    as a literal and compiles the helper once per value (nine copies of ``passes.load6``), while an
    ``np.int64`` global is a plain int64 (one copy; its value is still a compile-time constant of the
    code it is inlined into).  ``YES``/``NO`` below are the flags' counterpart."""
    out, at = [], 0
    for size in sizes:
        out.append(np.int64(at))
        at += int(size)
    return (*out, np.int64(at))


# Flags for the helpers, for the same reason as offsets: numpy booleans are plain booleans to numba, so a
# helper that takes a flag compiles once, not once per literal True/False (its branches cost nothing at run
# time).
YES, NO = np.bool_(True), np.bool_(False)


def _first(name: str) -> int:
    """The first column of a vector or matrix entry of COLUMNS."""
    column = COLUMNS[name]
    return column.start if isinstance(column, slice) else column


# Columns of the model array (their names in nedyn.model.COLUMNS), as the constants numba folds in.
ROT0 = _first("rotation")               # 9: rotation parent <- joint frame at q = 0, row-major
POS0 = _first("translation")            # 3: origin of the joint frame in the parent's frame (m)
AXIS0 = _first("axis")                  # 3: unit joint axis in the joint (= body) frame
MASS = COLUMNS["mass"]                  # kg
COM0 = _first("com")                    # 3: centre of mass in the body frame (m)
INERTIA0 = _first("inertia")            # 9: inertia about the centre of mass, body axes (kg m^2)
VISCOUS, COULOMB, ARMATURE = COLUMNS["viscous"], COLUMNS["coulomb"], COLUMNS["armature"]
PARENT = COLUMNS["parent"]              # parent body index, -1 for the base
KIND = COLUMNS["joint_kind"]            # REVOLUTE, REVOLUTE_X/Y/Z or PRISMATIC

# Status codes the kernels return; the Python wrappers turn each into an exception.
OK = 0
NONFINITE = 1      # an input or a result is NaN or infinite: the wrapper names which input (or overflow)
SINGULAR = 2       # the mass matrix is not positive definite
BAD_SHAPE = 3      # lengths do not match the model (single-call entries): the caller takes its full path
STATUS_NAMES = {OK: "ok", NONFINITE: "non-finite input or result", SINGULAR: "singular mass matrix",
                BAD_SHAPE: "lengths do not match the model"}


@njit(**HELPER)
def n_bodies(model):
    return model.shape[0] - 1


@njit(**HELPER)
def parent_of(model, i):
    return int(model[i, PARENT])


@njit(**HELPER)
def joint_kind(model, i):
    return int(model[i, KIND])


@njit(**HELPER)
def gravity_of(model):
    g = model.shape[0] - 1
    return (model[g, 0], model[g, 1], model[g, 2])


@njit(**HELPER)
def joint_geometry(model, i):
    """(R0, p0, u, kind) of joint i: fixed rotation and origin in the parent at q = 0, axis, joint kind."""
    r = model[i]
    return (((r[ROT0], r[ROT0 + 1], r[ROT0 + 2]), (r[ROT0 + 3], r[ROT0 + 4], r[ROT0 + 5]),
             (r[ROT0 + 6], r[ROT0 + 7], r[ROT0 + 8])),
            (r[POS0], r[POS0 + 1], r[POS0 + 2]), (r[AXIS0], r[AXIS0 + 1], r[AXIS0 + 2]), int(r[KIND]))


@njit(**HELPER)
def body_inertial(model, i):
    """(m, c, I_c) of body i: mass, centre of mass and inertia about it, body frame."""
    r = model[i]
    return (r[MASS], (r[COM0], r[COM0 + 1], r[COM0 + 2]),
            ((r[INERTIA0], r[INERTIA0 + 1], r[INERTIA0 + 2]), (r[INERTIA0 + 3], r[INERTIA0 + 4], r[INERTIA0 + 5]),
             (r[INERTIA0 + 6], r[INERTIA0 + 7], r[INERTIA0 + 8])))


@njit(**HELPER)
def joint_friction(model, i):
    """(viscous, Coulomb, armature) of joint i."""
    return model[i, VISCOUS], model[i, COULOMB], model[i, ARMATURE]


@njit(**HELPER)
def nonfinite(x):
    """True when some entry of the array ``x`` is NaN or infinite."""
    for v in x.flat:
        if not math.isfinite(v):
            return True
    return False
