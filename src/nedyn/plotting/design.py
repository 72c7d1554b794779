"""Figures of a duty cycle against ratings: torque-speed points with the drive's limits, bearing-load timelines.

Limits come from a :class:`nedyn.RatingCheck` (optional).  Each panel shows exactly the numbers its
checks use: the gear's output torque against the gear's limits, the motor's torque (times the
ratio, to share the output's scale) against the motor's, the drive torque against the model's
effort limit; speeds are output rpm.  A check that fails is drawn in red and named in red in the
panel's title; nothing else is red.  Legends sit beside the axes, not on the data.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design.catalogue import RPM_PER_RAD_S, static_equivalent_load
from nedyn.design.drive import torque_speed_curve
from nedyn.design.ratings import DEFAULTS
from nedyn.plotting.core import joint_labels, pyplot

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

FAIL = "tab:red"                  # the one colour of a failing check
SCALE = 2.0                       # a limit beyond this many times the data's largest value is written, not drawn
GEAR, MOTOR, MODEL, CYCLE = "tab:purple", "tab:blue", "tab:green", "tab:brown"


def _used(check: Any, name: str, j: int) -> float:
    if check is None or name not in check.utilisation:
        return float("nan")
    return float(check.utilisation[name][j])


def _label(name: str, text: str, u: float) -> str:
    return f"{name}: {text}" + (f" — FAILS ({u:.3g}x)" if u > 1 else "")


def _failures(check: Any, j: int) -> list[str]:
    return [] if check is None else [f"{n} {check.utilisation[n][j]:.3g}x" for n in check.checked(j)
                                     if check.utilisation[n][j] > 1]


def _torque_lines(check: Any, j: int) -> list[tuple[str, str, float, str, str]]:
    """[(check, label, torque at the output N m, line style, colour)] of the torque limits checked at joint j."""
    r = check.ratings.get(j, {}) if check is not None else {}
    ratio = r.get("gear.ratio", 1.0)
    out = []
    for name, style, colour, scale in (("gear.repeated_peak_torque", "-", GEAR, 1.0),
                                       ("gear.momentary_peak_torque", ":", GEAR, 1.0),
                                       ("gear.average_torque_limit", "--", GEAR, 1.0),
                                       ("motor.rated_torque", "--", MOTOR, ratio),
                                       ("model.effort_limit", "-.", MODEL, 1.0)):
        u = _used(check, name, j)
        if np.isfinite(u):
            limit = float(check.limits[name][j]) * scale
            out.append((name, _label(name, f"{limit:.4g} N m" + (" (x ratio)" if scale != 1 else ""), u), limit,
                        style, FAIL if u > 1 else colour))
    return out


def _cycle_lines(check: Any, j: int) -> list[tuple[str, float, Any, str]]:
    """[(label, torque N m, style, colour)]: T_av and the rms motor torque x ratio, the values those checks compare."""
    out: list[tuple[str, float, Any, str]] = []
    if check is None:
        return out
    ratio = check.ratings.get(j, {}).get("gear.ratio", 1.0)
    for name, text, scale in (("gear.average_torque_limit", "T_av of the cycle", 1.0),
                              ("gear.required_life_h", "T_av of the cycle (in the gear life)", 1.0),
                              ("motor.rated_torque", "rms motor torque x ratio", ratio)):
        u = _used(check, name, j)
        if np.isfinite(u) and not (name == "gear.required_life_h" and any(x[0].startswith("T_av") for x in out)):
            value = (float(check.duty.average_torque[j]) if name.startswith("gear") else
                     float(check.values[name][j]) * scale)
            failing = u > 1 or (name.startswith("gear") and _used(check, "gear.required_life_h", j) > 1)
            colour = FAIL if failing else (CYCLE if name.startswith("gear") else MOTOR)
            out.append((f"{text}: {value:.4g} N m", value, (0, (1, 1)), colour))
    return out


def _speed_lines(check: Any, j: int) -> list[tuple[str, str, float, str]]:
    """[(check, label, output speed rpm, colour)] of the speed limits checked at joint j."""
    r = check.ratings.get(j, {}) if check is not None else {}
    ratio = r.get("gear.ratio", 1.0)
    out = []
    for name, scale in (("gear.max_input_speed", 1 / ratio), ("motor.max_speed", 1 / ratio),
                        ("model.velocity_limit", RPM_PER_RAD_S)):
        u = _used(check, name, j)
        if np.isfinite(u):
            limit = float(check.limits[name][j]) * scale
            out.append((name, _label(name, f"{limit:.4g} rpm at the output", u), limit,
                        FAIL if u > 1 else (MODEL if name.startswith("model") else GEAR if "gear" in name else MOTOR)))
    return out


def _points(ax: Axes, duty: Any, check: Any, j: int, speed: np.ndarray) -> float:
    """The cycle's points: the gear's output torque, the motor's torque x ratio, the drive torque where they
    differ; returns the largest |torque| drawn."""
    torque = duty.loads.torque[:, j]
    ax.plot(speed, torque, ".", ms=2, color="0.35", label="gear output torque T (gear checks)")
    top = float(np.max(np.abs(torque)))
    r = check.ratings.get(j, {}) if check is not None else {}
    if check is not None and any(k.startswith("motor.") for k in r):
        motor = check.motor_torque[:, j] * r.get("gear.ratio", 1.0)
        ax.plot(speed, motor, ".", ms=1.5, color=MOTOR, alpha=0.6, label="motor torque x ratio (motor checks)")
        top = max(top, float(np.max(np.abs(motor))))
    drive = duty.tau[:, j]
    if np.isfinite(duty.robot.bodies[j].effort_limit) and np.max(np.abs(drive - torque)) > 1e-9 * np.max(np.abs(drive)):
        ax.plot(speed, drive, ".", ms=1.5, color=MODEL, alpha=0.6, label="drive torque tau (effort limit)")
        top = max(top, float(np.max(np.abs(drive))))
    return max(top, 1e-12)


def _line(ax: Axes, vertical: bool, value: float, top: float, text: str, **style: Any) -> float:
    """+-value as two lines when within ``SCALE`` times ``top``, else only a legend entry saying off scale;
    returns the extent the line needs."""
    if value > SCALE * top:
        ax.plot([], [], label=text + " (off scale)", **style)
        return 0.0
    draw = ax.axvline if vertical else ax.axhline
    draw(value, label=text, **style)
    draw(-value, **style)
    return value


def _curve(ax: Axes, check: Any, j: int) -> None:
    """The motor's peak torque-speed curve x ratio, in all four quadrants."""
    r = check.ratings.get(j, {}) if check is not None else {}
    curve = torque_speed_curve(r)
    if curve is None:
        return
    u, ratio = _used(check, "motor.torque_speed", j), r.get("gear.ratio", 1.0)
    rpm, torque = (np.array(c) for c in zip(*curve, strict=True))
    x, y = np.concatenate([-rpm[::-1], rpm]) / ratio, np.concatenate([torque[::-1], torque]) * ratio
    colour = FAIL if u > 1 else MOTOR
    ax.plot(x, y, color=colour, lw=1.2, label=_label("motor.torque_speed", "peak curve x ratio", u))
    ax.plot(x, -y, color=colour, lw=1.2)


