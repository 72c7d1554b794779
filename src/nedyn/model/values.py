"""Values of a model checked where they enter: numbers that are numbers, inertias a body can have.

Used by :class:`nedyn.Body` and the builders and file readers, so that every way into a model
applies the same rules with the same messages: booleans, strings and complex numbers are
refused (numpy would quietly turn ``True`` into 1.0 and ``"2"`` into 2.0), sizes are checked,
SymPy expressions pass through for symbolic robots.
"""

from __future__ import annotations

import math
import re
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from nedyn.errors import ModelError, ModelWarning
from nedyn.model.spatial import is_symbolic

INERTIA_CHECKS = ("error", "warn")
# A number as a person writes it in a file or a spec: plain decimal, optional exponent (no nan, inf, 1_000)
PLAIN_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")


def inertia_policy(inertia_check: str | None, own: str | None = None, what: str = "inertia_check") -> str:
    """``"error"`` or ``"warn"``: ``inertia_check`` when given, else a file's own key ``own``, else ``"error"``.

    Every reader of a model takes ``inertia_check=None`` with this meaning; ModelError for any
    other value, naming ``what``."""
    policy = inertia_check if inertia_check is not None else (own if own is not None else "error")
    if policy not in INERTIA_CHECKS:
        raise ModelError(f"{what}: expected one of {INERTIA_CHECKS} (or None), got {policy!r}")
    return policy


