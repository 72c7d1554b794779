"""A logged motion in one form, whatever wrote it: :class:`Log`."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from nedyn.logs.columns import name_order

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

QUANTITIES = ("q", "qd", "qdd", "tau")


@dataclass(frozen=True)
class Log:
    """A logged motion: time stamps, joint positions and torques, optionally velocities and accelerations.

    Attributes
    ----------
    t : ndarray (N,)
        Time stamps (s); ROS bags: seconds since the first message.
    q : ndarray (N, n)
        Joint positions (rad, m).
    qd, qdd : ndarray (N, n) or None
        Joint velocities (rad/s, m/s) and accelerations (rad/s^2, m/s^2) when the log has them.
    tau : ndarray (N, n)
        Joint torques (N m) and forces (N).
    joint_names : tuple of str or None
        The joints of the columns, in order (the robot's when read with one); None when the
        log numbers its joints and no robot was given.
    source : str
        The file read.
    notes : tuple of str
        What was done to the data (format, columns, conversion, resampling).
    resampling : dict or None
        Set by :meth:`resample`: ``rate`` (Hz), ``max_shift`` and ``rms_shift`` (s, how far
        the original stamps lay from the grid), ``step`` (median original step, s),
        ``largest_gap`` (s), ``sorted`` and ``dropped`` (stamps out of order, repeated), ``cut``
        (grid points before and after the log's stamps, left out).
    torque_source : {"measured", "current", "model"}
        What ``tau`` is: a measured joint torque, motor currents turned into torques with torque
        constants (:mod:`nedyn.logs.torques`), or the controller's own model torque (which holds
        the payload the controller is configured with: read only with ``torque_source="model"``).
    wrench : ndarray (N, 6) or None
        A wrist force/torque sensor's force (N) then moment (N m), when the log has one.
    wrench_axes : {"sensor", "world"}
        The axes ``wrench`` is given in: the sensor's own, or the robot's base (UR's ``actual_TCP_force``).
    wrench_frame : str or None
        The frame the source names for the wrench (a WrenchStamped's ``frame_id``; ``"TCP"`` for RTDE).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray | None = None
    qdd: np.ndarray | None = None
    tau: np.ndarray | None = None
    joint_names: tuple[str, ...] | None = None
    source: str = ""
    notes: tuple[str, ...] = ()
    resampling: dict[str, Any] | None = None
    torque_source: str = "measured"
    wrench: np.ndarray | None = None
    wrench_axes: str = "sensor"
    wrench_frame: str | None = None

    @property
    def n(self) -> int:
        return self.q.shape[1]

    def arrays(self) -> dict[str, np.ndarray | None]:
        """{"q": q, "qd": qd, "qdd": qdd, "tau": tau} (None where absent)."""
        return {name: getattr(self, name) for name in QUANTITIES}

    def take(self, keep: ArrayLike) -> Log:
        """A copy with only the samples ``keep`` (a boolean mask or indices over the samples)."""
        index = np.asarray(keep)
        arrays: dict[str, Any] = {k: None if v is None else v[index]
                                  for k, v in {**self.arrays(), "wrench": self.wrench}.items()}
        return replace(self, t=np.asarray(self.t)[index], **arrays)

    def resample(self, rate: float | None = None, t: ArrayLike | None = None) -> Log:
        """A copy on a uniform grid of ``rate`` Hz from the first stamp (or on the stamps ``t``).

        Stamps out of order are sorted and repeated stamps dropped first.  Positions, velocities
        and accelerations are interpolated by cubic splines (smooth signals, whose derivatives
        the identification estimates next), torques linearly (noisy signals a spline would make
        ring), a wrench linearly.  ``resampling`` and ``notes`` say how far the stamps were moved.
        Stamps ``t`` beyond the log's first or last stamp are left out (the common span of the two
        time bases; nothing is extrapolated), and counted in ``resampling["cut"]``.
        """
        from nedyn.logs.resample import resample_log

        return resample_log(self, rate, t)

    def for_robot(self, robot: Robot) -> Log:
        """This log with its joints in ``robot``'s order (matched by name when the log names them)."""
        if self.joint_names is None or tuple(self.joint_names) == tuple(robot.joint_names):
            if self.n != robot.n:
                raise ValueError(f"log {self.source or ''}: has {self.n} joints, robot '{robot.name}' {robot.n}")
            return self if self.joint_names is not None else replace(self, joint_names=tuple(robot.joint_names))
        order = name_order(self.joint_names, robot, f"log {self.source}".strip())
        reordered: dict[str, Any] = {k: (None if v is None else v[:, order]) for k, v in self.arrays().items()}
        return replace(self, joint_names=tuple(robot.joint_names), **reordered)
