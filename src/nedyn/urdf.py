"""Loading robots from URDF, safely.

The XML is first read by ``defusedxml`` (entity expansion and external entities are
refused, and syntax errors carry their line), its structure checked with line numbers,
then interpreted by ``yourdfpy``, a maintained URDF parser.  The tree is walked depth
first from the root with each link's child joints in name order, which is the order
urdfdom, and therefore Pinocchio, gives the joints.  Fixed joints are merged into their
parent body (the merged link stays reachable as a named frame); continuous joints are
revolute without limits; mimic joints are loaded as independent joints.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass, field

import numpy as np

from .errors import ModelError
from .model import Body, Frame, Robot
from .spatial import combine_rigid

_MOVING = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
_SUPPORTED = set(_MOVING) | {"fixed"}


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


def _check_xml(data, label):
    """Parse with defusedxml (safe) and check the elements nedyn needs; return {name: line} for joints and links."""
    import defusedxml
    import defusedxml.ElementTree as SafeET
    from lxml import etree

    try:
        SafeET.fromstring(data, forbid_dtd=False, forbid_entities=True, forbid_external=True)
    except SafeET.ParseError as exc:
        line, col = exc.position
        raise ModelError(f"{label}:{line}:{col}: not well-formed XML ({exc.msg if hasattr(exc, 'msg') else exc})") from None
    except defusedxml.DefusedXmlException as exc:
        raise ModelError(f"{label}: refused: the XML declares entities or external references ({type(exc).__name__});"
                         " URDF files need neither") from None
    # lxml, with every network and entity feature off, only to learn the line of each element
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
    root = etree.fromstring(data, parser=parser)
    if etree.QName(root).localname != "robot":
        raise ModelError(f"{label}:{root.sourceline}: the root element is <{root.tag}>, expected <robot>")
    lines = {}
    for el in root:
        if not isinstance(el.tag, str):
            continue
        tag = etree.QName(el).localname
        if tag not in ("link", "joint"):
            continue
        name = el.get("name")
        if not name:
            raise ModelError(f"{label}:{el.sourceline}: <{tag}> without a name attribute")
        lines[(tag, name)] = el.sourceline
        if tag == "joint":
            for child in ("parent", "child"):
                sub = el.find(child)
                if sub is None or not sub.get("link"):
                    raise ModelError(f"{label}:{el.sourceline}: joint '{name}' has no <{child} link=...>")
            jtype = el.get("type")
            if jtype is None:
                raise ModelError(f"{label}:{el.sourceline}: joint '{name}' has no type attribute")
            if jtype not in _SUPPORTED:
                raise ModelError(f"{label}:{el.sourceline}: joint '{name}': joint type '{jtype}' is not supported"
                                 " (nedyn models fixed-base trees of revolute, continuous, prismatic and fixed joints)")
        if tag == "link":
            inertial = el.find("inertial")
            if inertial is not None and (inertial.find("mass") is None or inertial.find("mass").get("value") is None):
                raise ModelError(f"{label}:{inertial.sourceline}: link '{name}': <inertial> without <mass value=...>")
    if not any(tag == "link" for tag, _ in lines):
        raise ModelError(f"{label}:{root.sourceline}: the robot has no <link>")
    return lines


def _pose(matrix):
    return np.eye(4) if matrix is None else np.asarray(matrix, dtype=float)


@dataclass
class _BodyDraft:
    """A body being assembled while the tree is walked (fixed children merged in)."""

    fields: dict
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def add_link(self, link, pose):
        """Merge ``link``'s inertial, whose link frame has ``pose`` in this body's frame."""
        inertial = link.inertial
        if inertial is None or not inertial.mass:
            return
        local = pose @ _pose(inertial.origin)
        rot = local[:3, :3]
        inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, dtype=float)
        self.mass, self.com, self.inertia = combine_rigid(
            self.mass, self.com, self.inertia, float(inertial.mass), local[:3, 3], rot @ inertia @ rot.T)


def _joint_fields(joint, parent, pose):
    """Body fields for a moving joint whose frame has ``pose`` in the parent body's frame."""
    limit = joint.limit
    bounded = joint.type != "continuous" and limit is not None
    dynamics = joint.dynamics
    return dict(
        name=joint.child, joint=joint.name, parent=parent, joint_type=_MOVING[joint.type],
        axis=(1.0, 0.0, 0.0) if joint.axis is None else joint.axis,
        rotation=pose[:3, :3], translation=pose[:3, 3],
        lower=limit.lower if bounded and limit.lower is not None else -np.inf,
        upper=limit.upper if bounded and limit.upper is not None else np.inf,
        velocity_limit=limit.velocity if limit is not None and limit.velocity else np.inf,
        effort_limit=limit.effort if limit is not None and limit.effort else np.inf,
        viscous=(dynamics.damping or 0.0) if dynamics else 0.0,
        coulomb=(dynamics.friction or 0.0) if dynamics else 0.0)


def from_urdf(path_or_xml, name=None, gravity=(0.0, 0.0, -9.81)):
    """A robot from a URDF file path or an XML string.

    Parameters
    ----------
    path_or_xml : str, bytes or path-like
        A file path, or the URDF text itself (anything starting with ``<``).
    name : str, optional
        Robot name (default: the URDF's).
    gravity : (3,)
        Gravity in base coordinates (m/s^2).

    Returns
    -------
    Robot
        Bodies in Pinocchio's joint order; every URDF link is a named frame.

    Raises
    ------
    ModelError
        Not XML, entities or external references present, required elements missing,
        an unsupported joint type, a link with two parents or a loop, or non-physical
        inertial parameters; the message gives the file and line.
    """
    import yourdfpy

    data, label, _ = _read_source(path_or_xml)
    lines = _check_xml(data, label)
    urdf = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, build_collision_scene_graph=False,
                              load_meshes=False, load_collision_meshes=False)
    model = urdf.robot
    links = {link.name: link for link in model.links}
    children, parent_of = {}, {}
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

    drafts, frames = [], []
    # pre-order walk; each entry: (joint reaching the link or None, link, body it hangs from, pose there)
    stack = [(None, roots[0], -1, np.eye(4))]
    while stack:
        joint, link_name, body, pose = stack.pop()
        if joint is not None and joint.type != "fixed":
            drafts.append(_BodyDraft(fields=_joint_fields(joint, body, pose)))
            body, pose = len(drafts) - 1, np.eye(4)
        frames.append(Frame(link_name, body, pose))
        if body >= 0:
            drafts[body].add_link(links[link_name], pose)
        # pushed in reverse, so that child joints are visited in name order
        for child in sorted(children.get(link_name, []), key=lambda j: j.name, reverse=True):
            stack.append((child, child.child, body, pose @ _pose(child.origin)))
    bodies = []
    for draft in drafts:
        line = lines.get(("joint", draft.fields["joint"]), "?")
        try:
            bodies.append(Body(mass=draft.mass, com=draft.com, inertia=draft.inertia, **draft.fields))
        except ModelError as exc:
            raise ModelError(f"{label}:{line}: {exc}") from None
    if not bodies:
        raise ModelError(f"{label}: the robot has no moving joints")
    return Robot(bodies=tuple(bodies), gravity=gravity, name=name or model.name or "robot", frames=tuple(frames))
