"""Load data in the form a robot controller takes, and back: KUKA, ABB, UR, URDF and nedyn's payload spec.

A payload is mass m, centre of mass c and inertia I about c, in some frame F of the body
carrying it (the flange, ``tool0``).  Controllers want it in their own terms
(docs/load-data.md gives the conventions and their sources):

* ``"kuka"`` -- KRL ``LOAD_DATA``: ``M`` (kg); ``X Y Z`` (mm), c in F; ``A B C`` (degrees) the
  orientation of the principal axes of inertia in F, Z-Y'-X'' (R = Rz(A) Ry(B) Rx(C));
  ``JX JY JZ`` (kg m^2) the moments about those axes.
* ``"abb"`` -- RAPID ``loaddata``: ``mass`` (kg), ``cog`` (mm), ``aom`` the principal axes as a
  quaternion [q1 q2 q3 q4] (q1 the scalar part, q1 >= 0), ``ix iy iz`` (kg m^2) about them.
* ``"ur"`` -- URScript ``set_target_payload(mass, cog, inertia)``: mass (kg), cog (m), and the
  inertia matrix about the centre of gravity in F's axes as [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]
  (kg m^2; the matrix's entries, products of inertia with their minus sign as in URDF); the
  older ``set_payload(mass, cog)`` is given too.
* ``"urdf"`` -- an ``<inertial>`` element (origin xyz at c, rpy 0, the full inertia in F's axes).
* ``"nedyn"`` -- the ``--payload`` spec ``m=..,com=..,inertia=Ixx,Iyy,Izz,Ixy,Ixz,Iyz,frame=F``, which
  ``nedyn control --model-payload @FILE`` reads.

:meth:`LoadData.text` writes each in the controller's syntax, numbers in plain decimals at fixed
resolutions, and :func:`parse_load_data` reads any of them back (an ABB ``tooldata``'s ``tload``
and UR's older ``set_payload`` too): see :mod:`nedyn.identification.vendor_text`.

Principal axes (:func:`principal_axes`) are labelled and signed so that the rotation from F to
them is the smallest possible (largest trace of R, a proper rotation): a payload whose inertia
is diagonal in F gets A = B = C = 0 and aom = [1, 0, 0, 0] whatever its moments, and repeated
moments (a cylinder, a sphere) take the basis of their eigenspace closest to F's axes.  Two
labellings that are equally close (a box turned by exactly 45 degrees) go to the one listing
the moments in ascending order first.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.errors import ModelError
from nedyn.identification import vendor_text
from nedyn.literals import comment_text

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

VENDORS = ("kuka", "abb", "ur", "urdf", "nedyn")
REPEATED = 1e-12        # moments within this fraction of the largest count as one repeated moment


@dataclass(frozen=True)
class LoadData:
    """A payload as one vendor's load data.

    Attributes
    ----------
    vendor : {"kuka", "abb", "ur", "urdf", "nedyn"}
    fields : dict
        The vendor's own names and units (see the module docstring).
    frame : str, int or None
        The frame the centre of mass and the inertia's axes are given in (an int: a body index).
    note : str
        Said in the text's comment (e.g. quantities completed rather than measured).
    std : dict or None
        The standard deviation of each field, in the field's own units (kg; mm or m; degrees for
        ``A B C`` and for ``aom``, given as the spread of the principal axes' turn about F's x, y,
        z; kg m^2), from an estimate's covariance (:meth:`PayloadEstimate.to_load_data`); None
        for load data not estimated.
    """

    vendor: str
    fields: dict[str, Any] = field(default_factory=dict)
    frame: int | str | None = None
    note: str = ""
    std: dict[str, Any] | None = None

    def text(self) -> str:
        """The load data in the controller's own syntax (with a comment line saying what it is), numbers in
        plain decimals at the resolutions of :mod:`nedyn.identification.vendor_text`."""
        return vendor_text.WRITERS[self.vendor](self.fields, _comment(self))


# --- rotations -----------------------------------------------------------------------------------
def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def zyx_angles(R):
    """(A, B, C) in radians with R = Rz(A) Ry(B) Rx(C); B in [-pi/2, pi/2], C = 0 at B = +-pi/2."""
    B = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) > 1e-12:
        return np.arctan2(R[1, 0], R[0, 0]), B, np.arctan2(R[2, 1], R[2, 2])
    return np.arctan2(-R[0, 1], R[1, 1]), B, 0.0


def quaternion(R):
    """[w, x, y, z] of a rotation matrix, w >= 0."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat()
    q = np.array([w, x, y, z])
    return -q if w < 0 else q


