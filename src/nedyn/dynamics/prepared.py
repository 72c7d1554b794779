"""Prepared calls for control loops: a robot checked once, its compiled entries called directly.

:func:`prepare` returns a :class:`Prepared` whose methods run the same single-sample kernels as the
public functions (:func:`nedyn.inverse_dynamics`, ...), the generated ones for a specialised robot
(:func:`nedyn.specialize`), with nothing in between but numba's type check of the arguments and the
kernel's status code.  The results are those of the public functions bit for bit.

Any call the kernel does not complete -- arguments numba's typing refuses (a list, float32, a
batch, a strided vector), a wrong length, a NaN, a singular mass matrix -- is handed to the public
function, which raises its named error (same type, same message) or, for an input it converts,
returns its result (copied into ``out`` when given).  Only ``out`` is checked there first: it must
be a writable C-contiguous float64 array of the result's shape, else ValueError.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import Kernel, check_robot
from nedyn.dynamics.forward import FORWARD, forward_dynamics
from nedyn.dynamics.inverse import TORQUES, inverse_dynamics
from nedyn.dynamics.loads import LOADS, joint_loads
from nedyn.dynamics.terms import MASS_MATRIX, gravity_torques, mass_matrix
from nedyn.kernels.common import OK
from nedyn.model.robot import Robot

_F64 = np.dtype(np.float64)


def prepare(robot: Robot) -> Prepared:
    """``robot`` checked once, with its single-sample kernels compiled (or loaded), for calls in a loop.

    Parameters
    ----------
    robot : nedyn.Robot
        A generic or a specialised (:func:`nedyn.specialize`) robot.  With mimic joints every call
        takes the public function's path.

    Returns
    -------
    Prepared

    Examples
    --------
    >>> arm = nedyn.prepare(nedyn.lecture_arm())
    >>> tau = np.empty(2)
    >>> arm.inverse_dynamics(np.zeros(2), np.zeros(2), np.zeros(2), out=tau) is tau
    True
    """
    return Prepared(robot)


class Prepared:
    """A robot's dynamics for float64 ``(n,)`` vectors, as :func:`prepare` returns it.

    Every method takes the states as float64 vectors of length n and ``out``, the array(s) to fill
    (new ones when None), and returns them.  See the module docstring for what is checked.
    ``robot`` is the robot it was prepared for, ``n`` its number of joints (the length of every
    vector); written in prose, since an attribute entry named ``n`` would be a second target of the
    docs' many ``n`` cross-references beside :attr:`nedyn.Robot.n`.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = check_robot(robot)
        self.n = robot.n
        self._model = robot.compiled.lean       # None with mimic joints: every call fails over
        self._zero = np.zeros(self.n)           # gravity_torques' qd and qdd; the kernels never write states
        self._tau = _entry(TORQUES, robot)
        self._loads = _entry(LOADS, robot)
        self._mass = _entry(MASS_MATRIX, robot)
        self._forward = _entry(FORWARD, robot)

    def inverse_dynamics(self, q: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64],
                         out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Joint torques, as :func:`nedyn.inverse_dynamics` (``out``: shape (n,))."""
        tau = np.empty(self.n) if out is None else out
        try:
            if self._tau(self._model, q, qd, qdd, tau) == OK:
                return tau
        except TypeError:       # numba's typing refused an argument
            pass
        return self._public(inverse_dynamics, (q, qd, qdd), out, (self.n,))

    def gravity_torques(self, q: NDArray[np.float64], out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Torques that hold the arm still, as :func:`nedyn.gravity_torques` (``out``: shape (n,))."""
        tau = np.empty(self.n) if out is None else out
        try:
            if self._tau(self._model, q, self._zero, self._zero, tau) == OK:
                return tau
        except TypeError:
            pass
        return self._public(gravity_torques, (q,), out, (self.n,))

    def mass_matrix(self, q: NDArray[np.float64], out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """M(q), as :func:`nedyn.mass_matrix` (``out``: shape (n, n))."""
        mass = np.empty((self.n, self.n)) if out is None else out
        try:
            if self._mass(self._model, q, mass) == OK:
                return mass
        except TypeError:
            pass
        return self._public(mass_matrix, (q,), out, (self.n, self.n))

    def forward_dynamics(self, q: NDArray[np.float64], qd: NDArray[np.float64], tau: NDArray[np.float64],
                         out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Joint accelerations, as :func:`nedyn.forward_dynamics` (``out``: shape (n,))."""
        qdd = np.empty(self.n) if out is None else out
        try:
            if self._forward(self._model, q, qd, tau, qdd) == OK:
                return qdd
        except TypeError:
            pass
        return self._public(forward_dynamics, (q, qd, tau), out, (self.n,))

    def joint_loads(self, q: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64],
                    out: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(tau, wrench)`` in world axes: the fields of :func:`nedyn.joint_loads`' record (the arrays
        alone, for a loop; the record's ``force``/``moment`` are ``wrench[:, :3]``/``wrench[:, 3:]``).

        ``out``: the pair to fill, shapes (n,) and (n, 6)."""
        if out is None:
            tau, wrench = np.empty(self.n), np.empty((self.n, 6))
        else:
            tau, wrench = out
        try:
            if self._loads(self._model, q, qd, qdd, tau, wrench, True) == OK:
                return tau, wrench
        except TypeError:
            pass
        if out is not None:
            _check_out(tau, (self.n,), "out[0]")
            _check_out(wrench, (len(self.robot.bodies), 6), "out[1]")
        loads = joint_loads(self.robot, q, qd, qdd)
        if out is None:
            return loads.tau, loads.wrench
        tau[...], wrench[...] = loads.tau, loads.wrench
        return tau, wrench

    def _public(self, function: Callable[..., NDArray[np.float64]], states: tuple[ArrayLike, ...],
                out: NDArray[np.float64] | None, shape: tuple[int, ...]) -> NDArray[np.float64]:
        """What the kernel did not complete, by the public ``function`` (its named errors), into ``out``."""
        if out is not None:
            _check_out(out, shape)
        result = function(self.robot, *states)
        if out is None:
            return result
        out[...] = result
        return out

    def __repr__(self) -> str:
        return f"nedyn.prepare({self.robot!r})"


def _entry(kernel: Kernel, robot: Robot) -> Any:
    """The compiled single-sample entry that runs ``kernel`` for ``robot`` (the generated one of a
    specialised robot), compiled or loaded now rather than in the first call of a loop."""
    lean = kernel.for_robot(robot).single
    assert lean is not None, "every prepared kernel has a single-sample entry"
    return lean.compiled()


def _check_out(out: Any, shape: tuple[int, ...], name: str = "out") -> None:
    """ValueError unless ``out`` is a writable C-contiguous float64 array of ``shape``."""
    if not (isinstance(out, np.ndarray) and out.dtype == _F64 and out.shape == shape and out.flags.c_contiguous
            and out.flags.writeable):
        got = (f"{out.dtype} array of shape {out.shape}" + ("" if out.flags.writeable else ", read-only")
               + ("" if out.flags.c_contiguous else ", not C-contiguous")) if isinstance(out, np.ndarray) \
            else type(out).__name__
        raise ValueError(f"{name}: expected a writable C-contiguous float64 array of shape {shape}, got {got}")
