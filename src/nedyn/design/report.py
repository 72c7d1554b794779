"""The design reports' Markdown: numbers and tables (the duty cycle's, the envelope's, the check's), and the
report a reviewer signs: the verdict and a summary across joints first, then each joint's checks.

:func:`check_report` is ``RatingCheck.report()``; :func:`sizing_report` puts the inputs (files and
their sha256, payloads, wrenches, options, nedyn's version), the check and the cycle's numbers
together, as ``nedyn size`` and ``nedyn envelope --ratings`` write them.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design.ratings import CHECKS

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


def margin(utilisation: float) -> str:
    """The share of the limit left, 1 - utilisation, as a percentage (negative: over the limit)."""
    return "—" if not np.isfinite(utilisation) else f"{100 * (1 - utilisation):.3g} %"


def _verdict(u: float) -> str:
    return "ok" if u <= 1 else "**FAILS**"


def _unit(check: Any, name: str, j: int) -> str:
    unit = CHECKS[name][2] if check.prismatic and check.prismatic[j] else CHECKS[name][1]
    return f" {unit}" if unit else ""


def summary_table(check: Any) -> str:
    """One row per joint: the most-used check, its utilisation and margin, pass or fail, and the failures."""
    rows = []
    for j, joint in enumerate(check.joint_names):
        name = check.limiting[j]
        if name is None:
            rows.append([joint, "nothing checked", "—", "—", "—", ""])
            continue
        u = float(check.utilisation[name][j])
        failing = [n for n in check.checked(j) if check.utilisation[n][j] > 1]
        still = "" if not len(check.moving) or check.moving[j] else " (not moving)"
        rows.append([joint + still, f"`{name}`", number(u, 3), margin(u), "pass" if not failing else "**FAIL**",
                     ", ".join(f"`{n}`" for n in failing)])
    return markdown_table(["joint", "most used", "utilisation", "margin", "verdict", "failing checks"], rows)


def _lives(check: Any, j: int) -> str:
    if len(check.moving) and not check.moving[j]:
        return "not moving: no lives"
    theta = check.oscillation_angle_deg[j] if len(check.oscillation_angle_deg) else np.nan
    bearing = f"bearing L10 {number(check.bearing_life_h[j])} h" + (
        f" (oscillating, θ = {theta:.3g}°: the catalogue's L_oc)" if np.isfinite(theta) else "")
    return f"gear life {number(check.gear_life_h[j])} h; {bearing}"


def joint_section(check: Any, j: int) -> list[str]:
    """The lines of joint j's section: its lives, static safety and table of checks."""
    rows = [[f"`{name}`", CHECKS[name][0], f"{number(check.values[name][j])}{_unit(check, name, j)}",
             f"{number(check.limits[name][j])}{_unit(check, name, j)}", number(check.utilisation[name][j], 3),
             margin(float(check.utilisation[name][j])), _verdict(check.utilisation[name][j])]
            for name in check.checked(j)]
    head = [f"## {check.joint_names[j]}", ""]
    if check.title == "duty cycle" and j in check.ratings:
        head += [f"{_lives(check, j)}; static safety f_s = {number(check.static_safety[j], 3)}; most used: "
                 f"{check.limiting[j] or 'nothing checked'}.", ""]
    if rows:
        return head + [markdown_table(["check", "what", "value", "limit", "utilisation", "margin", ""], rows), ""]
    return head + ["Nothing checked.", ""]


def check_report(check: Any) -> str:
    """Markdown: the verdict and what fails, the summary table, then per joint its checks and lives, then notes."""
    lines = [f"# Ratings check of {check.robot_name} ({check.title}): {'PASSED' if check.passed else 'FAILED'}", ""]
    lines += [f"- **fails**: joint {joint}, `{name}` at {u:.3g}x its limit" for joint, name, u in check.failures()]
    lines += ["", summary_table(check), "",
              "Utilisation = value / limit (a life check: the life required / the life computed); margin = 1 − "
              "utilisation; a check holds at utilisation ≤ 1.", ""]
    for j in range(len(check.joint_names)):
        lines += joint_section(check, j)
    lines += ["(—: not computed, the ratings it needs are not given.)", "", "## Not checked or assumed", ""]
    lines += [f"- {note}" for note in check.notes]
    return "\n".join(lines) + "\n"


def inputs_section(inputs: Sequence[tuple[str, Any]]) -> str:
    """A Markdown table of what the result was computed from: (what, value) rows."""
    return "## Inputs\n\n" + markdown_table(["input", "value"], [[k, str(v)] for k, v in inputs]) + "\n"


def sizing_report(check: Any | None, cycle_report: str, inputs: Sequence[tuple[str, Any]]) -> str:
    """The whole ``report.md``: the check (summary first), the inputs, then the cycle's (or envelope's) numbers."""
    if check is None:
        head = "# Sizing report\n\nNo ratings checked: nothing to pass or fail.\n"
    else:
        head = check.report()
    return head + "\n" + inputs_section(inputs) + "\n" + cycle_report.replace("\n# ", "\n## ").replace(
        "# ", "## ", 1)
