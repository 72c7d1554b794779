"""Joint trajectories: callables ``q, qd, qdd = traj(t)`` that hold their end points outside their time span."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.interpolate import CubicSpline

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    #: ``(q, qd, qdd)``, each ``t.shape + (n,)``
    Motion = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def joint_vector(x: ArrayLike, name: str, n: int | None = None) -> NDArray[np.float64]:
    """``x`` as a finite ``(n,)`` float array (any length when ``n`` is None); ValueError naming ``name``."""
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 1 or (n is not None and arr.shape[0] != n):
        want = f"({n},)" if n is not None else "(n,)"
        raise ValueError(f"{name}: expected shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


class Trajectory:
    """Base class: a joint-space motion over ``[start, start + duration]``.

    ``traj(t)`` accepts a scalar or an array of times (s) and returns ``(q, qd, qdd)``,
    each of shape ``t.shape + (n,)``; before the start it holds the first point and after
    the end the last one, at rest.
    """

    def __init__(self, n: int, duration: float, start: float = 0.0) -> None:
        self.n = int(n)
        self.duration = float(duration)
        self.start = float(start)

    @property
    def end(self) -> float:
        return self.start + self.duration

    def __call__(self, t: ArrayLike) -> Motion:
        """``(q, qd, qdd)`` at times ``t`` (s): rad or m, per second, per second squared; at rest outside the span."""
        times = np.asarray(t, dtype=float)
        inside = np.clip(times, self.start, self.end)
        q, qd, qdd = self._evaluate(inside)
        moving = ((times >= self.start) & (times <= self.end))[..., None]
        return q, np.where(moving, qd, 0.0), np.where(moving, qdd, 0.0)

    def _evaluate(self, t: NDArray[np.float64]) -> Motion:  # pragma: no cover - abstract
        raise NotImplementedError


class Quintic(Trajectory):
    """Rest-to-rest quintic q(t) = q_start + (q_goal - q_start) s(t/T), s = 10 x^3 - 15 x^4 + 6 x^5.

    Zero velocity and acceleration at both ends (the minimum-jerk profile).
    """

    def __init__(self, q_start: ArrayLike, q_goal: ArrayLike, duration: float, start: float = 0.0) -> None:
        first = joint_vector(q_start, "q_start")
        last = joint_vector(q_goal, "q_goal", first.shape[0])
        duration = float(duration)
        if not np.isfinite(duration) or duration <= 0:
            raise ValueError(f"duration: expected a positive number of seconds, got {duration}")
        super().__init__(first.shape[0], duration, start)
        self.q_start, self.q_goal = first, last

    def _evaluate(self, t: NDArray[np.float64]) -> Motion:
        x = ((t - self.start) / self.duration)[..., None]
        delta = self.q_goal - self.q_start
        s = x ** 3 * (10.0 - 15.0 * x + 6.0 * x ** 2)
        ds = 30.0 * x ** 2 * (1.0 - x) ** 2 / self.duration
        dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / self.duration ** 2
        return self.q_start + delta * s, delta * ds, delta * dds


class Spline(Trajectory):
    """Cubic spline through way points (SciPy's CubicSpline), at rest at both ends by default.

    Parameters
    ----------
    times : (k,) array
        Strictly increasing times (s), k >= 2.
    waypoints : (k, n) array
        Joint positions at those times (rad, m).
    bc_type : str
        SciPy's boundary condition: ``"clamped"`` (zero end velocities, the default),
        ``"natural"`` or ``"not-a-knot"``.
    """

    def __init__(self, times: ArrayLike, waypoints: ArrayLike, bc_type: str = "clamped") -> None:
        times = np.asarray(times, dtype=float)
        points = np.asarray(waypoints, dtype=float)
        if times.ndim != 1 or times.shape[0] < 2:
            raise ValueError(f"times: expected at least 2 times, got shape {times.shape}")
        if points.ndim != 2 or points.shape[0] != times.shape[0]:
            raise ValueError(f"waypoints: expected shape ({times.shape[0]}, n), got {points.shape}")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(points))):
            raise ValueError("times and waypoints must be finite")
        if np.any(np.diff(times) <= 0):
            raise ValueError("times: must be strictly increasing")
        super().__init__(points.shape[1], times[-1] - times[0], times[0])
        self._spline = CubicSpline(times, points, axis=0, bc_type=bc_type)

    def _evaluate(self, t: NDArray[np.float64]) -> Motion:
        return self._spline(t), self._spline(t, 1), self._spline(t, 2)


class Cycle(Trajectory):
    """Rest-to-rest quintic moves through way points, with a dwell (a stop) after each arrival.

    Parameters
    ----------
    waypoints : (k + 1, n) array
        The start, then each point a move goes to (rad, m).
    moves : (k,) array
        Each move's duration (s), positive.
    dwells : float or (k,) array
        The stop after each arrival (s), zero or more; ``first_dwell`` (s) is a stop at the start.
    """

    def __init__(self, waypoints: ArrayLike, moves: ArrayLike, dwells: ArrayLike = 0.0, first_dwell: float = 0.0
                 ) -> None:
        points = np.asarray(waypoints, dtype=float)
        if points.ndim != 2 or points.shape[0] < 2 or not np.all(np.isfinite(points)):
            raise ValueError(f"waypoints: expected finite (k + 1, n) positions, k >= 1, got shape {points.shape}")
        moves = np.asarray(moves, dtype=float)
        if moves.shape != (points.shape[0] - 1,) or not (np.all(np.isfinite(moves)) and np.all(moves > 0)):
            raise ValueError(f"moves: expected {points.shape[0] - 1} positive durations (s), got {moves!r}")
        stops = np.broadcast_to(np.asarray(dwells, dtype=float), moves.shape)
        if not (np.all(np.isfinite(stops)) and np.all(stops >= 0) and np.isfinite(first_dwell) and first_dwell >= 0):
            raise ValueError("dwells: expected durations of zero or more seconds")
        starts = first_dwell + np.concatenate([[0.0], np.cumsum(moves + stops)[:-1]])
        super().__init__(points.shape[1], float(first_dwell + np.sum(moves + stops)))
        self.waypoints, self.moves, self.dwells, self.move_starts = points, moves, stops.copy(), starts

    def _evaluate(self, t: NDArray[np.float64]) -> Motion:
        k = np.clip(np.searchsorted(self.move_starts, t, side="right") - 1, 0, self.moves.size - 1)
        x = np.clip((t - self.move_starts[k]) / self.moves[k], 0.0, 1.0)[..., None]   # 1 during the dwell
        moving = ((t >= self.move_starts[k]) & (t <= self.move_starts[k] + self.moves[k]))[..., None]
        delta = self.waypoints[k + 1] - self.waypoints[k]
        duration = self.moves[k][..., None]
        s = x ** 3 * (10.0 - 15.0 * x + 6.0 * x ** 2)
        ds = np.where(moving, 30.0 * x ** 2 * (1.0 - x) ** 2 / duration, 0.0)
        dds = np.where(moving, 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / duration ** 2, 0.0)
        return self.waypoints[k] + delta * s, delta * ds, delta * dds


def cycle(waypoints: ArrayLike, moves: ArrayLike, dwells: ArrayLike = 0.0, first_dwell: float = 0.0) -> Cycle:
    """A work cycle (a :class:`Cycle`): rest-to-rest quintic moves through ``waypoints`` ((k + 1, n); rad, m)
    taking ``moves`` (k,; s), with ``dwells`` (s; one, or one per move) after each arrival and ``first_dwell``
    (s) at the start."""
    return Cycle(waypoints, moves, dwells, first_dwell)


def quintic(q_start: ArrayLike, q_goal: ArrayLike, duration: float) -> Quintic:
    """A rest-to-rest quintic from ``q_start`` to ``q_goal`` (rad, m) in ``duration`` seconds (a :class:`Quintic`)."""
    return Quintic(q_start, q_goal, duration)


def spline(times: ArrayLike, waypoints: ArrayLike, bc_type: str = "clamped") -> Spline:
    """A cubic spline through ``waypoints`` (k, n; rad, m) at ``times`` (k,; s) (a :class:`Spline`)."""
    return Spline(times, waypoints, bc_type)


def constant(q: ArrayLike) -> Quintic:
    """A set point: the trajectory that stays at ``q`` (rad, m), at rest."""
    point = joint_vector(q, "q")
    return Quintic(point, point, 1.0)
