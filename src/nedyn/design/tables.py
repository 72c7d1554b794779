"""The design reports' Markdown tables and numbers, shared by the duty cycle, the ratings check and the envelope.

(A record's table as arrays, CSV or a DataFrame: :class:`nedyn.io.Tabular`.)
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Sequence


def number(value: float | None, digits: int = 4) -> str:
    """A number for a report: ``digits`` significant figures, 'inf', or an em dash for NaN (not computed)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if math.isinf(value):
        return "∞" if value > 0 else "−∞"
    return f"{value:.{digits}g}"


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A Markdown table from a header and rows of cells (strings, or numbers shown by :func:`number`)."""
    def cell(v: Any) -> str:
        return v if isinstance(v, str) else number(float(v))

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)
