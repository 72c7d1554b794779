"""Loading robots from URDF, safely.

The XML is first read safely and its structure checked with line numbers
(:mod:`nedyn.model.urdf_xml`), then interpreted by ``yourdfpy``, a maintained URDF parser.
The tree is walked depth first from the root with each link's child joints in name order,
which is the order urdfdom, and therefore Pinocchio, gives the joints; every link and joint
must be reachable from the one root.  Fixed joints are merged into their parent body (the
merged link stays reachable as a named frame); continuous joints are revolute without limits.

Mimic joints (``<mimic joint="j" multiplier="k" offset="c"/>``) are loaded as independent joints
by default, as Pinocchio does, with a :class:`nedyn.ModelWarning` naming each; ``mimic="constrain"``
gives the constrained model (:class:`nedyn.Mimic`: the coordinates are the independent joints).

A link with zero mass contributes nothing, not even an inertia it declares (Pinocchio keeps such
an inertia): a :class:`nedyn.ModelWarning` names each such link.  So does a link whose own inertia
no rigid body has although the body it is merged into is physical.
"""

from __future__ import annotations

import io
import os
import warnings
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from nedyn.errors import ModelError, ModelWarning
from nedyn.model.body import Body, Frame, Mimic
from nedyn.model.robot import Robot
from nedyn.model.spatial import combine_rigid
from nedyn.model.urdf_xml import MOVING, check_xml
from nedyn.model.values import inertia_policy, inertia_problem

MIMIC = ("independent", "constrain")


def _read_source(path_or_xml):
    """Return (xml bytes, label for messages, directory of the file or None)."""
    if isinstance(path_or_xml, bytes):
        return path_or_xml, "<urdf string>", None
    text = os.fspath(path_or_xml)
    if text.lstrip().startswith("<"):
        return text.encode(), "<urdf string>", None
    try:
        with open(text, "rb") as fh:
            return fh.read(), text, os.path.dirname(os.path.abspath(text))
    except OSError as exc:
        raise ModelError(f"{text}: cannot read URDF file ({exc.strerror})") from exc


def _load_yourdfpy(data, label):
    """yourdfpy's robot description of checked XML (no meshes, no scene graph)."""
    import yourdfpy

    try:
        urdf = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, build_collision_scene_graph=False,
                                  load_meshes=False, load_collision_meshes=False)
    except (ValueError, TypeError, KeyError, AttributeError, IndexError) as exc:
        # the checks above leave little to fail here; what does is reported, not raised raw
        raise ModelError(f"{label}: not a URDF yourdfpy can read ({type(exc).__name__}: {exc})") from None
    return urdf.robot


def _pose(matrix):
    return np.eye(4) if matrix is None else np.asarray(matrix, dtype=float)


@dataclass
class _BodyDraft:
    """A body being assembled while the tree is walked (fixed children merged in)."""

    fields: dict[str, Any]
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    odd: list[tuple[str, str]] = field(default_factory=list)      # (link, the rule its own inertia breaks)

    def add_link(self, link, pose, where):
        """Merge ``link``'s inertial, whose link frame has ``pose`` in this body's frame (``where``: file:line)."""
        inertial = link.inertial
        inertia = None if inertial is None or inertial.inertia is None else np.asarray(inertial.inertia, dtype=float)
        if inertial is None or not inertial.mass:
            if inertia is not None and np.any(inertia != 0):
                warnings.warn(f"{where}: link '{link.name}': mass 0 with a nonzero inertia, which is left out "
                              "(nedyn: a body without mass has no inertia; Pinocchio keeps it)",
                              ModelWarning, stacklevel=4)
            return
        inertia = np.zeros((3, 3)) if inertia is None else inertia
        problem = inertia_problem(inertia) if np.all(np.isfinite(inertia)) else None
        if problem is not None:
            self.odd.append((link.name, problem))
        local = pose @ _pose(inertial.origin)
        rot = local[:3, :3]
        self.mass, self.com, self.inertia = combine_rigid(
            self.mass, self.com, self.inertia, float(inertial.mass), local[:3, 3], rot @ inertia @ rot.T)


def _float(value, default):
    """A URDF number yourdfpy kept (float or, for <dynamics>, the checked text), or ``default`` when absent."""
    return default if value is None else float(value)


