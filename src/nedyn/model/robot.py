"""The robot model: an immutable kinematic tree of rigid bodies (:mod:`nedyn.model.body`), compiled
once into the flat array the kernels read (:mod:`nedyn.model.compiled`).

Parents come before children (``parent[i] < i``), so one forward loop over ``i``
visits every parent before its children, and one backward loop visits children first.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.errors import ModelError
from nedyn.model.body import Body, Frame, Mimic
from nedyn.model.compiled import COLUMNS, N_COLS, CompiledModel, Reduction, joint_kind
from nedyn.model.locking import locked_bodies
from nedyn.model.spatial import combine_rigid, is_symbolic
from nedyn.model.values import array as _array
from nedyn.model.values import exact, refuse_non_numbers


@dataclass(frozen=True, eq=False)
class Robot:
    """An immutable robot model: bodies in topological order, gravity and named frames.

    Build one with :func:`nedyn.planar_2r`, :func:`nedyn.from_dh` or :func:`nedyn.from_urdf`,
    or directly from :class:`Body` objects.  Copies with changes are cheap:
    :meth:`replace`, :meth:`with_payload`, :meth:`with_joint_params`.

    Parameters
    ----------
    bodies : sequence of Body
        One per joint, parents before children.
    gravity : (3,) array
        Gravity acceleration in world (base) coordinates, m/s^2.
    name : str
    frames : sequence of Frame
        Extra named frames; ``tool`` (when present) is the end-effector.
    mimic : sequence of Mimic
        Joints that follow others (the constrained system): the robot's coordinates ``q`` are then
        the other joints, ``n`` counts them, and every numeric function maps them to the tree's
        joints (``q_tree = G q + offset``) and its joint-space results back (``G^T tau``,
        ``G^T M G``).  ``bodies`` stays the whole tree.

    Attributes
    ----------
    generated : nedyn.unrolled.generated.GeneratedKernels or None
        The kernels generated for this model when the robot comes from :func:`nedyn.specialize`
        (the dynamics functions then run them); None otherwise, and for every copy (``replace``).
    """

    bodies: tuple[Body, ...]
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -9.81]))
    name: str = "robot"
    frames: tuple[Frame, ...] = ()
    mimic: tuple[Mimic, ...] = ()
    generated: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ModelError(f"robot name: expected a string, got {type(self.name).__name__}")
        bodies = tuple(self.bodies)
        if not bodies:
            raise ModelError(f"robot '{self.name}': has no moving joints")
        for i, body in enumerate(bodies):
            if not isinstance(body, Body):
                raise ModelError(f"robot '{self.name}': bodies[{i}] is not a nedyn.Body")
            if not -1 <= body.parent < i:
                raise ModelError(
                    f"body '{body.name}': parent index {body.parent} must be -1 (base) or a body listed before it"
                    " (a kinematic tree in topological order has no loops)")
        for kind in ("name", "joint"):
            names = [getattr(b, kind) for b in bodies]
            dupes = sorted({x for x in names if names.count(x) > 1})
            if dupes:
                raise ModelError(f"robot '{self.name}': {kind} name '{dupes[0]}' is used more than once")
        object.__setattr__(self, "bodies", bodies)
        gravity = _array(self.gravity, (3,), f"robot '{self.name}': gravity")
        if not is_symbolic(gravity) and not np.all(np.isfinite(gravity)):
            raise ModelError(f"robot '{self.name}': gravity must be finite, got {gravity}")
        object.__setattr__(self, "gravity", gravity)
        frames = tuple(self.frames)
        for frame in frames:
            if not -1 <= frame.body < len(bodies):
                raise ModelError(f"frame '{frame.name}': body index {frame.body} out of range")
        object.__setattr__(self, "frames", frames)
        object.__setattr__(self, "mimic", _checked_mimic(self.mimic, bodies, self.name))

    # --- read-only views ------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of coordinates (degrees of freedom): the joints, less the mimic joints that follow others."""
        return len(self.bodies) - len(self.mimic)

    @functools.cached_property
    def joints(self) -> tuple[Body, ...]:
        """The bodies whose joints are the coordinates, in the order of ``q``: ``bodies`` unless joints mimic others."""
        following = {m.joint for m in self.mimic}
        return tuple(b for b in self.bodies if b.joint not in following)

    @property
    def joint_names(self) -> list[str]:
        """The coordinates' joint names, in the order of ``q``."""
        return [b.joint for b in self.joints]

    @property
    def body_names(self) -> list[str]:
        return [b.name for b in self.bodies]

    @property
    def parents(self) -> NDArray[np.int64]:
        return np.array([b.parent for b in self.bodies], dtype=np.int64)

    @property
    def lower(self) -> NDArray[np.float64]:
        """(n,) position limits of the coordinates (rad, m), and ``upper``, ``velocity_limit``, ``effort_limit``."""
        return np.array([b.lower for b in self.joints])

    @property
    def upper(self) -> NDArray[np.float64]:
        return np.array([b.upper for b in self.joints])

    @property
    def velocity_limit(self) -> NDArray[np.float64]:
        return np.array([b.velocity_limit for b in self.joints])

    @property
    def effort_limit(self) -> NDArray[np.float64]:
        return np.array([b.effort_limit for b in self.joints])

    @property
    def is_symbolic(self) -> bool:
        """True when some parameter is a SymPy expression (use :mod:`nedyn.symbolic`)."""
        return any(is_symbolic(getattr(b, f.name)) for b in self.bodies for f in dataclasses.fields(Body)
                   if f.name not in ("name", "joint", "parent", "joint_type")) or is_symbolic(self.gravity)

    def __repr__(self) -> str:
        kinds = "".join("R" if b.joint_type == "revolute" else "P" for b in self.joints)
        mimic = f", mimic={len(self.mimic)}" if self.mimic else ""
        specialised = ", specialised" if self.generated else ""
        return f"Robot(name={self.name!r}, n={self.n}, joints={kinds}{mimic}{specialised})"

    # --- lookups ----------------------------------------------------------------------
    def body_index(self, key: int | str) -> int:
        """Index of a body given its index, body name or joint name."""
        _refuse_boolean(key)
        count = len(self.bodies)
        if isinstance(key, (int, np.integer)):
            if not -count <= key < count:
                raise ModelError(f"robot '{self.name}': body index {key} out of range for {count} bodies")
            return int(key) % count
        for i, body in enumerate(self.bodies):
            if key in (body.name, body.joint):
                return i
        raise ModelError(f"robot '{self.name}': no body or joint named {key!r}")

    def frame(self, name: int | str | None) -> Frame:
        """A frame the model keeps, or a body's own frame (by body name, joint name or index).

        ``None`` gives ``tool`` when defined, else the last body's origin."""
        _refuse_boolean(name)
        if name is None:
            name = "tool"
            if not any(f.name == name for f in self.frames):
                return Frame(self.bodies[-1].name, len(self.bodies) - 1, np.eye(4))
        for frame in self.frames:
            if frame.name == name:
                return frame
        if isinstance(name, (int, np.integer)) or any(name in (b.name, b.joint) for b in self.bodies):
            i = self.body_index(name)
            return Frame(self.bodies[i].name, i, np.eye(4))
        raise ModelError(f"robot '{self.name}': no frame named {name!r}")

    # --- copies with changes ------------------------------------------------------------
    def replace(self, **changes: Any) -> Robot:
        """A copy with fields changed, e.g. ``robot.replace(gravity=(0, 0, 0))``."""
        return dataclasses.replace(self, **changes)

    def locked(self, values: Mapping[str, float]) -> Robot:
        """The model with the joints of ``values`` fixed at those values (rad, m): their bodies merged into
        their parents, every frame kept (the locked bodies' own frames too, by their names).

        ``robot.locked({"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04})`` is the Panda's arm
        with its fingers open, for a log that has no finger joints.  The remaining joints keep their
        order, limits and friction; a name the model lacks, or a value outside the joint's limits, is a
        :class:`nedyn.ModelError` (see :mod:`nedyn.model.locking`).
        """
        values, mimic = self._locked_mimic(dict(values))
        bodies, frames = locked_bodies(self.bodies, self.frames, values, self.name)
        return self.replace(bodies=bodies, frames=frames, mimic=mimic)

    def _locked_mimic(self, values: dict[str, float]) -> tuple[dict[str, float], tuple[Mimic, ...]]:
        """(the values to lock, the mimic rules left): a locked leader locks its followers where its rule puts
        them; a follower is locked only with its leader (or at the value the rule gives)."""
        kept = []
        for rule in self.mimic:
            if rule.leader in values:
                value = rule.multiplier * float(values[rule.leader]) + rule.offset
                if rule.joint in values and abs(float(values[rule.joint]) - value) > 1e-12 * max(1.0, abs(value)):
                    raise ModelError(f"robot '{self.name}': locked: mimic joint '{rule.joint}' follows "
                                     f"'{rule.leader}' to {value:g}, not {float(values[rule.joint]):g}")
                values[rule.joint] = value
            elif rule.joint in values:
                raise ModelError(f"robot '{self.name}': locked: mimic joint '{rule.joint}' follows "
                                 f"'{rule.leader}'; lock '{rule.leader}' (the joint it follows) instead")
            else:
                kept.append(rule)
        return values, tuple(kept)

    def with_payload(self, mass: float, com: ArrayLike, inertia: ArrayLike | None = None,
                     frame: int | str | None = None) -> Robot:
        """A new robot carrying a rigid payload fixed to a body or to a named frame.

        Parameters
        ----------
        mass : float
            Payload mass (kg), non-negative.
        com : (3,) array
            Payload centre of mass in ``frame`` (m).
        inertia : (3, 3) array, optional
            Payload inertia about its own centre of mass, axes of ``frame`` (kg m^2);
            a point mass when omitted.
        frame : int or str, optional
            Body index, body name, joint name, or the name of any frame the model keeps (a URDF
            link merged into a body, such as ``tool0`` or a flange): the centre of mass and
            inertia are carried from that frame into its body's.  Default: the last body of a
            serial robot; a tree robot has several tips, so there it must be given.
        """
        index, pose = self.attachment(frame)
        # Body checks and converts the values as given (its fields are typed as what it stores)
        payload = Body(name="payload", joint="payload", parent=-1, mass=mass, com=cast(np.ndarray, com),
                       inertia=np.zeros((3, 3)) if inertia is None else cast(np.ndarray, inertia))
        mass, com_body, inertia_body = payload.mass, payload.com, payload.inertia
        if self.is_symbolic:    # decimals as the rationals typed: 1.5 beside lc2 is 3/2, never 1.5 (a 1e-15 in H22)
            mass, com_body, inertia_body, pose = exact(mass), exact(com_body), exact(inertia_body), exact(pose)
        if not np.array_equal(pose, np.eye(4)):      # given in a frame of the body: carry it into the body's
            rot, pos = pose[:3, :3], pose[:3, 3]
            com_body, inertia_body = rot @ com_body + pos, rot @ inertia_body @ rot.T
        body = self.bodies[index]
        m, c, inertia_c = combine_rigid(body.mass, body.com, body.inertia, mass, com_body, inertia_body)
        bodies = list(self.bodies)
        bodies[index] = body.replace(mass=m, com=c, inertia=(inertia_c + inertia_c.T) / 2)
        return self.replace(bodies=tuple(bodies))

    @property
    def tips(self) -> list[str]:
        """Names of the bodies no other body hangs from (one for a serial robot)."""
        has_child = {b.parent for b in self.bodies}
        return [b.name for i, b in enumerate(self.bodies) if i not in has_child]

    def attachment(self, frame: int | str | None = None) -> tuple[int, np.ndarray]:
        """(body index, 4x4 pose in that body's frame) of ``frame``: a body index, body, joint or frame name.

        ``None`` is the last body of a serial robot; on a tree (several tips) it is an error that
        lists the tips, as picking one would put a gripper's payload on a finger."""
        _refuse_boolean(frame)
        if frame is None:
            tips = self.tips
            if len(tips) > 1:
                raise ModelError(f"robot '{self.name}': is a tree with {len(tips)} tips ({', '.join(tips)}); "
                                 "name the body or frame with frame=")
            return len(self.bodies) - 1, np.eye(4)
        if isinstance(frame, (int, np.integer)) or any(frame in (b.name, b.joint) for b in self.bodies):
            return self.body_index(frame), np.eye(4)
        for kept in self.frames:
            if kept.name == frame:
                if kept.body < 0:
                    raise ModelError(f"frame '{frame}': is fixed to the base; a payload there moves with no joint")
                symbolic = is_symbolic(kept.transform)      # a symbolic arm's tool sits at l2
                return kept.body, np.asarray(kept.transform, dtype=object if symbolic else float)
        raise ModelError(f"robot '{self.name}': no body, joint or frame named {frame!r}")

    def with_joint_params(self, viscous: ArrayLike | None = None, coulomb: ArrayLike | None = None,
                          armature: ArrayLike | None = None) -> Robot:
        """A copy with friction or armature set per joint (a scalar applies to every joint).

        One value per joint of the tree (``len(bodies)``: mimic joints included, as they have their own)."""
        bodies = list(self.bodies)
        count = len(bodies)
        for name, values in (("viscous", viscous), ("coulomb", coulomb), ("armature", armature)):
            if values is None:
                continue
            refuse_non_numbers(values, name)
            try:
                values = np.broadcast_to(np.asarray(values, dtype=float), (count,))
            except ValueError:
                raise ModelError(f"{name}: expected a number or one per joint ({count},), "
                                 f"got shape {np.shape(values)}") from None
            bodies = [b.replace(**{name: float(v)}) for b, v in zip(bodies, values, strict=True)]
        return self.replace(bodies=tuple(bodies))

    # --- compilation ----------------------------------------------------------------------
    @functools.cached_property
    def compiled(self) -> CompiledModel:
        """The flat arrays the kernels read (built once per robot, then cached), and the map from the
        coordinates to the tree's joints when some joints mimic others."""
        if self.is_symbolic:
            raise ModelError(f"robot '{self.name}': has symbolic parameters ({_symbols(self)}); the numeric "
                             "functions need numbers: nedyn.symbolic.derive(robot) gives its equations of motion, "
                             "or substitute numbers first")
        array = np.zeros((len(self.bodies) + 1, N_COLS))
        for i, b in enumerate(self.bodies):
            row = array[i]
            for name in ("rotation", "translation", "axis", "mass", "com", "inertia", "viscous", "coulomb",
                         "armature"):
                value = np.asarray(getattr(b, name), dtype=float)
                row[COLUMNS[name]] = value.ravel() if value.ndim else value
            row[COLUMNS["parent"]] = b.parent
            row[COLUMNS["joint_kind"]] = joint_kind(b)
        array[-1, :3] = np.asarray(self.gravity, dtype=float)
        array.setflags(write=False)
        return CompiledModel(array, self._reduction() if self.mimic else None)

    def _reduction(self) -> Reduction:
        """G and the offsets of the mimic constraint: q_tree = G q + offset."""
        column = {b.joint: k for k, b in enumerate(self.joints)}
        matrix, offset = np.zeros((len(self.bodies), self.n)), np.zeros(len(self.bodies))
        rules = {m.joint: m for m in self.mimic}
        for i, body in enumerate(self.bodies):
            rule = rules.get(body.joint)
            if rule is None:
                matrix[i, column[body.joint]] = 1.0
            else:
                matrix[i, column[rule.leader]], offset[i] = rule.multiplier, rule.offset
        return Reduction(matrix, offset)


