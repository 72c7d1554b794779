"""The compiled model: one flat read-only array per numeric robot, the only thing the kernels read."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from nedyn.model.body import Body

# Columns of the model array the kernels read (CompiledModel.array): one row per body, then a
# row whose first three entries are gravity.  The kernels' accessors (nedyn.kernels.common) and
# CompiledModel's named views below are the only code that uses these numbers.
COLUMNS: dict[str, slice | int] = {
    "rotation": slice(0, 9), "translation": slice(9, 12), "axis": slice(12, 15), "mass": 15, "com": slice(16, 19),
    "inertia": slice(19, 28), "viscous": 28, "coulomb": 29, "armature": 30, "parent": 31, "joint_kind": 32}
N_COLS = 33
# joint_kind: how the kernels turn a joint (an axis along +x, +y or +z skips the general rotation)
REVOLUTE, REVOLUTE_X, REVOLUTE_Y, REVOLUTE_Z, PRISMATIC = 0, 1, 2, 3, 4



class Reduction:
    """The joint values of a kinematic tree from the coordinates of a constrained robot (mimic joints).

    ``q_tree = matrix @ q + offset``; rates and accelerations map by ``matrix`` alone (the
    constraint is linear with constant coefficients), and joint-space results come back by its
    transpose: ``tau = matrix.T @ tau_tree``, ``M = matrix.T @ M_tree @ matrix``.

    Attributes
    ----------
    matrix : ndarray (n_tree, n)
        G, the constraint's Jacobian: 1 where a tree joint is coordinate k, the multiplier where
        it follows coordinate k (rad/rad, m/m; m/rad or rad/m between kinds), 0 elsewhere.
    offset : ndarray (n_tree,)
        The followers' offsets (rad or m), 0 for the independent joints.
    """

    def __init__(self, matrix: NDArray[np.float64], offset: NDArray[np.float64]) -> None:
        matrix.setflags(write=False)
        offset.setflags(write=False)
        self.matrix = matrix
        self.offset = offset


class CompiledModel:
    """The flat array of a numeric robot that the numba kernels read, with named views.

    ``array`` (n + 1, N_COLS), read-only: row ``i`` holds body ``i``'s joint (fixed rotation and
    translation in the parent's frame at q = 0, axis, parent index, kind) and inertial data
    (mass, centre of mass, inertia about it in body axes, friction, armature), in the columns
    of ``COLUMNS``; row ``n`` starts with gravity.  One array, because numba's dispatch costs
    per argument.  The attributes below are read-only views of it, by name.  ``n`` counts the
    bodies (the tree's joints).

    ``reduction`` is None for a robot whose coordinates are the tree's joints; for a robot with
    mimic joints it maps its coordinates to the tree's (:class:`Reduction`), and ``array`` stays
    the tree's.  ``lean`` is what the single-call fast path hands the kernels: ``array``, or None for
    a constrained robot, whose coordinates the kernels do not take as they are (the fast path then
    fails over to the call that maps them, at no cost to the others).
    """

    def __init__(self, array: NDArray[np.float64], reduction: Reduction | None = None) -> None:
        self.array = array
        self.reduction = reduction
        self.lean = array if reduction is None else None

    def __setstate__(self, state: dict[str, Any]) -> None:
        # Unpickled (a robot sent to a forked pool or a Dask worker after its first use), the array comes back
        # writable.  Read-only again, as built: a writable array is another type to numba, so every kernel would
        # compile (or load from the disk cache) a second version in that process -- seconds of work, and code
        # that need not agree with the first in the last bit (see tests/kernels/test_runner.py); the lean
        # fast path takes the read-only array only (a specialised robot's too).
        state["array"].setflags(write=False)
        self.__dict__.update(state)

    @property
    def n(self) -> int:
        return self.array.shape[0] - 1

    @property
    def gravity(self) -> NDArray[np.float64]:
        """(3,) m/s^2, world axes."""
        return self.array[-1, :3]

    @property
    def parents(self) -> NDArray[np.int64]:
        return self.array[:-1, COLUMNS["parent"]].astype(np.int64)

    def column(self, name: str) -> NDArray[np.float64]:
        """Body rows of one named column: (n,) for a scalar, (n, 3) or (n, 3, 3) for vectors and matrices."""
        values = self.array[:-1, COLUMNS[name]]
        return values.reshape(-1, 3, 3) if values.ndim == 2 and values.shape[1] == 9 else values

    # rotation, translation, axis, mass, com, inertia, viscous, coulomb, armature
    def __getattr__(self, name: str) -> NDArray[np.float64]:
        if name in COLUMNS and name not in ("parent", "joint_kind"):
            return self.column(name)
        raise AttributeError(f"CompiledModel has no attribute {name!r}")


def joint_kind(body: Body) -> int:
    """The kernels' joint code of a body (see REVOLUTE .. PRISMATIC)."""
    if body.joint_type == "prismatic":
        return PRISMATIC
    for kind, axis in ((REVOLUTE_X, (1.0, 0.0, 0.0)), (REVOLUTE_Y, (0.0, 1.0, 0.0)), (REVOLUTE_Z, (0.0, 0.0, 1.0))):
        if tuple(float(a) for a in body.axis) == axis:
            return kind
    return REVOLUTE