def _joint_fields(joint, parent, pose, joint_dynamics):
    """Body fields for a moving joint whose frame has ``pose`` in the parent body's frame.

    A velocity or effort limit of 0 (URDF's way of leaving it out) means none."""
    limit = joint.limit
    bounded = joint.type != "continuous" and limit is not None
    dynamics = joint.dynamics if joint_dynamics else None
    velocity = _float(limit.velocity, 0.0) if limit is not None else 0.0
    effort = _float(limit.effort, 0.0) if limit is not None else 0.0
    return dict(
        name=joint.child, joint=joint.name, parent=parent, joint_type=MOVING[joint.type],
        axis=(1.0, 0.0, 0.0) if joint.axis is None else joint.axis,
        rotation=pose[:3, :3], translation=pose[:3, 3],
        lower=_float(limit.lower, -np.inf) if bounded else -np.inf,
        upper=_float(limit.upper, np.inf) if bounded else np.inf,
        velocity_limit=velocity if velocity != 0 else np.inf,
        effort_limit=effort if effort != 0 else np.inf,
        viscous=_float(dynamics.damping, 0.0) if dynamics else 0.0,
        coulomb=_float(dynamics.friction, 0.0) if dynamics else 0.0)


def from_urdf(path_or_xml: str | bytes | os.PathLike[str], name: str | None = None,
              gravity: ArrayLike = (0.0, 0.0, -9.81), inertia_check: str | None = None,
              joint_dynamics: bool = True, mimic: str | None = None) -> Robot:
    """A robot from a URDF file path or an XML string.

    Parameters
    ----------
    path_or_xml : str, bytes or path-like
        A file path, or the URDF text itself (anything starting with ``<``).
    name : str, optional
        Robot name (default: the URDF's).
    gravity : (3,)
        Gravity in base coordinates (m/s^2).
    inertia_check : {"error", "warn"} or None
        An inertia no rigid body can have (not positive semi-definite, or breaking the
        triangle inequality) is an error, or with ``"warn"`` a :class:`nedyn.ModelWarning`
        naming the body and rule, the values kept as given.  None (the default): ``"error"``
        (a URDF has no key of its own for it).
    joint_dynamics : bool
        True: a joint's ``<dynamics damping friction>`` become its viscous and Coulomb
        friction, which :func:`nedyn.inverse_dynamics` adds to the torque (Pinocchio's
        ``rnea`` leaves them out).  False: ``<dynamics>`` is ignored (a frictionless model,
        as Pinocchio's ``rnea`` computes).
    mimic : {"independent", "constrain"} or None
        Joints with ``<mimic>``: ``"independent"`` loads each as a degree of freedom of its own (as
        Pinocchio does by default; wrong for forward dynamics and simulation of a gripper whose
        fingers are geared together); ``"constrain"`` gives the constrained model, whose
        coordinates are the independent joints (``q_m = multiplier q_l + offset``; see
        :class:`nedyn.Mimic`).  None (the default): ``"independent"`` with a
        :class:`nedyn.ModelWarning` naming each mimic joint.

    Returns
    -------
    Robot
        Bodies in Pinocchio's joint order; every URDF link is a named frame.

    Raises
    ------
    ModelError
        Not XML, a DOCTYPE (and so any entity or external DTD) or an XInclude present,
        nesting deeper than 32 levels, a number that is not a plain finite number, an
        ``<inertia>`` without all six values, required elements missing, a link or joint
        name used twice, an unsupported joint type, a link with two parents, a loop, links
        not reachable from the root, a mimic joint following what is not a moving joint
        (with ``mimic="constrain"``), or non-physical inertial parameters; the message gives
        the file, line and element.  Meshes and other files a URDF names are never opened.
    """
    inertia_check = inertia_policy(inertia_check)
    if mimic is not None and mimic not in MIMIC:
        raise ModelError(f"mimic: expected 'independent' or 'constrain' (or None), got {mimic!r}")
    data, label, _ = _read_source(path_or_xml)
    lines, data = check_xml(data, label)
    model = _load_yourdfpy(data, label)
    links = {link.name: link for link in model.links}
    root, children = _tree(model, links, lines, label)
    drafts, frames = _walk(root, children, links, joint_dynamics, lines, label)
    bodies = [_body(draft, inertia_check, lines, label) for draft in drafts]
    if not bodies:
        raise ModelError(f"{label}: the robot has no moving joints")
    rules = _mimic_rules(model, bodies, mimic, lines, label)
    # Robot checks and converts gravity as given (its field is typed as what it stores)
    try:
        return Robot(bodies=tuple(bodies), gravity=cast(np.ndarray, gravity), name=name or model.name or "robot",
                     frames=tuple(frames), mimic=rules)
    except ModelError as exc:
        raise ModelError(f"{label}: {exc}") from None