def quaternion_matrix(q):
    from scipy.spatial.transform import Rotation

    q = np.asarray(q, dtype=float)
    norm = np.linalg.norm(q)
    if not abs(norm - 1.0) < 1e-5:          # six written decimals per component keep the norm within 2e-6
        raise ValueError(f"aom: a unit quaternion is needed, got {q.tolist()} (norm {norm:.6g})")
    return Rotation.from_quat([q[1], q[2], q[3], q[0]] / norm).as_matrix()


def rpy_matrix(rpy):
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return _rz(y) @ _ry(p) @ _rx(r)


# --- principal axes ------------------------------------------------------------------------------
def _basis(vectors, axes):
    """Orthonormal vectors in the span of ``vectors`` (3, d) closest to the frame axes ``axes`` (Procrustes)."""
    M = vectors.T @ np.eye(3)[:, axes]
    if vectors.shape[1] == 1:
        s = M[0, 0]
        return vectors * (1.0 if s > 0 or (s == 0 and vectors[np.argmax(np.abs(vectors[:, 0])), 0] > 0) else -1.0)
    u, _, vt = np.linalg.svd(M)
    return vectors @ (u @ vt)


def principal_axes(inertia: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Principal moments (3,) and axes R (3, 3 columns) with inertia = R diag(moments) R^T, R closest to 1.

    The rule (see the module docstring): among all labellings of the eigenvectors as x, y, z,
    with their signs, the proper rotation of largest trace; repeated moments take their
    eigenspace's basis closest to the frame's axes; ties go to ascending moments first.
    """
    matrix = np.asarray(inertia, dtype=float)
    matrix = 0.5 * (matrix + matrix.T)
    w, V = np.linalg.eigh(matrix)
    tol = REPEATED * max(np.abs(w).max(), 1e-300)
    group = [0]
    for k in (1, 2):
        group.append(group[-1] if w[k] - w[k - 1] <= tol else group[-1] + 1)
    best, best_trace = np.eye(3), -np.inf          # the first labelling replaces it
    for perm in itertools.permutations(range(3)):
        R = np.empty((3, 3))
        for g in set(group):
            axes = [i for i in range(3) if group[perm[i]] == g]
            R[:, axes] = _basis(V[:, [k for k in range(3) if group[k] == g]], axes)
        if np.linalg.det(R) < 0:        # flip the axis that loses the least alignment
            k = int(np.argmin(np.diag(R)))
            R[:, k] = -R[:, k]
        trace = float(np.trace(R))
        if trace > best_trace + 1e-12:
            best, best_trace = R, trace
    moments = np.einsum("ji,jk,ki->i", best, matrix, best)     # diag(R^T I R)
    return moments, best


# --- to and from the vendors' fields ---------------------------------------------------------------
def _checked(mass: float, com: ArrayLike, inertia: ArrayLike
             ) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    m = float(mass)
    c = np.asarray(com, dtype=float).reshape(-1)
    matrix = np.asarray(inertia, dtype=float)
    if not (np.isfinite(m) and m > 0):
        raise ValueError(f"mass: load data need a positive mass in kg, got {m!r}")
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ValueError(f"com: expected 3 finite numbers (m), got {c.tolist()}")
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise ValueError(f"inertia: expected a finite 3x3 matrix (kg m^2), got shape {matrix.shape}")
    if not np.allclose(matrix, matrix.T, rtol=0, atol=1e-12 * max(np.abs(matrix).max(), 1e-300)):
        raise ValueError("inertia: not symmetric")
    return m, c, 0.5 * (matrix + matrix.T)


def _six(inertia):
    return [float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2]),
            float(inertia[0, 1]), float(inertia[0, 2]), float(inertia[1, 2])]


def _from_six(v):
    ixx, iyy, izz, ixy, ixz, iyz = (float(x) for x in v)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def load_data(vendor: str, mass: float, com: ArrayLike, inertia: ArrayLike, frame: int | str | None = None,
              note: str = "") -> LoadData:
    """A payload (kg, m, kg m^2 about the centre of mass, in ``frame``'s axes) as ``vendor``'s load data.

    Returns
    -------
    LoadData
    """
    if vendor not in VENDORS:
        raise ValueError(f"vendor: expected one of {', '.join(VENDORS)}, got {vendor!r}")
    m, c, inertia_c = _checked(mass, com, inertia)
    fields: dict[str, Any]
    if vendor in ("kuka", "abb"):
        moments, R = principal_axes(inertia_c)
        mm = [float(x) for x in 1e3 * c]
        if vendor == "kuka":
            A, B, C = (float(np.degrees(a)) + 0.0 for a in zyx_angles(R))
            fields = dict(M=m, X=mm[0], Y=mm[1], Z=mm[2], A=A, B=B, C=C,
                          JX=float(moments[0]), JY=float(moments[1]), JZ=float(moments[2]))
        else:
            fields = dict(mass=m, cog=mm, aom=[float(x) + 0.0 for x in quaternion(R)],
                          ix=float(moments[0]), iy=float(moments[1]), iz=float(moments[2]))
    elif vendor == "ur":
        fields = dict(mass=m, cog=[float(x) for x in c], inertia=_six(inertia_c))
    elif vendor == "urdf":
        fields = dict(mass=m, xyz=[float(x) for x in c], rpy=[0.0, 0.0, 0.0],
                      **dict(zip(("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
                                 (float(inertia_c[r, k]) for r, k in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))),
                                 strict=True)))
    else:
        fields = dict(m=m, com=[float(x) for x in c], inertia=_six(inertia_c), frame=frame)
    return LoadData(vendor=vendor, fields=fields, frame=frame, note=note)


def load_data_inertia(load_data: LoadData | str) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """(mass kg, com (3,) m, inertia (3, 3) kg m^2 about the centre of mass) of vendor load data, in its frame.

    The inverse of :func:`load_data` (and of :meth:`PayloadEstimate.to_load_data`): enter a
    controller's load data into nedyn, e.g. ``robot.with_payload(*load_data_inertia(ld), frame=ld.frame)``.
    ``load_data`` may be the controller's text itself (read by :func:`parse_load_data`).
    """
    if isinstance(load_data, str):
        load_data = parse_load_data(load_data)
    if not isinstance(load_data, LoadData):
        raise ValueError(f"load_data: expected a nedyn.LoadData or a vendor's text, got {type(load_data).__name__}")
    f, vendor = load_data.fields, load_data.vendor
    if vendor == "kuka":
        R = _rz(np.radians(f["A"])) @ _ry(np.radians(f["B"])) @ _rx(np.radians(f["C"]))
        return float(f["M"]), np.array([f["X"], f["Y"], f["Z"]]) * 1e-3, R @ np.diag([f["JX"], f["JY"], f["JZ"]]) @ R.T
    if vendor == "abb":
        R = quaternion_matrix(f["aom"])
        inertia = R @ np.diag([f["ix"], f["iy"], f["iz"]]) @ R.T
        return float(f["mass"]), np.asarray(f["cog"], dtype=float) * 1e-3, inertia
    if vendor == "ur":
        return float(f["mass"]), np.asarray(f["cog"], dtype=float), _from_six(f["inertia"])
    if vendor == "urdf":
        R = rpy_matrix(f["rpy"])
        inertia = _from_six([f["ixx"], f["iyy"], f["izz"], f["ixy"], f["ixz"], f["iyz"]])
        return float(f["mass"]), np.asarray(f["xyz"], dtype=float), R @ inertia @ R.T
    if vendor == "nedyn":
        return float(f["m"]), np.asarray(f["com"], dtype=float), _from_six(f["inertia"])
    raise ValueError(f"load data: unknown vendor {vendor!r} (expected one of {', '.join(VENDORS)})")


# --- text ---------------------------------------------------------------------------------------------
def _comment(ld):
    # one line of free text in the controller's program: no line break, nothing that ends a comment
    where = f" in frame '{ld.frame}'" if ld.frame not in (None, "") else ""
    return comment_text(f"payload from nedyn{where}" + (f"; {ld.note}" if ld.note else ""))


def parse_load_data(text: str, vendor: str | None = None, source: str = "load data") -> LoadData:
    """A controller's load data read from its own text: KUKA ``LOAD_DATA``, ABB ``loaddata`` or ``tooldata``
    (its ``tload``), UR ``set_target_payload`` / ``set_payload``, a URDF ``<inertial>`` or nedyn's spec.

    Parameters
    ----------
    text : str
        The text (comments allowed; what :meth:`LoadData.text` writes reads back).
    vendor : {"kuka", "abb", "ur", "urdf", "nedyn"}, optional
        Default: detected from the syntax.
    source : str
        How errors name the text (a file name).

    Returns
    -------
    LoadData
        Fields in the vendor's own names and units; ``frame`` the one nedyn's comment line names
        (else None: the caller knows which frame the controller uses); ``note`` what the text
        left implicit.

    Raises
    ------
    nedyn.ModelError
        Text in no known syntax, or a field missing or not a number: ``source:line: VENDOR: field NAME: ...``.
    """
    found = vendor_text.detect(text) if vendor is None else vendor
    if found is None:
        raise ModelError(f"{source}:1: not load data in a known syntax (KUKA LOAD_DATA, ABB loaddata/tooldata, "
                         "UR set_target_payload, a URDF <inertial>, a nedyn spec m=..,com=..)")
    if found not in VENDORS:
        raise ValueError(f"vendor: expected one of {', '.join(VENDORS)}, got {found!r}")
    fields, note = vendor_text.read(text, found, source)
    frame = vendor_text.frame_of(text)
    if found == "nedyn" and fields.get("frame") is not None:
        frame = fields["frame"]
    return LoadData(vendor=found, fields=fields, frame=frame, note=note)
