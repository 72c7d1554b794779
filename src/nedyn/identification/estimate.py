"""The result of a payload identification, in the frame it was asked for, and its load data."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.identification import consistency as cs
from nedyn.identification.frames import in_frame, matrix, vector
from nedyn.identification.measurement import from_logs, measured_load, payload_columns

if TYPE_CHECKING:

    from numpy.typing import ArrayLike, NDArray

    from nedyn.identification.load_data import LoadData
    from nedyn.logs.log import Log
    from nedyn.model.robot import Robot

@dataclass(frozen=True)
class PayloadEstimate:
    """An identified payload, with its uncertainty and a verdict on the fit.

    Attributes
    ----------
    mass : float  kg
    com : (3,)  centre of mass in frame ``frame`` (m)
    inertia : (3, 3)  about the centre of mass, axes of frame ``frame`` (kg m^2)
        Entries the data do not determine are NaN (see ``identifiable``).
    mass_std, com_std, inertia_std : standard deviations of the same (NaN where not identifiable),
        from a HAC covariance that holds for residuals correlated in time (:mod:`.uncertainty`)
    identifiable : tuple of str
        Those of ``mass com_x com_y com_z ixx ixy iyy ixz iyz izz`` that the data determine.
    not_identifiable : tuple of str
    condition : float
        Condition number of the payload regressor over the determined directions.
    parameters : (10,)
        A complete, physically consistent [m, m c, I_O] in the frame of body ``body`` (unseen
        directions filled by the constrained solve's small pull towards the nearest consistent
        least-squares body); :meth:`to_robot` uses it.
    covariance : (10, 10)  HAC covariance of the least-squares parameters (zero in unseen directions)
    body : int ; body_name : str  the index and name of the body carrying the payload
    frame : str ; frame_pose : (4, 4)  the frame ``com`` and ``inertia`` are in, and its pose in body ``body``
    t : (N,) ; measured, predicted, residual : (N, n)
        The load's torques (measured difference), the model's prediction and their difference.
    friction : (2 n,) or None  viscous and Coulomb corrections identified jointly
    constrained : bool  True when the constraint changed the least-squares answer in directions the data see
    fit_ok : bool
        False when the residual that follows the motion is large against the load's torque
        (:mod:`.guards`): the estimate is then not trustworthy, ``warnings`` say why.
    warnings : tuple of str  the verdict's reasons and likely causes (empty when ``fit_ok``)
    diagnostics : dict
        ``systematic`` (overall) and ``systematic_per_joint`` residual fractions, ``threshold``,
        ``window`` (s), the HAC ``bandwidth`` (samples), ``std_inflation`` (HAC / white-noise std,
        at most) and ``white_noise_std`` (what least squares alone would have reported)
    notes : tuple of str  what was estimated and how (derivatives, reference, warnings)
    validation : dict or None  set by :meth:`validate`
    """

    mass: float
    com: NDArray[np.float64]
    inertia: NDArray[np.float64]
    mass_std: float
    com_std: NDArray[np.float64]
    inertia_std: NDArray[np.float64]
    identifiable: tuple[str, ...]
    not_identifiable: tuple[str, ...]
    condition: float
    parameters: NDArray[np.float64]
    covariance: NDArray[np.float64]
    body: int
    body_name: str
    t: NDArray[np.float64]
    measured: NDArray[np.float64]
    predicted: NDArray[np.float64]
    residual: NDArray[np.float64]
    friction: NDArray[np.float64] | None = None
    constrained: bool = False
    frame: str | None = None
    frame_pose: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))
    fit_ok: bool = True
    warnings: tuple[str, ...] = ()
    diagnostics: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    validation: dict[str, Any] | None = field(default=None)
    _setup: dict[str, Any] | None = field(default=None, repr=False)

    @property
    def values(self) -> dict[str, float]:
        """The ten physical quantities in ``frame`` by name (kg, m, kg m^2; NaN where not identifiable)."""
        return dict(zip(cs.NAMES, vector(self.mass, self.com, self.inertia), strict=True))

    @property
    def std(self) -> dict[str, float]:
        """The standard deviation of each of :attr:`values`, by name (same units)."""
        return dict(zip(cs.NAMES, vector(self.mass_std, self.com_std, self.inertia_std), strict=True))

    def to_robot(self, robot: Robot) -> Robot:
        """``robot`` carrying this payload on body ``body`` (the complete consistent ``parameters``)."""
        m, c, inertia_c = cs.physical(self.parameters)     # by the body's name: a locked model numbers them anew
        return robot.with_payload(m, c, 0.5 * (inertia_c + inertia_c.T), frame=self.body_name)

    def predict(self, robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint torques (N, n) this payload causes along a motion (friction corrections included)."""
        Y = payload_columns(robot, q, qd, qdd, self.body, self.friction is not None)
        theta = self.parameters if self.friction is None else np.concatenate([self.parameters, self.friction])
        return Y @ theta

    def validate(self, robot: Robot, t: ArrayLike | Log, q: ArrayLike | None = None, tau: ArrayLike | None = None,
                 qd: ArrayLike | None = None, qdd: ArrayLike | None = None,
                 tau_unloaded: ArrayLike | Log | None = None, configured: LoadData | None = None) -> PayloadEstimate:
        """Compare with a second trajectory's measurement; returns a copy with ``validation`` set.

        ``t`` may be a :class:`nedyn.Log` (and ``tau_unloaded`` another, aligned with it).
        ``validation``: ``t``, ``measured``, ``predicted`` (N, n) and ``rms`` (per joint, N m),
        ``relative`` (rms / the measured load torque's rms, per joint), ``overall`` (relative, all
        joints); ``before`` (per joint: the rms load torque a model without the payload leaves
        unexplained); with ``configured`` (the load data on the controller now, in its frame or
        else in the estimate's), ``configured_rms`` and ``configured_overall`` the same for it.
        """
        setup = self._setup or {}
        lock = setup.get("lock") or {}
        if lock and set(lock) <= set(robot.joint_names):      # the full model: lock it as the fit did
            robot = robot.locked(lock)
        t, q, tau, qd, qdd, tau_unloaded, _ = from_logs(robot, t, q, tau, qd, qdd, tau_unloaded)
        t, q, qd, qdd, meas = measured_load(robot, t, q, tau, qd, qdd, tau_unloaded, setup.get("smoothing", 0.1))
        pred = self.predict(robot, q, qd, qdd)
        scale = np.sqrt(np.mean(meas ** 2, axis=0))
        val: dict[str, Any] = dict(t=t, measured=meas, predicted=pred, before=scale, **_rms(meas, pred))
        if configured is not None:
            other = _rms(meas, self._configured_torque(robot, q, qd, qdd, configured))
            val.update(configured_rms=other["rms"], configured_overall=other["overall"])
        return replace(self, validation=val)

    def _configured_torque(self, robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                           configured: LoadData) -> NDArray[np.float64]:
        """The load torque (N, n) the configured load data predict along a motion."""
        from nedyn.identification.load_data import load_data_inertia
        from nedyn.identification.regressor import body_parameters

        mass, com, inertia = load_data_inertia(configured)
        frame = configured.frame if configured.frame not in (None, "") else self.frame
        index, pose = robot.attachment(frame)
        if index != self.body:
            raise ValueError(f"configured: its frame '{frame}' is on body '{robot.bodies[index].name}', not on "
                             f"'{self.body_name}' that carries the payload")
        rot, pos = np.asarray(pose, dtype=float)[:3, :3], np.asarray(pose, dtype=float)[:3, 3]
        pi = body_parameters(mass, rot @ com + pos, rot @ inertia @ rot.T)
        return payload_columns(robot, q, qd, qdd, self.body, False) @ pi

    def in_frame(self, frame: int | str | None
                 ) -> tuple[int | str | None, float, NDArray[np.float64], NDArray[np.float64], tuple[str, ...]]:
        """(the frame, mass, com, inertia, names the data do not determine) in another frame of the same body."""
        name, pose = self._pose(frame)
        seen = np.array([n in self.identifiable for n in cs.NAMES])
        seen_body = (self._setup or {}).get("seen_body", seen)
        phys, mask = in_frame(self.parameters, pose, seen_body)
        missing = tuple(n for n, ok in zip(cs.NAMES, mask, strict=True) if not ok)
        return name, float(phys[0]), phys[1:4], matrix(phys[4:]), missing

    def _pose(self, frame: int | str | None) -> tuple[int | str | None, NDArray[np.float64]]:
        """(name, 4x4 pose in the carrying body) of ``frame``, a frame of that body (default the estimate's)."""
        robot = (self._setup or {}).get("robot")
        if frame is None or frame == self.frame:
            return self.frame, self.frame_pose
        if robot is None:
            raise ValueError("frame: this estimate does not know its robot's frames; identify it again")
        index, pose = robot.attachment(frame)
        if index != self.body:
            raise ValueError(f"frame: '{frame}' is fixed to body '{robot.bodies[index].name}', not to "
                             f"'{self.body_name}' that carries the payload")
        return frame, np.asarray(pose, dtype=float)

    def to_load_data(self, vendor: str, frame: int | str | None = None, fill: bool = False) -> LoadData:
        """This payload as a robot controller's load data (see :mod:`nedyn.identification.load_data`).

        Parameters
        ----------
        vendor : {"kuka", "abb", "ur", "urdf", "nedyn"}
        frame : str, optional
            Any frame of the body carrying the payload (the URDF's ``tool0``, a flange); default
            the frame of the estimate.  Centre of mass and inertia are carried into it.
        fill : bool
            Quantities the data do not determine are an error naming them; ``fill=True`` uses
            the constrained solve's completion instead (a guess, said so in the text).

        Returns
        -------
        LoadData
            With ``std``: each field's standard deviation in the vendor's units, from the estimate's
            covariance (:mod:`nedyn.identification.load_std`).
        """
        from nedyn.identification.load_data import load_data
        from nedyn.identification.load_std import load_data_std

        name, mass, com, inertia, missing = self.in_frame(frame)
        if missing and not fill:
            raise ValueError(f"load data: the motion does not determine {', '.join(missing)} (in frame '{name}'); "
                             "record a richer motion, or pass fill=True to use the constrained completion")
        note = ("not determined by the data, completed by the constrained solve: " + ", ".join(missing)
                if missing else "")
        std = load_data_std(vendor, self.parameters, self.covariance, self._pose(frame)[1], missing)
        return replace(load_data(vendor, mass, com, inertia, frame=name, note=note), std=std)

    def report(self) -> str:
        """Markdown text: the estimate, its uncertainty, identifiability, residuals, verdict and validation."""
        from nedyn.identification.report import markdown

        return markdown(self)


def _rms(measured: NDArray[np.float64], predicted: NDArray[np.float64]) -> dict[str, Any]:
    """Per joint rms of measured - predicted (N m), relative to the measured load torque, and overall."""
    err = measured - predicted
    rms = np.sqrt(np.mean(err ** 2, axis=0))
    scale = np.sqrt(np.mean(measured ** 2, axis=0))
    return dict(rms=rms, relative=rms / np.where(scale > 0, scale, np.nan),
                overall=float(np.linalg.norm(err)) / max(float(np.linalg.norm(measured)), 1e-300))