def _torque_panel(ax: Axes, duty: Any, check: Any, j: int, label: str) -> None:
    revolute = duty.robot.bodies[j].joint_type == "revolute"
    speed = duty.qd[:, j] * (RPM_PER_RAD_S if revolute else 1.0)
    top = _points(ax, duty, check, j, speed)
    fast = max(float(np.max(np.abs(speed))), 1e-12)
    height, width = top, fast
    for _, text, limit, style, colour in _torque_lines(check, j):
        height = max(height, _line(ax, False, limit, top, text, linestyle=style, color=colour,
                                   lw=1.6 if colour == FAIL else 1.0))
    for text, value, style, colour in _cycle_lines(check, j):
        _line(ax, False, value, top, text, linestyle=style, color=colour, lw=2.0 if colour == FAIL else 1.4)
    for _, text, limit, colour in _speed_lines(check, j):
        width = max(width, _line(ax, True, limit, fast, text, linestyle="-", color=colour, lw=1.0, alpha=0.8))
    _curve(ax, check, j)
    ax.set_xlim(-1.1 * width, 1.1 * width)
    ax.set_ylim(-1.15 * height, 1.15 * height)
    ax.set_xlabel("output speed [rpm]" if revolute else "speed [m/s]")
    ax.set_ylabel("torque at the output [N m]" if revolute else "force [N]")
    failing = _failures(check, j)
    ax.set_title(label + ("\nFAILS: " + ", ".join(failing) if failing else ""), fontsize="small",
                 color=FAIL if failing else "black", loc="left")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False, borderaxespad=0.0)


