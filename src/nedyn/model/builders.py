"""Robot builders: the lecture's two-link arm and Denavit-Hartenberg tables.

Both accept SymPy expressions for parameters (see :mod:`nedyn.symbolic`); numbers give a
numeric robot ready for the kernels.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from nedyn.errors import ModelError
from nedyn.model.body import Body, Frame
from nedyn.model.robot import Robot
from nedyn.model.spatial import homogeneous, is_symbolic, rot_x, rot_z
from nedyn.model.values import array as _array
from nedyn.model.values import check_rigid
from nedyn.model.values import exact as _exact_values
from nedyn.model.values import scalar as _scalar

# Named parameter sets of the two-link arm (kg, m, m/s^2); lc and I follow from the slender bar.
PRESETS_2R = {
    "bar": dict(m1=1.0, m2=1.0, l1=1.0, l2=1.0, g=9.81),       # unit slender bars
    "lecture": dict(m1=2.0, m2=1.0, l1=1.0, l2=0.8, g=9.81),   # the arm of ``nedyn lecture`` and the CLI's 2r
}
PARAMS_2R = ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "g")
Z_AXIS = np.array([0.0, 0.0, 1.0])     # every joint of these builders turns about its frame's z (Body copies it)


def planar_2r(m1: float | None = None, m2: float | None = None, l1: float | None = None, l2: float | None = None,
              lc1: float | None = None, lc2: float | None = None, I1: float | None = None, I2: float | None = None,
              g: float | None = None, symbolic: bool = False, preset: str = "bar") -> Robot:
    """The lecture's two-link planar arm (NPTEL lecture 39, after Asada ch. 7).

    Motion in the x-y plane, z out of the plane, gravity along -y; theta1 is measured from
    the x axis, theta2 relative to link 1.  Each link is a bar along its frame's x axis.

    Parameters
    ----------
    m1, m2 : float
        Link masses (kg); default from ``preset``.
    l1, l2 : float
        Link lengths (m); default from ``preset``.
    lc1, lc2 : float, optional
        Distance from joint i to link i's centre of mass (m); default: half the length.
    I1, I2 : float, optional
        Moment of inertia about the centre of mass, about z (kg m^2); default: m l^2 / 12,
        the slender bar.  The bar's inertia about its own axis is zero, as the lecture assumes.
    g : float
        Gravity (m/s^2), acting along -y; default 9.81.
    symbolic : bool
        True: every parameter not given is a SymPy symbol named as its argument (``m1 m2 l1
        l2 lc1 lc2 I1 I2 g``, positive); given numbers are made exact (0.8 -> 4/5); the preset
        is ignored.
    preset : {"bar", "lecture"}
        The values of the parameters not given: ``"bar"`` unit slender bars (m1 = m2 = 1 kg,
        l1 = l2 = 1 m); ``"lecture"`` the arm of ``nedyn lecture`` and of the command line's
        ``2r`` (m1 = 2 kg, m2 = 1 kg, l1 = 1 m, l2 = 0.8 m, see :func:`lecture_arm`).

    Returns
    -------
    Robot
        Joint frames at the joints; frame ``tool`` at the tip of link 2.
    """
    if preset not in PRESETS_2R:
        raise ModelError(f"preset: expected one of {', '.join(map(repr, PRESETS_2R))}, got {preset!r}")
    if symbolic:
        import sympy

        given = dict(m1=m1, m2=m2, l1=l1, l2=l2, lc1=lc1, lc2=lc2, I1=I1, I2=I2, g=g)
        m1, m2, l1, l2, lc1, lc2, I1, I2, g = (sympy.Symbol(k, positive=True) if v is None else _exact(k, v)
                                               for k, v in given.items())
    else:
        given = dict(m1=m1, m2=m2, l1=l1, l2=l2, g=g)
        m1, m2, l1, l2, g = (PRESETS_2R[preset][k] if v is None else v for k, v in given.items())
    lc1 = l1 / 2 if lc1 is None else lc1
    lc2 = l2 / 2 if lc2 is None else lc2
    I1 = m1 * l1 ** 2 / 12 if I1 is None else I1
    I2 = m2 * l2 ** 2 / 12 if I2 is None else I2
    dtype = object if is_symbolic([m1, m2, l1, l2, lc1, lc2, I1, I2, g]) else float

    def bar(inertia_z):
        out = np.zeros((3, 3), dtype=dtype)
        out[:] = 0
        out[1, 1] = inertia_z
        out[2, 2] = inertia_z
        return out

    zero = np.zeros(3, dtype=dtype)
    bodies = (
        Body(name="link1", joint="joint1", parent=-1, axis=Z_AXIS, translation=zero.copy(),
             mass=m1, com=np.array([lc1, 0, 0], dtype=dtype), inertia=bar(I1)),
        Body(name="link2", joint="joint2", parent=0, axis=Z_AXIS, translation=np.array([l1, 0, 0], dtype=dtype),
             mass=m2, com=np.array([lc2, 0, 0], dtype=dtype), inertia=bar(I2)),
    )
    tool = Frame("tool", 1, homogeneous(np.eye(3), np.array([l2, 0, 0], dtype=dtype)))
    return Robot(bodies=bodies, gravity=np.array([0, -g, 0], dtype=dtype), name="planar_2r", frames=(tool,))


def _exact(name, value):
    """A parameter of a symbolic arm: SymPy objects as they are, numbers exact (decimal floats as their rational)."""
    import sympy

    if isinstance(value, sympy.Basic):
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not np.isfinite(value):
        raise ModelError(f"{name}: expected a finite number or a SymPy expression, got {value!r}")
    return sympy.Integer(int(value)) if float(value).is_integer() else sympy.Rational(repr(float(value)))


def lecture_arm(**params: Any) -> Robot:
    """The arm of ``nedyn lecture``: :func:`planar_2r` with ``preset="lecture"``.

    m1 = 2 kg, m2 = 1 kg, l1 = 1 m, l2 = 0.8 m, slender bars (lc = l/2, I = m l^2/12 about
    the centre of mass: lc1 = 0.5 m, lc2 = 0.4 m, I1 = 1/6 kg m^2, I2 = 0.16/3 kg m^2),
    g = 9.81 m/s^2 along -y.  Keyword arguments (any of ``m1 m2 l1 l2 lc1 lc2 I1 I2 g``)
    replace single values, e.g. ``lecture_arm(m2=1.5)``; lc and I not given follow the bar
    from the lengths and masses in use.
    """
    return planar_2r(preset="lecture", **params)


@dataclass(frozen=True)
class DHLink:
    """One row of a Denavit-Hartenberg table, with the link's inertial parameters.

    Parameters
    ----------
    a, alpha, d : float
        Link length (m), twist (rad), offset (m).  In the modified convention ``a`` and
        ``alpha`` are Craig's a_{i-1}, alpha_{i-1} (as Corke's RevoluteMDH stores them).
    offset : float
        Added to the joint variable: theta = q + offset (revolute) or d = q + offset (prismatic).
    kind : {"revolute", "prismatic"}
    theta : float
        The fixed joint angle of a prismatic joint (rad).
    mass : float
        kg.
    com : (3,)
        Centre of mass in this link's DH frame (m), as Corke's ``r``.
    inertia : (3, 3)
        Inertia about the centre of mass, in the link's DH frame axes (kg m^2).
    qlim : (2,), optional
        Joint limits (lower, upper) of the joint variable q (rad, or m for a prismatic joint).
    viscous, coulomb, armature : float
        Joint friction and reflected rotor inertia (see :class:`nedyn.Body`).
    name : str, optional
        Joint name (default ``joint<i>``).
    """

    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    offset: float = 0.0
    kind: str = "revolute"
    mass: float = 0.0
    com: ArrayLike = (0.0, 0.0, 0.0)
    inertia: ArrayLike = field(default_factory=lambda: np.zeros((3, 3)))
    theta: float = 0.0
    qlim: ArrayLike | None = None
    viscous: float = 0.0
    coulomb: float = 0.0
    armature: float = 0.0
    name: str | None = None


def _tool(tool):
    """The tool pose, checked: numbers (or SymPy) of shape (4, 4), and rigid when numeric."""
    pose = _array(tool, (4, 4), "tool")
    if not is_symbolic(pose):
        check_rigid(pose, "tool")
    return pose


def _translate(x=0, y=0, z=0):
    return homogeneous(np.eye(3), np.array([x, y, z], dtype=object if is_symbolic([x, y, z]) else float))


def _rot(fn, angle):
    return homogeneous(fn(angle), np.zeros(3))


def _checked_link(link, i):
    """The link with its DH numbers checked (numbers or SymPy, never booleans or strings) and its sizes right."""
    where = f"links[{i}]"
    if not isinstance(link, DHLink):
        raise ModelError(f"{where}: expected nedyn.DHLink, got {type(link).__name__}")
    if link.kind not in ("revolute", "prismatic"):
        raise ModelError(f"{where}: unknown joint kind {link.kind!r} (expected 'revolute' or 'prismatic')")
    for key in ("a", "alpha", "d", "offset", "theta"):
        value = _scalar(getattr(link, key), f"{where}: {key}")
        if not is_symbolic(value) and not np.isfinite(value):
            raise ModelError(f"{where}: {key} must be finite, got {value}")
    com = _array(link.com, (3,), f"{where}: com")
    inertia = _array(link.inertia, (3, 3), f"{where}: inertia")
    qlim = link.qlim
    if qlim is not None:
        qlim = tuple(_array(qlim, (2,), f"{where}: qlim (lower, upper)"))
    if link.name is not None and not isinstance(link.name, str):
        raise ModelError(f"{where}: name must be a string, got {type(link.name).__name__}")
    return com, inertia, qlim


def from_dh(links: Iterable[DHLink], convention: str = "standard", gravity: ArrayLike = (0.0, 0.0, -9.81),
            name: str = "dh_robot", tool: ArrayLike | None = None, inertia_check: str | None = None) -> Robot:
    """A serial robot from a Denavit-Hartenberg table.

    Standard DH (Corke, Spong): A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i turns
    about z_{i-1}.  Body i's frame is placed where joint i acts (frame i-1 turned by the joint
    variable), so that the reaction wrench of joint i is about a point on its axis; link i's
    ``com`` and ``inertia``, given in DH frame i, are carried into it.
    Modified DH (Craig): A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i); body i's frame
    is DH frame i itself.

    Parameters
    ----------
    links : sequence of DHLink
    convention : {"standard", "modified"}
    gravity : (3,)
        Gravity in base coordinates (m/s^2).
    tool : (4, 4), optional
        Tool pose in the last DH frame; the frame ``tool`` is the last DH frame composed with it.
        A rigid transform: rotation orthonormal with determinant +1, last row 0 0 0 1 (each within
        1e-6); ModelError otherwise.
    inertia_check : {"error", "warn"} or None
        ``"warn"`` loads inertias no rigid body can have (a published table, knowingly), with a
        :class:`nedyn.ModelWarning` naming each body and rule; see :class:`nedyn.Body`.
        None (the default): ``"error"``.

    Returns
    -------
    Robot
    """
    if convention not in ("standard", "modified"):
        raise ModelError(f"convention: expected 'standard' or 'modified', got {convention!r}")
    links = list(links)
    if not links:
        raise ModelError("links: a DH table needs at least one link")
    checked = [_checked_link(link, i) for i, link in enumerate(links)]
    # A symbolic table is built in exact arithmetic: a float times a symbol would leak 0.0833.. for 1/12
    exact = _exact_values if any(is_symbolic([k.a, k.alpha, k.d, k.offset, k.theta, k.mass, k.com, k.inertia])
                                for k in links) else (lambda value: value)
    bodies = []
    after_previous = exact(np.eye(4))    # DH frame i-1 in body i-1's frame (standard convention)
    for i, (link, (com_dh, inertia_dh, qlim)) in enumerate(zip(links, checked, strict=True)):
        revolute = link.kind == "revolute"
        # The part of A_i that commutes with the joint motion goes before the joint.
        rz, rx, tz, tx = (exact(m) for m in (_rot(rot_z, link.offset if revolute else link.theta),
                                             _rot(rot_x, link.alpha), _translate(z=link.d), _translate(x=link.a)))
        along_joint = rz if revolute else rz @ exact(_translate(z=link.d + link.offset))
        if convention == "standard":
            before = after_previous @ along_joint
            after = (tz if revolute else exact(np.eye(4))) @ tx @ rx
        else:
            before = rx @ tx @ along_joint
            before = before @ tz if revolute else before
            after = exact(np.eye(4))
        # com and inertia are given in DH frame i = body frame composed with ``after``
        rot_after, pos_after = after[:3, :3], after[:3, 3]
        com = rot_after @ exact(np.asarray(com_dh)) + pos_after
        inertia = rot_after @ exact(np.asarray(inertia_dh)) @ rot_after.T
        lower, upper = (-np.inf, np.inf) if qlim is None else qlim
        bodies.append(Body(
            name=f"link{i + 1}", joint=link.name or f"joint{i + 1}", parent=i - 1, joint_type=link.kind,
            axis=Z_AXIS, rotation=before[:3, :3], translation=before[:3, 3], mass=link.mass, com=com,
            inertia=inertia, lower=lower, upper=upper, viscous=link.viscous, coulomb=link.coulomb,
            armature=link.armature, inertia_check=inertia_check))
        after_previous = after
    tool_pose = after_previous if tool is None else after_previous @ exact(_tool(tool))
    frames = (Frame("tool", len(bodies) - 1, tool_pose),)
    # Robot checks and converts gravity as given (its field is typed as what it stores)
    return Robot(bodies=tuple(bodies), gravity=cast(np.ndarray, gravity), name=name, frames=frames)