def _short(value: Any, limit: int = 80) -> str:
    """repr of a value for a message, cut to ``limit`` characters (a file may hold anything)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def refuse_non_numbers(value: Any, what: str) -> None:
    """ModelError for booleans, strings and complex numbers, which numpy would otherwise turn into floats."""
    arr = value if isinstance(value, np.ndarray) else None
    if arr is not None and arr.dtype != object:
        if arr.dtype.kind in "iuf":
            return
        kind = {"b": "booleans", "c": "complex numbers", "U": "strings", "S": "strings"}.get(arr.dtype.kind, arr.dtype)
        raise ModelError(f"{what}: expected numbers, got {kind}")
    try:
        items = np.array(value, dtype=object).ravel() if isinstance(value, (list, tuple, np.ndarray)) else (value,)
    except ValueError:          # ragged nesting: the shape check reports it
        return
    for item in items:
        if isinstance(item, (bool, np.bool_)):
            raise ModelError(f"{what}: expected a number, got the boolean {item!r}")
        if isinstance(item, (str, bytes)):
            raise ModelError(f"{what}: expected a number, got the string {_short(item)} "
                             "(numbers are not written in quotes)")
        if isinstance(item, (complex, np.complexfloating)):
            raise ModelError(f"{what}: expected a real number, got {_short(item)}")


def array(value: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
    """Read-only float array of ``shape`` (an object array when it holds SymPy expressions)."""
    refuse_non_numbers(value, what)
    try:
        arr = np.array(value, dtype=object)
        if not is_symbolic(arr):
            arr = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ModelError(f"{what}: expected numbers, got {_short(value)}") from exc
    if arr.shape != shape:
        raise ModelError(f"{what}: expected shape {shape}, got {arr.shape}")
    arr.setflags(write=False)
    return arr


def scalar(value: Any, what: str) -> Any:
    """``value`` as a float, or as it is when it is a SymPy expression; ModelError naming ``what`` otherwise."""
    if is_symbolic(value):
        return value
    refuse_non_numbers(value, what)
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ModelError(f"{what}: expected a number, got {_short(value)}") from exc


RIGID_TOLERANCE = 1e-6      # a rigid transform's rows read from a file: six printed digits and more


def check_rigid(transform: ArrayLike, what: str, atol: float = RIGID_TOLERANCE) -> None:
    """ModelError unless the 4x4 ``transform`` is rigid: its rotation orthonormal with determinant +1 and its
    last row 0 0 0 1, each within ``atol`` (a scaled, sheared or projective matrix moves a tool and its
    payload to where no joint can take them)."""
    matrix = np.asarray(transform, dtype=float)
    if not np.all(np.isfinite(matrix)):
        raise ModelError(f"{what}: must be finite")
    if np.max(np.abs(matrix[3] - (0.0, 0.0, 0.0, 1.0))) > atol:
        raise ModelError(f"{what}: not a rigid transform: the last row is {_short(matrix[3].tolist())}, "
                         f"expected 0 0 0 1 (within {atol:g})")
    rotation = matrix[:3, :3]
    error = float(np.max(np.abs(rotation @ rotation.T - np.eye(3))))
    if error > atol:
        raise ModelError(f"{what}: not a rigid transform: its rotation is not orthonormal (|R R^T - I| = "
                         f"{error:.3g}, at most {atol:g})")
    if np.linalg.det(rotation) < 0:
        raise ModelError(f"{what}: not a rigid transform: its rotation is a reflection (det R = -1)")


def exact(value: Any) -> Any:
    """``value`` (a number, a SymPy expression or an array of them) with every float an exact SymPy number.

    Floats within 1e-12 of an integer become it (cos(pi/2) = 6e-17 -> 0); other floats the rational of
    their shortest decimal form (0.4318 -> 2159/5000, 1.5 -> 3/2): what was typed, so that a decimal
    value next to symbols never leaves a 1e-15 behind in a symbolic term.  Arrays come back as object arrays.
    """
    import sympy

    def one(x):
        if isinstance(x, sympy.Basic):
            floats = x.atoms(sympy.Float)
            return x.xreplace({f: one(float(f)) for f in floats}) if floats else x
        x = float(x)
        if not math.isfinite(x):      # no exact number is infinite or NaN
            raise ModelError(f"expected a finite number, got {x!r}")
        r = round(x)
        return sympy.Integer(r) if abs(x - r) <= 1e-12 * max(1.0, abs(x)) else sympy.Rational(repr(x))

    if np.ndim(value) == 0:
        return one(value.item() if isinstance(value, np.ndarray) else value)
    arr = np.asarray(value, dtype=object)
    return np.vectorize(one, otypes=[object])(arr) if arr.size else arr


def check_inertia(inertia: ArrayLike, who: str, rtol: float = 1e-9, policy: str = "error") -> None:
    """Raise ModelError unless ``inertia`` is symmetric, positive semi-definite and obeys the triangle inequality.

    The tolerance is relative to the largest principal moment, so rounding in a file's
    six printed digits is accepted but a real violation is not.  ``policy="warn"`` turns the
    last two rules (which published models sometimes break) into a :class:`ModelWarning`.
    """
    inertia = np.asarray(inertia, dtype=float)
    if not np.all(np.isfinite(inertia)):
        raise ModelError(f"{who}: inertia must be finite")
    scale = max(float(np.max(np.abs(inertia))), 1e-300)
    if np.max(np.abs(inertia - inertia.T)) > rtol * scale + 1e-15:
        raise ModelError(f"{who}: inertia is not symmetric")
    broken = inertia_problem(inertia)
    if broken is None:
        return
    if policy == "warn":
        warnings.warn(f"{who}: {broken}; loaded as given (inertia_check='warn')", ModelWarning, stacklevel=2)
        return
    raise ModelError(f"{who}: {broken}; no rigid body has it (to load a published model knowingly, "
                     "pass inertia_check='warn')")


def inertia_problem(inertia: ArrayLike) -> str | None:
    """The rule a finite, symmetric inertia breaks (positive semi-definite, the triangle inequality), or None.

    The tolerance is 1e-6 of the largest entry (a file's printed digits round)."""
    inertia = np.asarray(inertia, dtype=float)
    scale = max(float(np.max(np.abs(inertia))), 1e-300)
    moments = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    tol = 1e-6 * scale + 1e-15
    a, b, c = moments
    if moments[0] < -tol:
        return f"inertia is not positive semi-definite (principal moments {moments})"
    if a + b < c - tol:
        return f"inertia breaks the triangle inequality (principal moments {a:.6g} + {b:.6g} < {c:.6g})"
    return None
