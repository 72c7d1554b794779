"""Figures of joint torques, joint reaction loads, and drawings of an arm.

matplotlib is imported lazily with the non-interactive Agg backend when no backend is set,
so plotting works on machines without a display.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Sequence
    from types import ModuleType

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike, NDArray

    from nedyn.dynamics.loads import JointLoads
    from nedyn.model.robot import Robot


def pyplot() -> ModuleType:
    """matplotlib.pyplot, on the Agg backend unless the user chose one."""
    import matplotlib

    if "matplotlib.pyplot" not in __import__("sys").modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def joint_labels(robot: Robot) -> list[str]:
    """The joints' legend labels, ``"1: shoulder"``: 1-based index and name."""
    return [f"{i + 1}: {name}" for i, name in enumerate(robot.joint_names)]


def joint_unit(robot: Robot, i: int, per: str = "") -> str:
    """Unit of joint ``i``'s effort (``per=""``: N m or N) or position (``per="q"``: rad or m, ``"deg"``: deg or m)."""
    revolute = robot.joints[i].joint_type == "revolute"
    if per == "q":
        return "rad" if revolute else "m"
    if per == "deg":
        return "deg" if revolute else "m"
    return "N m" if revolute else "N"


def plot_torques(robot: Robot, t: ArrayLike, tau: NDArray[np.float64], title: str = "Joint torques") -> Figure:
    """Joint torques/forces against time, one line per joint.

    ``t`` (s) has shape (samples,), ``tau`` (N m or N) (samples, n).
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for i, label in enumerate(joint_labels(robot)):
        ax.plot(t, tau[:, i], label=f"{label} [{joint_unit(robot, i)}]")
    ax.set_xlabel("time [s]")
    units = sorted({joint_unit(robot, i) for i in range(robot.n)}, reverse=True)
    ax.set_ylabel("joint torque [N m]" if units == ["N m"] else f"joint torque / force [{' or '.join(units)}]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def _varying(values, atol=1e-9):
    """Indices of the last axis whose entries are not all zero (to within ``atol`` of the largest)."""
    scale = max(float(np.max(np.abs(values))) if values.size else 0.0, 1e-300)
    return [k for k in range(values.shape[-1]) if np.max(np.abs(values[..., k])) > atol * scale]


def plot_joint_loads(robot: Robot, t: ArrayLike, loads: JointLoads, title: str = "Joint reaction loads") -> Figure:
    """Reaction force components and magnitude at every joint, and the moment's.

    ``loads`` is a :class:`nedyn.JointLoads` over ``t`` (batch shape (samples,)); the axes
    of the components are those of ``loads.axes``.  Components that are zero over the whole
    run (fz, nx, ny of a planar arm in world axes) are left out and named in the panel.
    """
    plt = pyplot()
    n = robot.n
    fig, axes = plt.subplots(n, 2, figsize=(10, 2.4 * n + 0.6), squeeze=False, sharex=True)
    for i, label in enumerate(joint_labels(robot)):
        ax_f, ax_m = axes[i]
        for ax, values, sym, unit in ((ax_f, loads.force[:, i], "f", "N"), (ax_m, loads.moment[:, i], "n", "N m")):
            shown = _varying(values)
            for k in shown:
                ax.plot(t, values[:, k], label=f"{sym}{'xyz'[k]}")
            ax.plot(t, np.linalg.norm(values, axis=-1), "k--", label=f"|{sym}|")
            hidden = [f"{sym}{'xyz'[k]}" for k in range(3) if k not in shown]
            if hidden:
                ax.text(0.01, 0.03, f"{', '.join(hidden)} = 0 throughout", transform=ax.transAxes,
                        fontsize="x-small", color="0.35")
            ax.set_ylabel((f"joint {label}\nforce" if sym == "f" else "moment") + f" [{unit}]", fontsize="small")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize="x-small", ncol=4, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{title} (parent on child, about the joint origin, {loads.axes} axes)")
    fig.tight_layout()
    return fig


def arm_points(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """World positions (m) of the base, every joint origin and the tool: ``(..., n + 2, 3)``.

    For serial arms this is the chain to draw; for trees, pair each body with its parent
    (see :func:`draw_arm`).
    """
    from nedyn.dynamics.kinematics import body_poses, frame_pose

    poses = body_poses(robot, q)
    tool = frame_pose(robot, q)[..., :3, 3]
    base = np.zeros(poses.shape[:-3] + (1, 3))
    return np.concatenate([base, poses[..., :3, 3], tool[..., None, :]], axis=-2)


def nice_number(x: float) -> float:
    """The largest of 1, 2, 5 times a power of ten that is not above ``x`` (> 0): a scale bar's length."""
    exponent = np.floor(np.log10(x))
    for step in (5.0, 2.0, 1.0):
        if step * 10 ** exponent <= x:
            return float(step * 10 ** exponent)
    return float(10 ** exponent)


