"""Which columns of a table hold which joint: the one home of joint-column naming.

Per-joint columns are named ``<prefix><i>`` (``q1``..``qn``, numbers from 1) or
``<prefix>_<joint name>``, or selected by a pattern with one ``*`` standing for the joint
(``actual_q_*``), or listed in joint order.  With a robot, the columns must be exactly its joints.

Files are SI (rad, rad/s, rad/s^2; m for prismatic joints).  A column in degrees carries the unit
in its name -- ``q1_deg``, ``qd1_deg_s``, ``qdd1_deg_s2``, ``q_<joint>_deg`` -- and every reader
reads it as degrees (:func:`degree_scale`); no option changes how a file is read, so what one
command writes reads back as the same motion whatever flags the next is given.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

from nedyn.errors import DataFileError

if TYPE_CHECKING:
    import numpy as np

    from nedyn.model.robot import Robot


# the unit suffix of a joint column in degrees, per quantity
DEGREE_SUFFIX = {"q": "_deg", "qd": "_deg_s", "qdd": "_deg_s2"}
_SUFFIX_RE = re.compile(r"_deg(_s2?)?$")


def unit_stripped(path, header, quantity):
    """The header with ``quantity``'s degree suffix taken off its joint columns (``q1_deg`` -> ``q1``).

    A joint column of ``quantity`` with another quantity's suffix (``qd1_deg``) is refused naming the
    right name, rather than left unread."""
    suffix = DEGREE_SUFFIX.get(quantity)
    if suffix is None:
        return list(header)
    out = []
    for c, name in enumerate(header):
        m = _SUFFIX_RE.search(name)
        if m and joint_key(name[:m.start()], quantity) is not None:
            if m.group(0) != suffix:
                right = name[:m.start()] + suffix
                raise DataFileError(f"{path}:1:{c + 1}: column '{name}': a {quantity} column in degrees is named "
                                    f"'{right}' ({'deg' + suffix[4:].replace('_', '/')})")
            name = name[:m.start()]
        out.append(name)
    return out


def degree_scale(path, header, quantity, cols, robot=None):
    """(n,) factors from a quantity's columns ``cols`` to SI: pi/180 for a column named in degrees, else 1.

    DataFileError for a column in degrees of a prismatic joint (its unit is m)."""
    import numpy as np

    suffix = DEGREE_SUFFIX.get(quantity)
    scale = np.ones(len(cols))
    for j, c in enumerate(cols):
        if suffix is not None and header[c].endswith(suffix):
            if robot is not None and robot.bodies[j].joint_type != "revolute":
                raise DataFileError(f"{path}:1:{c + 1}: column '{header[c]}': joint {j + 1} "
                                    f"('{robot.joint_names[j]}') is prismatic; its column is in m, without '_deg'")
            scale[j] = np.pi / 180.0
    return scale


def joint_key(name: str, prefix: str) -> int | str | None:
    """The joint a column ``<prefix><i>`` or ``<prefix>_<joint>`` names: an int, a str, or None."""
    if name.startswith(prefix):
        rest = name[len(prefix):]
        if rest.isdigit():
            return int(rest)
        if rest.startswith("_") and len(rest) > 1:
            return rest[1:]
    return None


def joint_columns(path: object, header: Sequence[str], data: np.ndarray, robot: Robot,
                  prefixes: Sequence[str] = ("q", "qd", "qdd")) -> list[np.ndarray]:
    """Pick per-joint columns named ``<prefix>1..<prefix>n`` or ``<prefix>_<joint name>``.

    Returns one ``(rows, n)`` array per prefix, in the robot's joint order and in SI units (columns
    named in degrees, ``q1_deg``, converted: :func:`degree_scale`).  The columns of a
    prefix must be exactly the robot's joints: DataFileError names the first missing column,
    and a column for a joint the robot does not have (``q7`` on a six-joint arm, ``q_<name>``
    with an unknown name).  (:func:`table_columns` does the matching.)
    """
    out = []
    for prefix in prefixes:
        cols = table_columns(path, header, prefix, None, robot)[0]
        out.append(data[:, cols] * degree_scale(path, header, prefix, cols, robot))
    return out


def name_order(names: Sequence[str], robot: Robot, what: str, extra_ok: bool = False) -> list[int]:
    """Indices into ``names`` giving ``robot``'s joints in order; ValueError naming a missing or unknown joint."""
    names = list(names)
    missing = [j for j in robot.joint_names if j not in names]
    if missing:
        raise DataFileError(f"{what}: has no joint '{missing[0]}' of robot '{robot.name}' "
                            f"(the log's joints: {', '.join(names)}); a joint that does not carry the load can be "
                            "locked at its value: lock={NAME: VALUE} / --lock NAME=VALUE")
    unknown = [j for j in names if j not in robot.joint_names]
    if unknown and not extra_ok:
        raise DataFileError(f"{what}: joint '{unknown[0]}' is not a joint of robot '{robot.name}' "
                            f"(joints: {', '.join(robot.joint_names)})")
    return [names.index(j) for j in robot.joint_names]


