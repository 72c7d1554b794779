"""Checks of scalar arguments shared by every public function: one rule, one message.

Each returns the value as a plain ``float`` or ``int`` or raises ``ValueError`` naming the
argument and the rule.  Booleans and strings are never numbers (``True`` is not 1 s, and
``"2"`` is not 2 samples), and NaN fails every comparison, so it is refused everywhere.

:func:`did_you_mean` is the hint of every reader's "unknown key" error (DH tables, payload, robot
and wrench specs, ratings, torque-constant files, log columns): the nearest known key, found one
way for all of them.
"""

from __future__ import annotations

import difflib
import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np


def _real(value: Any, name: str, rule: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: expected {rule}, got {value!r}")
    return float(value)


def positive(value: Any, name: str, allow_inf: bool = False, unit: str = "") -> float:
    """A number > 0 (finite unless ``allow_inf``)."""
    rule = f"a positive{'' if allow_inf else ', finite'} number{unit and ' of ' + unit}"
    x = _real(value, name, rule)
    if not (x > 0 and (allow_inf or np.isfinite(x))):
        raise ValueError(f"{name}: expected {rule}, got {x:g}")
    return x


def non_negative(value: Any, name: str, unit: str = "") -> float:
    """A finite number >= 0."""
    rule = f"a finite, non-negative number{unit and ' of ' + unit}"
    x = _real(value, name, rule)
    if not (x >= 0 and np.isfinite(x)):
        raise ValueError(f"{name}: expected {rule}, got {x:g}")
    return x


def fraction(value: Any, name: str) -> float:
    """A number in (0, 1]."""
    x = _real(value, name, "a number in (0, 1]")
    if not 0 < x <= 1:
        raise ValueError(f"{name}: expected a number in (0, 1], got {x:g}")
    return x


def count(value: Any, name: str, minimum: int = 0, maximum: int | None = None) -> int:
    """A whole number in [minimum, maximum] (an integer type, or a float with an integer value)."""
    rule = f"a whole number >= {minimum}" + (f" and <= {maximum}" if maximum is not None else "")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: expected {rule}, got {value!r}")
    if isinstance(value, numbers.Integral):
        k = int(value)
    elif np.isfinite(float(value)) and float(value).is_integer():
        k = int(float(value))
    else:
        raise ValueError(f"{name}: expected {rule}, got {value!r}")
    if k < minimum or (maximum is not None and k > maximum):
        raise ValueError(f"{name}: expected {rule}, got {k}")
    return k


def nearest(word: str, known: Iterable[str]) -> str | None:
    """The known name closest to ``word``, or None when none is near.

    Near: half the words (split at ``_``) in common, as a rating written in other words
    (``limit_for_average_torque`` for ``average_torque_limit``), else a spelling that
    :func:`difflib.get_close_matches` takes at its default cutoff (``alfa`` for ``alpha``).
    """
    names = [str(name) for name in known]
    if not names:
        return None
    word = str(word).lower()
    words = set(word.split("_"))

    def score(name: str) -> tuple[float, float]:
        theirs = set(name.lower().split("_"))
        return len(words & theirs) / len(words | theirs), difflib.SequenceMatcher(None, word, name.lower()).ratio()

    best = max(names, key=score)
    if score(best)[0] >= 0.5:
        return best
    lowered = {name.lower(): name for name in names}
    close = difflib.get_close_matches(word, lowered, n=1)
    return lowered[close[0]] if close else None


def did_you_mean(word: str, known: Iterable[str], prefix: str = "") -> str:
    """``"did you mean NAME? "`` naming the known key nearest ``word`` (written after ``prefix``), or ""."""
    guess = nearest(word, known)
    return f"did you mean {prefix}{guess}? " if guess is not None else ""
