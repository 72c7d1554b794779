"""The XML of a URDF read safely and checked before a URDF parser sees it (:func:`nedyn.from_urdf`).

``defusedxml`` refuses entity expansion and external entities and gives syntax errors their line;
lxml (every network, DTD and entity feature off) gives each element's line; depth and XInclude
are refused; numbers must be plain and finite; the elements nedyn needs must be there.  A default
namespace on ``<robot>`` (``xmlns="..."``, which urdfdom ignores) is taken off its elements, so that
they read as URDF's.
"""

from __future__ import annotations

import re

import numpy as np

from nedyn.errors import ModelError

MOVING = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
_SUPPORTED = set(MOVING) | {"fixed"}

# Numeric attributes yourdfpy converts, anywhere in the tree: tag -> {attribute: allowed counts}.
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_NUMERIC = {
    "origin": {"xyz": (3,), "rpy": (3,)}, "axis": {"xyz": (3,)},
    "limit": {k: (1,) for k in ("lower", "upper", "effort", "velocity")},
    "dynamics": {"damping": (1,), "friction": (1,)}, "mass": {"value": (1,)},
    "inertia": {k: (1,) for k in _INERTIA_KEYS},
    "box": {"size": (3,)}, "cylinder": {"radius": (1,), "length": (1,)}, "capsule": {"radius": (1,), "length": (1,)},
    "sphere": {"radius": (1,)}, "mesh": {"scale": (1, 3)}, "color": {"rgba": (4,)},
    "mimic": {"multiplier": (1,), "offset": (1,)}, "calibration": {"rising": (1,), "falling": (1,)},
    "safety_controller": {k: (1,) for k in ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity")},
}
# A plain decimal or exponent number: no "nan", "inf", "1_000", hex or surrounding text.
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
MAX_DEPTH = 32        # URDF needs about five levels; deeper nesting is refused, not parsed
XINCLUDE = "http://www.w3.org/2001/XInclude"
NEWLINE = bytes([10])


def _parse_safely(data, label):
    """The lxml root of ``data``: no DOCTYPE (so no entities, no external DTD), no XInclude, bounded depth."""
    import defusedxml
    import defusedxml.ElementTree as SafeET
    from lxml import etree

    try:
        SafeET.fromstring(data, forbid_dtd=True, forbid_entities=True, forbid_external=True)
    except SafeET.ParseError as exc:
        line, col = exc.position
        reason = exc.msg if hasattr(exc, "msg") else exc
        raise ModelError(f"{label}:{line}:{col}: not well-formed XML ({reason})") from None
    except defusedxml.DefusedXmlException as exc:
        at = data.find(b"<!DOCTYPE")
        line = f":{data.count(NEWLINE, 0, at) + 1}" if at >= 0 else ""
        raise ModelError(f"{label}{line}: refused: the XML declares a DOCTYPE, entities or external references "
                         f"({type(exc).__name__}); URDF files need none") from None
    # lxml, with every network, DTD and entity feature off, only to learn the line of each element
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        if "depth" in str(exc.msg).lower():          # libxml2 stops at 256 levels, before our own check can
            raise ModelError(f"{label}:{exc.lineno}: elements are nested more than 256 deep "
                             f"(at most {MAX_DEPTH}; URDF needs about five)") from None
        raise ModelError(f"{label}:{exc.lineno}: not a URDF lxml can read ({exc.msg})") from None
    stack = [(root, 1)]
    while stack:
        el, depth = stack.pop()
        if isinstance(el.tag, str) and etree.QName(el).namespace == XINCLUDE:
            raise ModelError(f"{label}:{el.sourceline}: refused: <{etree.QName(el).localname}> is an XInclude; "
                             "URDF files include nothing")
        if depth > MAX_DEPTH:
            raise ModelError(f"{label}:{el.sourceline}: element <{el.tag}> is nested {depth} deep "
                             f"(at most {MAX_DEPTH}; URDF needs about five)")
        stack.extend((child, depth + 1) for child in el)
    return root


def _check_numbers(root, label):
    """Every numeric attribute is plain, finite numbers, so no later conversion fails; <inertia> has all six."""
    for el in root.iter(*_NUMERIC):
        where = f"{label}:{el.sourceline}: <{el.tag}>"
        if el.tag == "inertia":
            missing = [k for k in _INERTIA_KEYS if el.get(k) is None]
            if missing:
                raise ModelError(f"{where} lacks {', '.join(missing)}: all six of {' '.join(_INERTIA_KEYS)} "
                                 "are required (kg m^2)")
        for attr, counts in _NUMERIC[el.tag].items():
            text = el.get(attr)
            if text is None:
                continue
            parts = text.split()
            if len(parts) not in counts or not all(_NUMBER.fullmatch(p) for p in parts):
                need = " or ".join(str(c) for c in counts)
                raise ModelError(f"{where} {attr}={text[:60]!r}: expected {need} plain number{'s' * (need != '1')}")
            if not all(np.isfinite(float(p)) for p in parts):
                raise ModelError(f"{where} {attr}={text[:60]!r}: numbers must be finite")


def check_xml(data, label):
    """Parse safely and check the elements nedyn needs; return ({(tag, name): line} for joints and links, the XML
    for the URDF parser: ``data``, or ``data`` without a default namespace)."""
    from lxml import etree

    root = _parse_safely(data, label)
    namespace = etree.QName(root).namespace
    if namespace is not None:       # <robot xmlns="...">: its elements are URDF's, under their own names
        for el in root.iter():
            if isinstance(el.tag, str) and etree.QName(el).namespace == namespace:
                el.tag = etree.QName(el).localname
        etree.cleanup_namespaces(root)
        data = etree.tostring(root)
    if etree.QName(root).localname != "robot":
        raise ModelError(f"{label}:{root.sourceline}: the root element is <{root.tag}>, expected <robot>")
    _check_numbers(root, label)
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
        if (tag, name) in lines:
            raise ModelError(f"{label}:{el.sourceline}: <{tag}> name '{name}' is used twice "
                             f"(first at line {lines[(tag, name)]})")
        lines[(tag, name)] = el.sourceline
        if tag == "joint":
            _check_joint(el, name, label)
        elif tag == "link":
            inertial = el.find("inertial")
            if inertial is not None and (inertial.find("mass") is None or inertial.find("mass").get("value") is None):
                raise ModelError(f"{label}:{inertial.sourceline}: link '{name}': <inertial> without <mass value=...>")
    if not any(tag == "link" for tag, _ in lines):
        raise ModelError(f"{label}:{root.sourceline}: the robot has no <link>")
    return lines, data


def _check_joint(el, name, label):
    for child in ("parent", "child"):
        sub = el.find(child)
        if sub is None or not sub.get("link"):
            raise ModelError(f"{label}:{el.sourceline}: joint '{name}' has no <{child} link=...>")
    mimic = el.find("mimic")
    if mimic is not None and not mimic.get("joint"):
        raise ModelError(f"{label}:{mimic.sourceline}: joint '{name}': <mimic> without joint=... "
                         "(the joint it follows)")
    jtype = el.get("type")
    if jtype is None:
        raise ModelError(f"{label}:{el.sourceline}: joint '{name}' has no type attribute")
    if jtype not in _SUPPORTED:
        raise ModelError(f"{label}:{el.sourceline}: joint '{name}': joint type '{jtype}' is not supported"
                         " (nedyn models fixed-base trees of revolute, continuous, prismatic and fixed joints)")
