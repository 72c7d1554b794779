"""Standard deviations of load data in the controller's own units, from the estimate's covariance.

The estimate's parameters pi (ten, in the carrying body's frame) come with a HAC covariance
(:mod:`.uncertainty`).  Each written field is a function f(pi): the frame change, the centre of
mass c = h / m, the inertia about it, and for KUKA and ABB the principal moments and axes.  Its
covariance is carried through by linearisation, cov_f = J cov J^T, J the Jacobian of f taken
by central differences along the covariance's own axes (steps of 1e-3 of each axis' standard
deviation, so every step is of a size the data can tell apart):

* mass (kg); centre of mass (mm for KUKA and ABB, m for UR, URDF, nedyn); inertia entries and
  principal moments (kg m^2);
* KUKA ``A B C`` (degrees; differences taken modulo 360);
* ABB ``aom``: the spread of the principal axes' orientation as three angles (degrees), the
  small turn of the axes about F's x, y and z, rather than of the quaternion's components.

Near-equal principal moments leave the principal axes undetermined: their standard deviations
then come out large, which is what they are.  Fields depending on what the data do not
determine are NaN.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nedyn.identification import consistency as cs
from nedyn.identification.frames import in_frame, matrix
from nedyn.identification.load_data import load_data, quaternion_matrix

STEP = 1e-3                 # central-difference step, in standard deviations along each covariance axis
_INERTIA_FIELDS = {"kuka": ("A", "B", "C", "JX", "JY", "JZ"), "abb": ("aom", "ix", "iy", "iz"),
                   "ur": ("inertia",), "urdf": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"), "nedyn": ("inertia",)}
_COM_FIELDS = {"kuka": ("X", "Y", "Z"), "abb": ("cog",), "ur": ("cog",), "urdf": ("xyz",), "nedyn": ("com",)}


def _fields(vendor: str, pi: np.ndarray, pose: np.ndarray) -> dict[str, Any]:
    phys = in_frame(pi, pose)[0]
    return load_data(vendor, float(phys[0]), phys[1:4], matrix(phys[4:])).fields


def _difference(key: str, up: Any, down: Any) -> np.ndarray:
    """up - down of one field, angles modulo 360 degrees, ABB's aom as the turn between the two axes (degrees)."""
    if key == "aom":
        from scipy.spatial.transform import Rotation

        turn = quaternion_matrix(up) @ quaternion_matrix(down).T
        return np.degrees(Rotation.from_matrix(turn).as_rotvec())
    diff = np.atleast_1d(np.asarray(up, dtype=float) - np.asarray(down, dtype=float))
    if key in ("A", "B", "C"):
        diff = (diff + 180.0) % 360.0 - 180.0
    return diff


def load_data_std(vendor: str, pi: np.ndarray, covariance: np.ndarray, pose: np.ndarray,
                  missing: tuple[str, ...] = ()) -> dict[str, Any]:
    """{field: standard deviation} of ``vendor``'s load data of parameters ``pi`` (module docstring).

    Lists for vector fields (``cog``, ``inertia``, ``aom``: three angles); NaN where the field
    depends on a quantity in ``missing`` (names of :data:`consistency.NAMES`).
    """
    pi = np.asarray(pi, dtype=float)
    cov = 0.5 * (np.asarray(covariance, dtype=float) + np.asarray(covariance, dtype=float).T)
    ev, vec = np.linalg.eigh(cov)
    base = _fields(vendor, pi, pose)
    keys = [k for k in base if k not in ("frame", "rpy")]
    var: dict[str, Any] = {k: 0.0 for k in keys}
    for value, axis in zip(ev, vec.T, strict=True):
        if value <= 1e-30 * max(ev.max(), 1e-300):
            continue
        step = STEP * np.sqrt(value) * axis
        up, down = _fields(vendor, pi + step, pose), _fields(vendor, pi - step, pose)
        for k in keys:       # the derivative along this axis, times its standard deviation
            var[k] = var[k] + (_difference(k, up[k], down[k]) / (2 * STEP)) ** 2
    out: dict[str, Any] = {}
    for k in keys:
        std = np.sqrt(np.atleast_1d(var[k]))
        if (k in _INERTIA_FIELDS[vendor] and any(n in missing for n in cs.NAMES[4:])) or \
                (k in ("M", "mass", "m") and "mass" in missing):
            std = np.full_like(std, np.nan)
        elif k in _COM_FIELDS[vendor] or k in ("X", "Y", "Z"):
            names = ("com_x", "com_y", "com_z") if std.size == 3 else ("com_" + k.lower(),)
            std = np.where([n in missing for n in names], np.nan, std)
        out[k] = [float(x) for x in std] if np.ndim(base[k]) else float(std[0])
    return out
