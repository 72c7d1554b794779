"""A duty cycle: the design numbers of every joint along one motion (peaks, rms, catalogue averages).

``nedyn.duty_cycle(robot, t, q)`` computes the joint loads along a sampled motion, splits them
into bearing components (:mod:`nedyn.dynamics.components`) and reduces them to what gear,
bearing and motor selection asks for; ``duty.check(ratings)`` then checks given ratings
(:mod:`nedyn.design.ratings`).  Time averages use trapezoidal weights of the time stamps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design import catalogue
from nedyn.design.report import markdown_table, number
from nedyn.dynamics.components import BearingLoads, joint_offsets, local_components
from nedyn.dynamics.reduction import independent_only
from nedyn.io import Tabular

if TYPE_CHECKING:
    import os

    from numpy.typing import ArrayLike, NDArray

    from nedyn.design.check import RatingCheck
    from nedyn.dynamics.loads import JointLoads
    from nedyn.io import Columns
    from nedyn.model.robot import Robot

# (attribute, unit of a revolute joint, unit of a prismatic one, what it is); the table's columns
COLUMNS = (
    ("peak_torque", "N m", "N", "largest magnitude of the torque"),
    ("peak_torque_time", "s", "s", "time of the peak torque"),
    ("rms_torque", "N m", "N", "time-weighted rms torque"),
    ("average_torque", "N m", "N", "speed-weighted cubic mean torque, gear catalogues"),
    ("average_speed", "rad/s", "m/s", "time-weighted mean magnitude of the speed"),
    ("peak_speed", "rad/s", "m/s", "largest magnitude of the speed"),
    ("peak_power", "W", "W", "largest magnitude of torque x speed"),
    ("peak_axial", "N", "N", "largest magnitude of the axial force"),
    ("peak_axial_time", "s", "s", "time of the peak axial force"),
    ("peak_radial", "N", "N", "max radial force"),
    ("peak_radial_time", "s", "s", "time of the peak radial force"),
    ("peak_tilting", "N m", "N m", "max tilting moment"),
    ("peak_tilting_time", "s", "s", "time of the peak tilting moment"),
    ("average_axial", "N", "N", "speed-weighted 10/3-power mean axial magnitude (bearing catalogues)"),
    ("average_radial", "N", "N", "speed-weighted 10/3-power mean radial force"),
    ("average_tilting", "N m", "N m", "speed-weighted 10/3-power mean tilting moment"),
)


@dataclass(frozen=True, eq=False)
class DutyCycle(Tabular):
    """Per-joint design numbers of one motion; every statistic is an ``(n,)`` array (see ``COLUMNS``).

    Attributes
    ----------
    robot : Robot
        The robot the cycle was computed for, payload included (without joint friction and armature
        when ``joint_dynamics`` is False).
    t : ndarray (N,)
        Time stamps (s).
    q, qd, qdd : ndarray (N, n)
        The motion: joint positions (rad, m), velocities (rad/s, m/s), accelerations (rad/s^2, m/s^2).
    tau : ndarray (N, n)
        Joint torques (N m, N) by inverse dynamics, the model's friction and armature included
        unless ``joint_dynamics`` is False: what the drive supplies.
    joint_loads : JointLoads
        The joint reaction loads along the motion, in local axes (each joint's own frame).
    loads : BearingLoads
        Their axial, radial, tilting and torque components along the motion.
    peak_torque, peak_torque_time, rms_torque, average_torque, average_speed, peak_speed, peak_power : ndarray (n,)
        Torque statistics, the torque being ``loads.torque`` (through the joint's output bearing
        and gear): N m for a revolute, N for a prismatic joint; speeds rad/s or m/s, power W,
        times s (``COLUMNS`` says each one's unit and meaning).
    peak_axial, peak_axial_time, peak_radial, peak_radial_time, peak_tilting, peak_tilting_time : ndarray (n,)
        Peak bearing loads (axial and radial force N, tilting moment N m) and when they occur (s).
    average_axial, average_radial, average_tilting : ndarray (n,)
        Speed-weighted 10/3-power means, as bearing catalogues ask (N, N, N m).
    joint_dynamics : bool
        Whether the model's joint friction and armature are in ``tau`` (``duty_cycle(joint_dynamics=)``).
    f_ext, f_ext_axes :
        The external wrenches on the bodies along the cycle, as given (None: none), and their axes.
    """

    robot: Robot
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    tau: NDArray[np.float64]
    joint_loads: JointLoads
    loads: BearingLoads
    peak_torque: NDArray[np.float64]
    peak_torque_time: NDArray[np.float64]
    rms_torque: NDArray[np.float64]
    average_torque: NDArray[np.float64]
    average_speed: NDArray[np.float64]
    peak_speed: NDArray[np.float64]
    peak_power: NDArray[np.float64]
    peak_axial: NDArray[np.float64]
    peak_axial_time: NDArray[np.float64]
    peak_radial: NDArray[np.float64]
    peak_radial_time: NDArray[np.float64]
    peak_tilting: NDArray[np.float64]
    peak_tilting_time: NDArray[np.float64]
    average_axial: NDArray[np.float64]
    average_radial: NDArray[np.float64]
    average_tilting: NDArray[np.float64]
    joint_dynamics: bool = True
    f_ext: NDArray[np.float64] | None = None
    f_ext_axes: str = "world"

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def durations(self) -> NDArray[np.float64]:
        """(N,) the time each sample stands for (trapezoidal weights, s)."""
        return catalogue.sample_durations(self.t)

    def columns(self) -> Columns:
        """One row per joint, ``joint`` (the names) first, the other columns named as the attributes: what
        ``table()``, ``to_csv()`` and ``to_dataframe()`` give."""
        out: dict[str, Any] = {"joint": self.robot.joint_names}
        out.update((name, getattr(self, name)) for name, *_ in COLUMNS)
        return out

    def at_offsets(self, offset: ArrayLike) -> DutyCycle:
        """The same motion and loads with the bearing centres at ``offset`` (m, one or one per joint), split anew."""
        offsets = joint_offsets(offset, self.robot.n)
        if np.array_equal(offsets, self.loads.offset):
            return self
        return reduced(self.robot, self.t, (self.q, self.qd, self.qdd), self.joint_loads, offsets,
                       self.joint_dynamics, self.f_ext, self.f_ext_axes)

    def check(self, ratings: dict[str, Any] | str | os.PathLike[str]) -> RatingCheck:
        """Check gear, bearing and motor ratings (a dict or a TOML file): a :class:`RatingCheck`."""
        from nedyn.design.check import check_ratings

        return check_ratings(self, ratings)

    def report(self) -> str:
        """Markdown: the cycle, then one row per quantity and one column per joint, with units."""
        units = [1 if body.joint_type == "revolute" else 2 for body in self.robot.bodies]
        rows = [[f"{column[0]}: {column[3]}"] + [f"{number(float(getattr(self, column[0])[j]))} {column[u]}"
                                                  for j, u in enumerate(units)] for column in COLUMNS]
        head = f"# Duty cycle of {self.robot.name}\n\n{self.t.size} samples over {self.duration:.6g} s; bearing " \
               f"centres {', '.join(f'{d:g}' for d in self.loads.offset)} m along the joint axes; joint friction " \
               f"and armature {'as in the model' if self.joint_dynamics else 'left out (joint dynamics off)'}.\n\n"
        return head + markdown_table(["quantity"] + self.robot.joint_names, rows) + "\n"


def _samples(robot: Robot, x: ArrayLike, name: str, count: int) -> NDArray[np.float64]:
    """``x`` as a finite (count, n) array: one row per time stamp, one column per joint."""
    arr = np.asarray(x, dtype=float)
    if arr.shape != (count, robot.n):
        raise ValueError(f"{name}: expected shape ({count}, {robot.n}) (one row per time stamp, one column "
                         f"per joint of {robot.name}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return arr


def _motion(robot: Robot, t: ArrayLike, q: ArrayLike, qd: ArrayLike | None, qdd: ArrayLike | None, smoothing: float
            ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(t, q, qd, qdd) checked; rates not given come from ``q`` (see :func:`duty_cycle`)."""
    times = np.asarray(t, dtype=float)
    if times.ndim != 1 or times.size < 2:
        raise ValueError(f"t: expected at least 2 time stamps, shape (samples,), got shape {times.shape}")
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise ValueError("t: time stamps must be finite and increasing")
    positions = _samples(robot, q, "q", times.size)
    rates = None if qd is None else _samples(robot, qd, "qd", times.size)
    if qdd is not None:
        accelerations = _samples(robot, qdd, "qdd", times.size)
        if rates is None:
            raise ValueError("qd: give qd with qdd (or neither: both then come from q)")
        return times, positions, rates, accelerations
    from nedyn.logs.signals import derivatives

    _, rates, accelerations = derivatives(times, positions, smoothing=smoothing, qd=rates)
    return times, positions, rates, accelerations


def _peak(values: NDArray[np.float64], t: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    index = np.argmax(np.abs(values), axis=0)
    return np.abs(values).max(axis=0), t[index]


def with_joint_dynamics(robot: Robot, joint_dynamics: bool | None) -> Robot:
    """``robot`` as loaded (``None`` or True: its friction and armature) or without them (False)."""
    if joint_dynamics is None or joint_dynamics is True:
        return robot
    if joint_dynamics is not False:
        raise ValueError(f"joint_dynamics: expected None (the model's friction and armature) or False (none), "
                         f"got {joint_dynamics!r}")
    return robot.with_joint_params(viscous=0.0, coulomb=0.0, armature=0.0)


def duty_cycle(robot: Robot, t: ArrayLike, q: ArrayLike, qd: ArrayLike | None = None, qdd: ArrayLike | None = None,
               f_ext: ArrayLike | None = None, offset: ArrayLike = 0.0, f_ext_axes: str = "world",
               smoothing: float = 0.1, joint_dynamics: bool | None = None) -> DutyCycle:
    """The design numbers of every joint along a sampled motion.

    Parameters
    ----------
    robot : Robot
        With its payload (``robot.with_payload(...)``).
    t : ndarray (N,)
        Time stamps (s), increasing; evenly spaced when rates come from positions.
    q : ndarray (N, n)
        Joint positions (rad, m).
    qd, qdd : ndarray (N, n), optional
        Joint velocities (rad/s, m/s) and accelerations (rad/s^2, m/s^2); when not given they
        come from ``q`` by the zero-phase Savitzky-Golay differentiation of identification
        (:func:`nedyn.logs.signals.derivatives`, window ``smoothing`` s); ``qd`` alone gives
        ``qdd`` from it.
    f_ext : (n, 6) or (N, n, 6), optional
        External wrench on the bodies (see :func:`nedyn.inverse_dynamics`), axes ``f_ext_axes``.
    offset : float or (n,)
        Bearing centre along each joint axis from the joint origin (m).
    joint_dynamics : None or False
        None: the model's joint friction and armature, as loaded, are in ``tau`` (what the drive
        supplies); False: none (the rigid-body torques alone).

    Returns
    -------
    DutyCycle
    """
    from nedyn.dynamics.loads import joint_loads

    independent_only(robot, "duty_cycle")
    model = with_joint_dynamics(robot, joint_dynamics)
    times, positions, rates, accelerations = _motion(model, t, q, qd, qdd, smoothing)
    if f_ext is not None:
        f_ext = np.asarray(f_ext, dtype=float)
    loads = joint_loads(model, positions, rates, accelerations, f_ext=f_ext, axes="local", f_ext_axes=f_ext_axes)
    return reduced(model, times, (positions, rates, accelerations), loads, joint_offsets(offset, model.n),
                   joint_dynamics is not False, f_ext, f_ext_axes)


def reduced(robot: Robot, times: NDArray[np.float64], motion: tuple[NDArray[np.float64], ...], loads: JointLoads,
            offsets: NDArray[np.float64], joint_dynamics: bool, f_ext: NDArray[np.float64] | None,
            f_ext_axes: str) -> DutyCycle:
    """The :class:`DutyCycle` of loads (local axes) along a motion, the bearing centres at ``offsets``."""
    positions, rates, accelerations = motion
    axial, radial, tilting, torque = local_components(robot, loads.force, loads.moment, offsets)
    bearing = BearingLoads(axial=axial, radial=radial, tilting=tilting, torque=torque, offset=offsets)
    dt = catalogue.sample_durations(times)
    moving = np.abs(rates) * dt[:, None]
    stats = {}
    for name, values in (("torque", torque), ("axial", axial), ("radial", radial), ("tilting", tilting)):
        stats[f"peak_{name}"], stats[f"peak_{name}_time"] = _peak(values, times)
    for name, values in (("axial", axial), ("radial", radial), ("tilting", tilting)):
        stats[f"average_{name}"] = catalogue.weighted_power_mean(values, moving, catalogue.ROLLER_EXPONENT)
    return DutyCycle(robot=robot, t=times, q=positions, qd=rates, qdd=accelerations, tau=loads.tau, joint_loads=loads,
                     loads=bearing, rms_torque=catalogue.weighted_power_mean(torque, dt[:, None], 2.0),
                     average_torque=catalogue.average_torque(torque, rates, dt),
                     average_speed=catalogue.average_speed(rates, dt), peak_speed=np.abs(rates).max(axis=0),
                     peak_power=np.abs(torque * rates).max(axis=0), joint_dynamics=joint_dynamics, f_ext=f_ext,
                     f_ext_axes=f_ext_axes, **stats)