def _refuse_boolean(key: Any) -> None:
    """ModelError for a boolean where a frame, body or joint is named (True would be body 1)."""
    if isinstance(key, (bool, np.bool_)):
        raise ModelError(f"frame: expected a body, joint or frame name or a body index, got the boolean {key!r}")


def _symbols(robot: Robot) -> str:
    """The names of a symbolic robot's symbols, for a message (their free symbols: nothing is evaluated)."""
    import sympy

    values = [robot.gravity] + [getattr(b, f.name) for b in robot.bodies for f in dataclasses.fields(Body)
                                if f.name not in ("name", "joint", "parent", "joint_type", "inertia_check")]
    names: set[str] = set()
    for value in values:
        for item in np.asarray(value, dtype=object).ravel():
            if isinstance(item, sympy.Basic):
                names |= {str(s) for s in item.free_symbols}
    shown = sorted(names)
    return ", ".join(shown[:8]) + (", ..." if len(shown) > 8 else "") if shown else "SymPy numbers"


def _checked_mimic(mimic: Any, bodies: tuple[Body, ...], name: str) -> tuple[Mimic, ...]:
    """The mimic rules as a tuple, each naming two joints of ``bodies``; a joint follows at most one, and
    follows a joint that is itself independent (ModelError naming the joint otherwise)."""
    rules = tuple(mimic)
    joints = {b.joint for b in bodies}
    following: set[str] = set()
    for rule in rules:
        if not isinstance(rule, Mimic):
            raise ModelError(f"robot '{name}': mimic holds {type(rule).__name__}, expected nedyn.Mimic")
        for joint in (rule.joint, rule.leader):
            if joint not in joints:
                raise ModelError(f"robot '{name}': mimic joint '{rule.joint}': no joint named '{joint}'")
        if rule.joint in following:
            raise ModelError(f"robot '{name}': mimic joint '{rule.joint}' is given two rules")
        following.add(rule.joint)
    for rule in rules:
        if rule.leader in following:
            raise ModelError(f"robot '{name}': mimic joint '{rule.joint}' follows '{rule.leader}', which itself "
                             "follows another joint; name the joint it follows in the end")
    return rules
