"""Figures of a simulation: joint motion against its reference, and tracking errors side by side."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nedyn.plotting.core import pyplot

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from matplotlib.figure import Figure

    from nedyn.model.robot import Robot
    from nedyn.simulation.result import SimulationResult


def plot_tracking(result: SimulationResult, robot: Robot | None = None, title: str = "Tracking",
                  degrees: bool = False) -> Figure:
    """Joint positions against the reference (left) and the tracking error q_ref - q (right), one row per joint.

    ``result`` is a :class:`nedyn.SimulationResult` with a reference; ``robot`` (optional)
    gives the units (rad or m) from its joint types.
    """
    q_ref, error = result.q_ref, result.error
    if q_ref is None or error is None:
        raise ValueError("plot_tracking: this simulation had no reference")
    plt = pyplot()
    n = result.q.shape[1]
    shown = _display(robot, n, degrees)
    fig, axes = plt.subplots(n, 2, figsize=(10, 2.2 * n + 0.8), squeeze=False, sharex=True)
    for i in range(n):
        ax_q, ax_e = axes[i]
        factor, unit, _ = shown[i]
        ax_q.plot(result.t, q_ref[:, i] * factor, "k--", lw=1, label="reference")
        ax_q.plot(result.t, result.q[:, i] * factor, lw=1.5, label="simulated")
        ax_e.plot(result.t, error[:, i] * factor, color="tab:red", lw=1.2)
        ax_q.set_ylabel(f"{result.joint_names[i]} [{unit}]", fontsize="small")
        ax_e.set_ylabel(f"error q_ref - q [{unit}]", fontsize="small")
        for ax in (ax_q, ax_e):
            ax.grid(True, alpha=0.3)
        if i == 0:
            ax_q.legend(fontsize="x-small")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    status = "" if result.success else f" - FAILED at t={result.failure_time:.3g} s"
    peak = ", ".join(f"{np.max(np.abs(error[:, i])) * f:.3g} {u}" for i, (f, u, _) in enumerate(shown))
    fig.suptitle(f"{title}: peak |error| per joint {peak}{status}")
    fig.tight_layout()
    return fig


def plot_tracking_errors(results: Mapping[str, SimulationResult], title: str = "Tracking error",
                         units: str | Sequence[str | None] | None = None) -> Figure:
    """Tracking errors of several runs on shared axes, one panel per joint.

    ``results`` maps a label (e.g. "exact model", "unknown 5 kg payload") to a
    :class:`nedyn.SimulationResult` with a reference.  ``units``: ``"deg"`` plots every joint
    in degrees (for all-revolute arms), otherwise the joints' own units (``"rad"`` or ``"m"``,
    labelled as such; default "rad" for every joint, or a list of one unit per joint).
    """
    plt = pyplot()
    first = next(iter(results.values()))
    n = first.q.shape[1]
    per_joint = [units] * n if units in (None, "deg", "rad") else list(units)
    per_joint = ["rad" if u is None else u for u in per_joint]
    factor = np.array([180.0 / np.pi if u == "deg" else 1.0 for u in per_joint])
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.2 * n + 0.8), squeeze=False, sharex=True)
    for label, res in results.items():
        run_error = res.error
        if run_error is None:
            raise ValueError(f"plot_tracking_errors: run '{label}' had no reference")
        error = run_error * factor
        peak = np.max(np.abs(error))
        for i in range(n):
            axes[i, 0].plot(res.t, error[:, i], lw=1.3, label=f"{label} (peak {peak:.2g})" if i == 0 else None)
    for i in range(n):
        axes[i, 0].set_ylabel(f"{first.joint_names[i]}\nq_ref - q [{per_joint[i]}]", fontsize="small")
        axes[i, 0].grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize="small")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _display(robot: Robot | None, n: int, degrees: bool) -> list[tuple[float, str, str]]:
    """Per joint: (factor from SI, position unit, rate unit) for the plots."""
    kinds = [b.joint_type for b in robot.joints] if robot is not None else ["revolute"] * n
    out = []
    for kind in kinds:
        if kind != "revolute":
            out.append((1.0, "m", "m/s"))
        else:
            out.append((180.0 / np.pi, "deg", "deg/s") if degrees else (1.0, "rad", "rad/s"))
    return out


def plot_motion(result: SimulationResult, title: str = "Joint motion", robot: Robot | None = None,
                degrees: bool = False) -> Figure:
    """Joint positions and velocities of a simulation against time (two panels).

    ``robot`` gives the units from its joint types (rad or m); ``degrees`` draws revolute joints in degrees.
    """
    plt = pyplot()
    fig, (ax_q, ax_qd) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    shown = _display(robot, result.q.shape[1], degrees)
    for i, name in enumerate(result.joint_names):
        factor, unit, rate = shown[i]
        ax_q.plot(result.t, result.q[:, i] * factor, label=f"{name} [{unit}]")
        ax_qd.plot(result.t, result.qd[:, i] * factor, label=f"{name} [{rate}]")
    units = sorted({u for _, u, _ in shown})
    rates = sorted({r for _, _, r in shown})
    ax_q.set_ylabel(f"position q [{', '.join(units)}]")
    ax_qd.set_ylabel(f"velocity q̇ [{', '.join(rates)}]")
    ax_qd.set_xlabel("time [s]")
    for ax in (ax_q, ax_qd):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small", ncol=min(4, len(result.joint_names)))
    status = "" if result.success else f" - FAILED at t={result.failure_time:.3g} s: {result.message}"
    fig.suptitle(title + status)
    fig.tight_layout()
    return fig


def plot_energy(robot: Robot, result: SimulationResult, title: str = "Energy") -> Figure:
    """Kinetic, potential and total energy of a simulated motion (J) against time.

    For a passive, frictionless arm the total stays constant: the plot shows how well the
    integrator keeps it (the largest drift is written in the title).
    """
    from nedyn.dynamics.terms import kinetic_energy, potential_energy

    plt = pyplot()
    kinetic = kinetic_energy(robot, result.q, result.qd)
    potential = potential_energy(robot, result.q)
    total = kinetic + potential
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(result.t, kinetic, label="kinetic")
    ax.plot(result.t, potential, label="potential")
    ax.plot(result.t, total, "k-", lw=1.5, label="total")
    drift = float(np.max(np.abs(total - total[0]))) if len(total) else 0.0
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [J]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(f"{title} (total varies by {drift:.2g} J)")
    fig.tight_layout()
    return fig