def _poses_in_plane(robot, q, i0, i1):
    from nedyn.dynamics.kinematics import body_poses, frame_pose

    origins = body_poses(robot, q)[..., :3, 3]
    tool = frame_pose(robot, q)[..., :3, 3]
    return origins[..., [i0, i1]], tool[..., [i0, i1]]


def draw_arm(robot: Robot, q: ArrayLike, ax: Axes | None = None, loads: JointLoads | None = None,
             title: str | None = None, plane: str = "xy", times: Sequence[float] | NDArray[np.float64] | None = None
             ) -> Figure:
    """Draw the arm as a stick figure at one or several configurations, optionally with reaction forces.

    Parameters
    ----------
    robot : Robot
    q : ndarray (n,) or (k, n)
        Joint positions (rad, m); several are drawn from faint (first) to solid (last).
    ax : matplotlib Axes, optional
    loads : JointLoads, optional
        The loads at those configurations, in world axes.  Draws f_{i-1,i} at each joint as an
        arrow; all arrows share one scale (N per m of the drawing), shown by a scale bar, so
        their lengths compare across joints and instants.
    plane : {"xy", "xz", "yz"}
        Projection for the drawing (the planar arm lives in xy).
    times : (k,) array, optional
        The instants (s), written next to each drawing's tip.
    """
    plt = pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 6))
    else:
        fig = ax.figure
    i0, i1 = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}[plane]
    qs = np.atleast_2d(np.asarray(q, dtype=float))
    origins, tool = _poses_in_plane(robot, qs, i0, i1)            # (k, n, 2), (k, 2)
    reach = max(float(np.max(np.abs(np.concatenate([origins.reshape(-1, 2), tool])))), 1e-3)
    last = robot.frame(None).body
    for k in range(len(qs)):
        alpha = 1.0 if k == len(qs) - 1 else 0.25 + 0.5 * k / max(len(qs) - 1, 1)
        for i, body in enumerate(robot.bodies):
            start = np.zeros(2) if body.parent < 0 else origins[k, body.parent]
            ax.plot(*np.stack([start, origins[k, i]]).T, "-", color="tab:blue", lw=4, alpha=alpha,
                    solid_capstyle="round")
        ax.plot(*np.stack([origins[k, last], tool[k]]).T, "-", color="tab:blue", lw=4, alpha=alpha,
                solid_capstyle="round")
        ax.plot(origins[k, :, 0], origins[k, :, 1], "o", color="k", ms=6, alpha=alpha,
                label="joints" if k == len(qs) - 1 else None)
        if times is not None:
            ax.annotate(f"t = {times[k]:.2f} s", tool[k], textcoords="offset points", xytext=(4, 4),
                        fontsize="x-small", alpha=alpha)
    ax.plot([0], [0], "s", color="k", ms=10, label="base")
    extent = reach
    if loads is not None:
        force = np.asarray(loads.force).reshape(len(qs), robot.n, 3)[..., [i0, i1]]
        extent = _force_arrows(ax, robot, origins, force, reach)
    ax.set_aspect("equal")
    ax.set_xlim(-1.2 * extent, 1.2 * extent)
    ax.set_ylim(-1.2 * extent, 1.2 * extent)
    ax.set_xlabel(f"{plane[0]} [m]")
    ax.set_ylabel(f"{plane[1]} [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper right")
    ax.set_title(title or f"{robot.name} at q = {np.array2string(qs[-1], precision=2)}")
    return fig


def _force_arrows(ax, robot, origins, force, reach):
    """Arrows of the reaction forces (k, n, 2) at the joint origins, one scale for all, and its scale bar.

    The largest force is drawn 0.6 ``reach`` long; returns the half-width the drawing needs.
    """
    largest = max(float(np.max(np.linalg.norm(force, axis=-1))), 1e-12)
    metres_per_newton = 0.6 * reach / largest
    tips = origins + metres_per_newton * force
    extent = max(reach, float(np.max(np.abs(tips))))
    for k in range(force.shape[0]):
        alpha = 1.0 if k == force.shape[0] - 1 else 0.45
        for i in range(robot.n):
            ax.annotate("", xy=tips[k, i], xytext=origins[k, i],
                        arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=2.2, alpha=alpha, mutation_scale=16))
            if k == force.shape[0] - 1:
                ax.annotate(f"f{i},{i + 1} = {np.linalg.norm(force[k, i]):.3g} N", tips[k, i],
                            textcoords="offset points", xytext=(4, -4), color="tab:red", fontsize="small")
    bar = nice_number(largest / 2)                     # N shown by the scale bar
    x0, y0 = -1.12 * extent, -1.1 * extent
    ax.annotate("", xy=(x0 + metres_per_newton * bar, y0), xytext=(x0, y0),
                arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=2.2, mutation_scale=16))
    ax.text(x0, y0 + 0.05 * extent, f"force scale: {bar:g} N", color="tab:red", fontsize="small")
    return extent
