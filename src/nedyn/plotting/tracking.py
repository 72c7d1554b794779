"""Figures of a simulation: joint motion against its reference, and tracking errors side by side."""

from __future__ import annotations

import numpy as np

from .core import pyplot


def _units(joint_types):
    return ["rad" if kind == "revolute" else "m" for kind in joint_types]


def plot_tracking(result, robot=None, title="Tracking"):
    """Joint positions against the reference (left) and the tracking error q_ref - q (right), one row per joint.

    ``result`` is a :class:`nedyn.SimulationResult` with a reference; ``robot`` (optional)
    gives the units (rad or m) from its joint types.
    """
    if result.q_ref is None:
        raise ValueError("plot_tracking: this simulation had no reference")
    plt = pyplot()
    n = result.q.shape[1]
    units = _units([b.joint_type for b in robot.bodies]) if robot is not None else ["rad"] * n
    fig, axes = plt.subplots(n, 2, figsize=(10, 2.2 * n + 0.8), squeeze=False, sharex=True)
    for i in range(n):
        ax_q, ax_e = axes[i]
        ax_q.plot(result.t, result.q_ref[:, i], "k--", lw=1, label="reference")
        ax_q.plot(result.t, result.q[:, i], lw=1.5, label="simulated")
        ax_e.plot(result.t, result.error[:, i], color="tab:red", lw=1.2)
        ax_q.set_ylabel(f"{result.joint_names[i]} [{units[i]}]", fontsize="small")
        ax_e.set_ylabel(f"error [{units[i]}]", fontsize="small")
        for ax in (ax_q, ax_e):
            ax.grid(True, alpha=0.3)
        if i == 0:
            ax_q.legend(fontsize="x-small")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    status = "" if result.success else f" - FAILED at t={result.failure_time:.3g} s"
    fig.suptitle(f"{title}: peak |error| {np.max(np.abs(result.error)):.3g}{status}")
    fig.tight_layout()
    return fig


def plot_tracking_errors(results, title="Tracking error"):
    """Tracking errors of several runs on shared axes, one panel per joint.

    ``results`` maps a label (e.g. "exact model", "unknown 5 kg payload") to a
    :class:`nedyn.SimulationResult` with a reference.
    """
    plt = pyplot()
    first = next(iter(results.values()))
    n = first.q.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.2 * n + 0.8), squeeze=False, sharex=True)
    for label, res in results.items():
        if res.q_ref is None:
            raise ValueError(f"plot_tracking_errors: run '{label}' had no reference")
        peak = np.max(np.abs(res.error))
        for i in range(n):
            axes[i, 0].plot(res.t, res.error[:, i], lw=1.3, label=f"{label} (peak {peak:.2g})" if i == 0 else None)
    for i in range(n):
        axes[i, 0].set_ylabel(f"{first.joint_names[i]}\nq_ref - q", fontsize="small")
        axes[i, 0].grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize="small")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_motion(result, title="Joint motion"):
    """Joint positions and velocities of a simulation against time (two panels)."""
    plt = pyplot()
    fig, (ax_q, ax_qd) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for i, name in enumerate(result.joint_names):
        ax_q.plot(result.t, result.q[:, i], label=name)
        ax_qd.plot(result.t, result.qd[:, i], label=name)
    ax_q.set_ylabel("q [rad, m]")
    ax_qd.set_ylabel("qd [rad/s, m/s]")
    ax_qd.set_xlabel("time [s]")
    for ax in (ax_q, ax_qd):
        ax.grid(True, alpha=0.3)
    ax_q.legend(fontsize="x-small", ncol=min(4, len(result.joint_names)))
    status = "" if result.success else f" - FAILED at t={result.failure_time:.3g} s: {result.message}"
    fig.suptitle(title + status)
    fig.tight_layout()
    return fig