def plot_torque_speed(duty: Any, check: Any = None) -> Figure:
    """Per joint: torque against output speed along the cycle, with the limits checked as lines (failing: red).

    ``duty`` a :class:`~nedyn.design.duty.DutyCycle`, ``check`` its :class:`~nedyn.design.check.RatingCheck`
    (optional).  The motor's limits are drawn times the gear ratio beside its torque times the ratio."""
    robot = duty.robot
    cols = min(robot.n, 2)
    rows = -(-robot.n // cols)
    fig, axes = pyplot().subplots(rows, cols, figsize=(8.0 * cols, 3.4 * rows + 0.8), squeeze=False,
                                  layout="constrained")
    for ax in axes.flat[robot.n:]:
        ax.set_visible(False)
    for j, (ax, label) in enumerate(zip(axes.flat, joint_labels(robot), strict=False)):
        _torque_panel(ax, duty, check, j, label)
    fig.suptitle(f"{robot.name}: torque-speed points of the cycle and the limits they are checked against")
    return fig


def _bearing_limits(check: Any, j: int, name: str) -> list[tuple[str, str, float, float]]:
    """[(check, text, limit, utilisation)] for the bearing panel ``name`` of joint j."""
    key = {"tilting": "bearing.allowable_tilting_moment", "p0": "bearing.static_rating"}.get(name)
    u = _used(check, key, j) if key else float("nan")
    if key is None or not np.isfinite(u):
        return []
    r = check.ratings[j]
    if name == "tilting":
        return [(key, f"allowable tilting moment {r[key]:.4g} N m", float(r[key]), u)]
    least = r.get("bearing.min_static_safety", DEFAULTS["bearing.min_static_safety"])
    return [(key, f"C0 / f_s,min = {r[key]:.4g} / {least:.3g} N", float(r[key] / least), u)]


def _bearing_panel(ax: Axes, t: np.ndarray, values: np.ndarray, limits: list[tuple[str, str, float, float]]
                   ) -> None:
    """One timeline on its own scale; a limit within ``SCALE`` times the data is a line, a farther one a note
    (each with the share of it used; red when the check fails)."""
    ax.plot(t, values, color="k", lw=1)
    top = max(float(np.max(values)), 1e-12)
    notes = []
    for key, text, limit, u in limits:
        colour = FAIL if u > 1 else GEAR
        if limit <= SCALE * top:
            ax.axhline(limit, color=colour, linestyle="--", lw=1.6 if u > 1 else 1.2, label=key)
            top = max(top, limit)
        notes.append((f"{text}: {100 * u:.3g} % used" + ("" if limit <= SCALE * top else " (off scale)")
                      + (" — FAILS" if u > 1 else ""), colour))
    ax.set_ylim(min(0.0, float(np.min(values)) * 1.1), top * (1.15 + 0.12 * len(notes)))
    for k, (text, colour) in enumerate(notes):
        ax.text(0.01, 0.97 - 0.13 * k, text, transform=ax.transAxes, fontsize="x-small", va="top", color=colour,
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.0})
    ax.grid(True, alpha=0.3)


def plot_bearing_loads(duty: Any, check: Any = None) -> Figure:
    """Per joint, axial / radial / tilting load against time (each on its own scale) and, for a bearing with a
    static rating, the static equivalent load P0 against C0 / f_s,min; the limits checked as lines (failing: red)."""
    robot = duty.robot
    loads = check.loads if check is not None and check.loads is not None else duty.loads
    static = check is not None and any("bearing.static_rating" in r for r in check.ratings.values())
    names = ["axial", "radial", "tilting"] + (["p0"] if static else [])
    fig, axes = pyplot().subplots(robot.n, len(names), figsize=(4.2 * len(names), 2.2 * robot.n + 1.0),
                                  squeeze=False, sharex=True, layout="constrained")
    titles = {"axial": "axial force F_a [N]", "radial": "radial force F_r [N]", "tilting": "tilting moment M [N m]",
              "p0": "P0 = F_r + 2M/d_p + 0.44|F_a| [N]"}
    for j, label in enumerate(joint_labels(robot)):
        r = check.ratings.get(j, {}) if check is not None else {}
        for ax, name in zip(axes[j], names, strict=True):
            if name == "p0":
                if "bearing.pitch_diameter" not in r:
                    ax.set_visible(False)
                    continue
                values = static_equivalent_load(loads.axial[:, j], loads.radial[:, j], loads.tilting[:, j],
                                                r["bearing.pitch_diameter"])
            else:
                values = getattr(loads, name)[:, j]
            _bearing_panel(ax, duty.t, values, _bearing_limits(check, j, name))
            if j == 0:
                ax.set_title(titles[name], fontsize="small")
        failing = [f for f in _failures(check, j) if f.startswith("bearing.")]
        axes[j][0].set_ylabel(label + ("\nFAILS" if failing else ""), fontsize="small",
                              color=FAIL if failing else "black")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{robot.name}: output bearing loads about the bearing centres "
                 f"({', '.join(f'{d:g}' for d in loads.offset)} m along the axes)")
    return fig