def _tree(model: Any, links: dict[str, Any], lines: dict[Any, int], label: str) -> tuple[str, dict[str, list[Any]]]:
    """(the root link, {link: its child joints}); ModelError for a joint naming an undefined link, a link with
    two parents, other than one root, or links and joints the root does not reach (a loop beside the tree)."""
    children: dict[str, list[Any]] = {}             # link -> its child joints (yourdfpy's)
    parent_of: dict[str, Any] = {}                  # link -> the joint that reaches it
    for joint in model.joints:
        where = f"{label}:{lines.get(('joint', joint.name), '?')}"
        for end in (joint.parent, joint.child):
            if end not in links:
                raise ModelError(f"{where}: joint '{joint.name}' names link '{end}', which is not defined")
        if joint.child in parent_of:
            raise ModelError(f"{where}: link '{joint.child}' has two parent joints "
                             f"('{parent_of[joint.child].name}' and '{joint.name}'); URDF describes a tree")
        parent_of[joint.child] = joint
        children.setdefault(joint.parent, []).append(joint)
    roots = [ln for ln in links if ln not in parent_of]
    if len(roots) != 1:
        detail = "none (the joints form a loop)" if not roots else ", ".join(roots)
        raise ModelError(f"{label}: a URDF tree has exactly one root link; found {detail}")
    reached, todo = {roots[0]}, [roots[0]]
    while todo:
        for joint in children.get(todo.pop(), []):
            if joint.child not in reached:
                reached.add(joint.child)
                todo.append(joint.child)
    lost = [ln for ln in links if ln not in reached]
    if lost:
        joints = [j.name for j in model.joints if j.child not in reached]
        raise ModelError(f"{label}: links {', '.join(lost)} and joints {', '.join(joints)} are not reachable from "
                         f"the root link '{roots[0]}' (their joints form a loop); every link must hang from the root")
    return roots[0], children


def _walk(root: str, children: dict[str, list[Any]], links: dict[str, Any], joint_dynamics: bool,
          lines: dict[Any, int], label: str) -> tuple[list[_BodyDraft], list[Frame]]:
    """Body drafts (fixed links merged in) and a frame per link, walking the tree depth first from ``root``."""
    drafts: list[_BodyDraft] = []
    frames: list[Frame] = []
    # pre-order walk; each entry: (joint reaching the link or None, link, body it hangs from, pose there)
    stack = [(None, root, -1, np.eye(4))]
    while stack:
        joint, link_name, body, pose = stack.pop()
        if joint is not None and joint.type != "fixed":
            drafts.append(_BodyDraft(fields=_joint_fields(joint, body, pose, joint_dynamics)))
            body, pose = len(drafts) - 1, np.eye(4)
        frames.append(Frame(link_name, body, pose))
        if body >= 0:
            drafts[body].add_link(links[link_name], pose, f"{label}:{lines.get(('link', link_name), '?')}")
        # pushed in reverse, so that child joints are visited in name order
        for child in sorted(children.get(link_name, []), key=lambda j: j.name, reverse=True):
            stack.append((child, child.child, body, pose @ _pose(child.origin)))
    return drafts, frames


def _body(draft, inertia_check, lines, label):
    """The Body of a draft; a ModelWarning for each merged link whose own inertia no rigid body has when the
    merged body's inertia is physical (the link is kept, merged)."""
    line = lines.get(("joint", draft.fields["joint"]), "?")
    try:
        body = Body(mass=draft.mass, com=draft.com, inertia=draft.inertia, inertia_check=inertia_check,
                    **draft.fields)
    except ModelError as exc:
        raise ModelError(f"{label}:{line}: {exc}") from None
    if inertia_problem(body.inertia) is None:
        for link, problem in draft.odd:
            warnings.warn(f"{label}:{lines.get(('link', link), '?')}: link '{link}': its own {problem}; merged with "
                          f"the links fixed to it into body '{body.name}', whose inertia is physical: loaded",
                          ModelWarning, stacklevel=3)
    return body


def _mimic_rules(model, bodies, mode, lines, label):
    """The Mimic rules of the moving joints with <mimic> (``mode="constrain"``); otherwise none, with a
    ModelWarning naming each such joint unless ``mode`` is ``"independent"``."""
    moving = {b.joint for b in bodies}
    rules = []
    for joint in model.joints:
        if joint.mimic is None or joint.name not in moving:       # a fixed joint follows nothing
            continue
        where = f"{label}:{lines.get(('joint', joint.name), '?')}"
        leader, multiplier, offset = joint.mimic.joint, float(joint.mimic.multiplier), float(joint.mimic.offset)
        if mode != "constrain":
            if mode is None:
                warnings.warn(f"{where}: joint '{joint.name}' mimics '{leader}' (q = {multiplier:g} q_{leader} + "
                              f"{offset:g}) but is loaded as an independent joint, a degree of freedom of its own; "
                              "from_urdf(..., mimic='constrain') gives the constrained model "
                              "(mimic='independent': this one, without this warning)", ModelWarning, stacklevel=3)
            continue
        if leader not in moving:
            raise ModelError(f"{where}: joint '{joint.name}' mimics '{leader}', which is not a moving joint "
                             "of the robot")
        rules.append(Mimic(joint.name, leader, multiplier, offset))
    return tuple(rules)