def _matches(header, quantity, spec):
    """[(column index, key)] of the columns a spec selects; key: the joint's number (int) or name (str)."""
    if spec is None:
        return [(c, k) for c, name in enumerate(header) if (k := joint_key(name, quantity)) is not None]
    if isinstance(spec, str):
        if spec.count("*") != 1:
            raise ValueError(f"columns: the {quantity} pattern {spec!r} needs exactly one '*' (the joint)")
        head, tail = spec.split("*")
        rx = re.compile(re.escape(head) + "(.+)" + re.escape(tail))
        out = []
        for c, name in enumerate(header):
            m = rx.fullmatch(name)
            if m:
                key = m.group(1)
                out.append((c, int(key) if key.isdigit() else key))
        return out
    return [(header.index(n) if n in header else -1, k) for k, n in enumerate(spec)]


def _expected(quantity, spec, key, joint=None):
    if spec is None:
        return f"'{quantity}{key}'" + (f" (or '{quantity}_{joint}')" if joint else "")
    if isinstance(spec, str):
        return f"'{spec.replace('*', str(key))}'" + (f" (or '{spec.replace('*', joint)}')" if joint else "")
    return f"'{spec[key]}'"


def table_columns(path, header, quantity, spec, robot=None, required=True):
    """Column indices of one quantity in joint order, and the joints' names (or None); (None, None) if absent.

    ``spec``: None (the convention ``<quantity><i>`` / ``<quantity>_<joint>``, numbers from 1), a
    pattern with one ``*`` (numbers from 0 or 1, as the file has them, or names), or a list of
    column names in joint order.  With ``robot`` the columns must be exactly its joints.
    """
    found = _matches(unit_stripped(path, header, quantity) if spec is None else header, quantity, spec)
    if not isinstance(spec, (str, type(None))):
        absent = [spec[k] for c, k in found if c < 0]
        if absent:
            raise DataFileError(f"{path}:1: missing column '{absent[0]}' (columns={quantity!r} list)")
    if not found:
        if not required:
            return None, None
        if spec is None:
            joint = robot.joint_names[0] if robot is not None else "<joint>"
            raise DataFileError(f"{path}:1: missing column '{quantity}1' (or '{quantity}_{joint}')"
                                + (f" for joint 1 of {robot.n}" if robot is not None else " (one per joint)"))
        raise DataFileError(f"{path}:1: no column matches the {quantity} pattern '{spec}'")
    if spec is None:
        base = 1
    elif isinstance(spec, str):
        base = 0 if any(k == 0 for _, k in found if isinstance(k, int) and not isinstance(k, bool)) else 1
    else:
        base = 0
    return (_by_robot if robot is not None else _by_log)(path, header, quantity, spec, found, base, robot)


def _by_log(path, header, quantity, spec, found, base, robot):
    ints = [(c, k) for c, k in found if isinstance(k, int)]
    if ints and len(ints) != len(found):
        raise DataFileError(f"{path}:1: the {quantity} columns mix joint numbers and names "
                            f"('{header[ints[0][0]]}'); give the robot to match them")
    if not ints:
        return [c for c, _ in found], [k for _, k in found]
    ints.sort(key=lambda ck: ck[1])
    for want, (c, k) in enumerate(ints, start=base):
        if k != want:
            raise DataFileError(f"{path}:1: missing column {_expected(quantity, spec, want)} "
                                f"(the {quantity} columns jump to '{header[c]}')")
    return [c for c, _ in ints], None


def _by_robot(path, header, quantity, spec, found, base, robot):
    slots = {}
    for c, k in found:
        if isinstance(k, int):
            if not base <= k < base + robot.n:
                span = f"{_expected(quantity, spec, base)}..{_expected(quantity, spec, base + robot.n - 1)}"
                raise DataFileError(f"{path}:1:{c + 1}: column '{header[c]}': robot '{robot.name}' has {robot.n} "
                                    f"joints ({span})")
            joint = k - base
        elif k in robot.joint_names:
            joint = robot.joint_names.index(k)
        else:
            raise DataFileError(f"{path}:1:{c + 1}: column '{header[c]}': robot '{robot.name}' has no joint "
                                f"'{k}' (joints: {', '.join(robot.joint_names)})")
        if joint in slots:
            raise DataFileError(f"{path}:1:{c + 1}: columns '{header[slots[joint]]}' and '{header[c]}' "
                                f"both give joint {joint + 1}")
        slots[joint] = c
    for joint, name in enumerate(robot.joint_names):
        if joint not in slots:
            raise DataFileError(f"{path}:1: missing column {_expected(quantity, spec, joint + base, name)} "
                                f"for joint {joint + 1} of {robot.n} (a joint that does not carry the load can be "
                                "locked at its value: --lock NAME=VALUE)")
    return [slots[j] for j in range(robot.n)], list(robot.joint_names)
