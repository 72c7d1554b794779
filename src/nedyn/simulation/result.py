"""The record of a simulation: time series, joint-limit events, and whether it ran to the end."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from nedyn.io import Tabular

if TYPE_CHECKING:
    from numpy.typing import NDArray


@dataclass(frozen=True)
class LimitEvent:
    """A joint reaching one of its position limits: time (s), joint name, ``"lower"``/``"upper"``, limit (rad, m)."""

    t: float
    joint: str
    side: str
    limit: float

    def __str__(self) -> str:
        return f"t={self.t:.4f} s: joint '{self.joint}' reached its {self.side} limit {self.limit:g}"


@dataclass(frozen=True)
class SimulationResult(Tabular):
    """Time series of a simulated arm.

    Attributes
    ----------
    t : (k,) array
        Sample times (s).
    q, qd, qdd : (k, n) arrays
        Joint positions (rad, m), velocities (rad/s, m/s) and accelerations (rad/s^2, m/s^2).
    tau : (k, n) array
        Joint torques (N m) and forces (N) applied (controller plus open-loop torque; the held
        value in fixed-step mode).
    q_ref, qd_ref, qdd_ref : (k, n) arrays or None
        The reference, when one was given (units as ``q``, ``qd``, ``qdd``).
    joint_names : list of str
    success : bool
        False when the run stopped early; then ``message`` says why and ``failure_time``
        when, and the arrays hold the samples up to that time (all finite).
    message : str
        ``"completed"``, or why the run stopped.
    failure_time : float or None
        When the run stopped early (s).
    limit_events : tuple of LimitEvent
        Joint limits reached during the run (the arm is not stopped at them).
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    tau: NDArray[np.float64]
    joint_names: list[str]
    q_ref: NDArray[np.float64] | None = None
    qd_ref: NDArray[np.float64] | None = None
    qdd_ref: NDArray[np.float64] | None = None
    success: bool = True
    message: str = "completed"
    failure_time: float | None = None
    limit_events: tuple[LimitEvent, ...] = field(default_factory=tuple)

    frame_index = "t"      # the DataFrame is indexed by time

    @property
    def error(self) -> NDArray[np.float64] | None:
        """Tracking error q_ref - q (k, n), or None without a reference."""
        return None if self.q_ref is None else self.q_ref - self.q

    def peak_error(self) -> NDArray[np.float64]:
        """Largest absolute tracking error per joint (n,) (rad, m)."""
        error = self.error
        if error is None:
            raise ValueError("this simulation had no reference to track")
        return np.max(np.abs(error), axis=0) if len(self.t) else np.zeros(len(self.joint_names))

    def columns(self) -> dict[str, NDArray[np.float64]]:
        """One row per sample: t, q1..qn, qd1.., qdd1.., tau1.., and the reference (q_ref1.., qd_ref1..,
        qdd_ref1..) if any: what ``table()``, ``to_csv()`` and ``to_dataframe()`` (indexed by ``t``) give."""
        groups = [("q", self.q), ("qd", self.qd), ("qdd", self.qdd), ("tau", self.tau)]
        if self.q_ref is not None and self.qd_ref is not None and self.qdd_ref is not None:
            groups += [("q_ref", self.q_ref), ("qd_ref", self.qd_ref), ("qdd_ref", self.qdd_ref)]
        out = {"t": self.t}
        for name, values in groups:
            out.update((f"{name}{i + 1}", values[:, i]) for i in range(len(self.joint_names)))
        return out

    def __repr__(self) -> str:
        state = "ok" if self.success else f"FAILED at t={self.failure_time:.4g} s: {self.message}"
        return (f"SimulationResult({len(self.t)} samples, t=[{self.t[0] if len(self.t) else 0:g}, "
                f"{self.t[-1] if len(self.t) else 0:g}] s, {state}, {len(self.limit_events)} limit events)")
