"""Animations of a simulated arm: a planar drawing (GIF via Pillow, MP4 when ffmpeg exists) or a 3-D stick figure."""

from __future__ import annotations

import os
import shutil
import tempfile
from typing import TYPE_CHECKING

import numpy as np

from nedyn.dynamics.kinematics import body_poses, frame_pose
from nedyn.io import atomic_write, check_writable
from nedyn.plotting.core import arm_points, draw_arm, pyplot

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from nedyn.model.robot import Robot
    from nedyn.simulation.result import SimulationResult

_PLANES = {"xy": 2, "xz": 1, "yz": 0}     # plane -> the coordinate that stays constant in it


def motion_plane(robot: Robot, q: ArrayLike, rtol: float = 1e-9) -> str | None:
    """``"xy"``, ``"xz"`` or ``"yz"`` when every joint origin and the tool stay in that plane over ``q`` (k, n);
    else None."""
    points = np.concatenate([body_poses(robot, q)[..., :3, 3], frame_pose(robot, q)[..., None, :3, 3]], axis=-2)
    points = points.reshape(-1, 3)
    scale = max(float(np.max(np.abs(points))), 1e-9)
    for plane, axis in _PLANES.items():
        if np.ptp(points[:, axis]) <= rtol * scale and abs(points[0, axis]) <= rtol * scale:
            return plane
    return None


def _frames(t, q, fps, max_frames):
    """Sample times at ``fps`` over the run (at most ``max_frames``) and q interpolated there."""
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    count = int(min(max_frames, max(2, np.floor((t[-1] - t[0]) * fps) + 1)))
    times = np.linspace(t[0], t[-1], count)
    return times, np.stack([np.interp(times, t, q[:, j]) for j in range(q.shape[1])], axis=-1)


def _segments(robot):
    """Index pairs into :func:`nedyn.plotting.core.arm_points` rows (base, joint origins, tool) to draw as links."""
    pairs = [(0 if b.parent < 0 else b.parent + 1, i + 1) for i, b in enumerate(robot.bodies)]
    pairs.append((robot.frame(None).body + 1, len(robot.bodies) + 1))
    return np.array(pairs)


def animate_arm(robot: Robot, t: ArrayLike, q: ArrayLike, path: str, fps: int = 20, force: bool = False,
                max_frames: int = 300, title: str | None = None, dpi: float = 72) -> str:
    """Write an animation of the arm moving through ``q`` (k, n) at times ``t`` (k,) to ``path``.

    A planar motion is drawn in its plane (the first frame by :func:`nedyn.plotting.core.draw_arm`,
    then its links follow the motion); any other as a 3-D stick figure.  ``.gif`` uses
    Pillow; ``.mp4`` needs ffmpeg on the PATH.  The file is written whole or not at all,
    and an existing one only with ``force``.
    """
    from matplotlib import animation

    ext = os.path.splitext(path)[1].lower()
    if ext not in (".gif", ".mp4"):
        raise ValueError(f"{path}: animation format must be .gif or .mp4")
    if ext == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError(f"{path}: writing MP4 needs ffmpeg on the PATH; write a .gif instead")
    check_writable([path], force)
    times, qs = _frames(t, q, fps, max_frames)
    points = arm_points(robot, qs)                 # (frames, n + 2, 3), one batched call
    plane = motion_plane(robot, qs)
    scene = _planar_scene if plane is not None else _spatial_scene
    fig, draw = scene(robot, qs, points, _segments(robot), plane, times, title or robot.name)
    anim = animation.FuncAnimation(fig, draw, frames=len(times), interval=1000.0 / fps)
    writer = animation.PillowWriter(fps=fps) if ext == ".gif" else animation.FFMpegWriter(fps=fps)
    # the frames' file is made beside the target (not in the system temp folder), so that an interrupted
    # run inside a staged CLI output set leaves nothing behind in /tmp
    target_dir = os.path.dirname(os.path.abspath(path))
    os.makedirs(target_dir, exist_ok=True)
    folder = tempfile.mkdtemp(prefix=".nedyn-anim-", dir=target_dir)
    try:
        tmp = os.path.join(folder, "animation" + ext)
        _save(anim, tmp, writer, dpi)
        with open(tmp, "rb") as fh:
            atomic_write(path, fh.read(), force)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        pyplot().close(fig)
    return path


def _planar_scene(robot, qs, points, pairs, plane, times, label):
    """(figure, draw(k)) of a motion in one plane: draw_arm's first frame faded, the links animated over it."""
    i0, i1 = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}[plane]
    reach = max(float(np.max(np.abs(points))), 1e-3)
    fig, ax = pyplot().subplots(figsize=(4.5, 4.5))
    draw_arm(robot, qs[0], ax=ax, plane=plane)
    for line in list(ax.lines):                # keep draw_arm's axes and styling, animate our own links
        line.set_alpha(0.15)
    links = [ax.plot([], [], "-", color="tab:blue", lw=4, solid_capstyle="round")[0] for _ in pairs]
    joints, = ax.plot([], [], "o", color="k", ms=6)
    ax.set_xlim(-1.1 * reach, 1.1 * reach)
    ax.set_ylim(-1.1 * reach, 1.1 * reach)
    fig.tight_layout()

    def draw(k):
        pts = points[k]
        for line, (a, b) in zip(links, pairs, strict=True):
            line.set_data([pts[a, i0], pts[b, i0]], [pts[a, i1], pts[b, i1]])
        joints.set_data(pts[1:-1, i0], pts[1:-1, i1])
        ax.set_title(f"{label}  t = {times[k]:.2f} s")
        return [*links, joints]

    return fig, draw


def _spatial_scene(robot, qs, points, pairs, plane, times, label):
    """(figure, draw(k)) of a motion in space: a 3-D stick figure in axes scaled to the arm's reach (m)."""
    reach = max(float(np.max(np.abs(points))), 1e-3)
    fig = pyplot().figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="3d")
    stamp = fig.text(0.5, 0.97, "", ha="center", va="top")
    links = [ax.plot([], [], [], "-", color="tab:blue", lw=3)[0] for _ in pairs]
    for setter in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setter(-reach, reach)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")

    def draw(k):
        pts = points[k]
        for line, (a, b) in zip(links, pairs, strict=True):
            line.set_data_3d([pts[a, 0], pts[b, 0]], [pts[a, 1], pts[b, 1]], [pts[a, 2], pts[b, 2]])
        stamp.set_text(f"{label}  t = {times[k]:.2f} s")
        return links

    return fig, draw


def _save(anim, path, writer, dpi):
    """``anim.save``; an interruption (Ctrl-C, the CLI's SIGTERM) stays an interruption.

    matplotlib finishes its writer in a ``finally``; interrupted before the first frame, that
    fails with an IndexError which would hide the interruption behind a traceback."""
    try:
        anim.save(path, writer=writer, dpi=dpi)
    except Exception as exc:
        cause = exc.__context__
        while cause is not None:
            if not isinstance(cause, Exception):      # KeyboardInterrupt, nedyn.cli.Terminated
                raise cause from None
            cause = cause.__context__
        raise


def animate_result(robot: Robot, result: SimulationResult, path: str, fps: int = 20, force: bool = False,
                   max_frames: int = 300, title: str | None = None) -> str:
    """:func:`animate_arm` on a :class:`nedyn.SimulationResult`."""
    if len(result.t) < 2:
        raise ValueError("animate_result: the simulation has fewer than two samples")
    return animate_arm(robot, result.t, result.q, path, fps=fps, force=force, max_frames=max_frames, title=title)
