"""The torque split over time: inertial, centripetal, Coriolis, gravity and friction stacked, one panel per joint."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nedyn.plotting.core import joint_unit, pyplot

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    from nedyn.dynamics.split import TorqueTerms
    from nedyn.model.robot import Robot

COLORS = {"inertial": "tab:blue", "centripetal": "tab:orange", "coriolis": "tab:green", "gravity": "tab:purple",
          "friction": "tab:gray"}
LABELS = {"inertial": "inertial M(q) q̈", "centripetal": "centripetal (q̇ᵢ²)", "coriolis": "Coriolis (q̇ᵢq̇ⱼ)",
          "gravity": "gravity g(q)", "friction": "friction"}


def plot_torque_split(robot: Robot, t: ArrayLike, terms: TorqueTerms, title: str = "Joint torque split") -> Figure:
    """Each joint's torque as a stack of its terms against time, with the total as a black line.

    Positive parts are stacked upwards from zero and negative parts downwards, so at every
    instant the coloured band above zero minus the band below it is the total.  Terms that
    are zero over the whole run (friction of a frictionless model, the Coriolis term of the
    last joint of a planar arm) are left out of that joint's legend.

    Parameters
    ----------
    robot : nedyn.Robot
        For the joint names and units (N m revolute, N prismatic).
    t : ndarray (samples,)
        Times (s).
    terms : nedyn.TorqueTerms
        The terms over ``t`` (each (samples, n); N m, N), from :func:`nedyn.torque_terms`.
    """
    plt = pyplot()
    n = robot.n
    t = np.asarray(t, dtype=float)
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.3 * n + 0.9), squeeze=False, sharex=True)
    for i in range(n):
        ax = axes[i, 0]
        below, above = np.zeros_like(t), np.zeros_like(t)
        for name, values in terms.items():
            part = values[:, i]
            if not np.any(part):
                continue
            pos, neg = np.clip(part, 0, None), np.clip(part, None, 0)
            ax.fill_between(t, above, above + pos, color=COLORS[name], alpha=0.75, lw=0, label=LABELS[name])
            ax.fill_between(t, below + neg, below, color=COLORS[name], alpha=0.75, lw=0)
            above, below = above + pos, below + neg
        ax.plot(t, terms.total[:, i], "k-", lw=1.4, label="total τ")
        ax.axhline(0.0, color="k", lw=0.5)
        kind = "torque" if robot.joints[i].joint_type == "revolute" else "force"
        ax.set_ylabel(f"joint {i + 1} ({robot.joint_names[i]})\n{kind} [{joint_unit(robot, i)}]", fontsize="small")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig
