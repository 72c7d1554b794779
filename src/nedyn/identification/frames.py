"""The ten physical quantities of a payload and their change of frame within the carrying body.

``vector``/``matrix``: the quantities of :data:`consistency.NAMES` (mass, com, the six inertia
entries about the centre of mass) to and from arrays; ``frame_map``: the affine map from a body's
frame to a frame at a pose in it; ``in_frame``: a parameter vector's quantities in such a frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nedyn.identification import consistency as cs

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike, NDArray

_PAIRS = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))      # the six inertia entries of cs.NAMES


def vector(mass: float, com: ArrayLike, inertia: NDArray[np.float64]) -> NDArray[np.float64]:
    """The ten physical quantities of cs.NAMES from mass, com (3,) and inertia (3, 3)."""
    return np.concatenate([[mass], com, [inertia[r, c] for r, c in _PAIRS]])


def matrix(values6: Sequence[float] | NDArray[np.float64]) -> NDArray[np.float64]:
    """Symmetric 3x3 inertia from its six entries in cs.NAMES order."""
    out = np.empty((3, 3))
    for v, (r, c) in zip(values6, _PAIRS, strict=True):
        out[r, c] = out[c, r] = v
    return out


def frame_map(pose: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(D, offset): physical quantities in a body's frame -> in a frame at ``pose`` (4x4) in that body.

    com_f = R^T (com_b - p), inertia_f = R^T inertia_b R: the map is affine, D its (10, 10) linear part.
    """
    R, p = pose[:3, :3], pose[:3, 3]
    D = np.zeros((10, 10))
    D[0, 0] = 1.0
    D[1:4, 1:4] = R.T
    for k in range(6):
        unit = np.zeros(6)
        unit[k] = 1.0
        D[4:, 4 + k] = vector(0.0, np.zeros(3), R.T @ matrix(unit) @ R)[4:]
    offset = np.zeros(10)
    offset[1:4] = -R.T @ p
    return D, offset


def in_frame(pi10: NDArray[np.float64], pose: NDArray[np.float64], seen_body: NDArray[np.bool_] | None = None
             ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """(physical vector in the frame, mask of the quantities the data determine there) of parameters ``pi10``."""
    D, offset = frame_map(pose)
    phys = D @ cs.physical_vector(pi10) + offset
    if seen_body is None:
        return phys, np.ones(10, bool)
    depends = np.abs(D) > 1e-12
    return phys, ~np.any(depends & ~seen_body[None, :], axis=1)
