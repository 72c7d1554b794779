"""Robots from files and short names: DH table files (TOML or YAML) and the CLI's ROBOT argument.

A DH table file (see ``examples/puma560.toml``)::

    name = "puma560"
    convention = "standard"          # or "modified"
    gravity = [0, 0, -9.81]
    [[links]]
    a = 0.0                          # m
    alpha = 1.5708                   # rad
    d = 0.0                          # m
    offset = 0.0                     # rad (revolute) or m (prismatic)
    kind = "revolute"                # or "prismatic"
    mass = 0.0                       # kg
    com = [0, 0, 0]                  # m, in the link's DH frame
    inertia = [0, 0.35, 0, 0, 0, 0]  # Ixx Iyy Izz Ixy Ixz Iyz about the centre of mass (or a 3x3 list)
    qlim = [-2.79, 2.79]             # optional

The YAML form has the same keys.  Numbers are numbers: a boolean (``true``) or a number in
quotes (``"2"``) where a number belongs is an error naming the file, the key and the rule, and so
is a non-finite gravity or a list of the wrong length.  A value written as text names symbols:
``a = "l1"``, ``mass = "m1"``, ``com = ["-l1/2", 0, 0]`` give a symbolic robot for ``nedyn eom``
(``examples/planar_3r_symbolic.toml``), parsed by the safe expression parser only.  ``degrees = true``
at the top gives alpha, offset and qlim of revolute joints (theta of prismatic ones) in degrees.
An unknown key is an error naming the file, the key and the nearest known key.
YAML is read with YAML 1.2's core schema for numbers and booleans (``1e-3`` is a number, ``yes``
text), and the forms YAML 1.1 reads as other numbers than 1.2 (``1:30`` base 60, ``010`` octal,
``0b1``, ``1_000``) are refused with their line; a key given twice in one mapping is refused, as TOML
does.  YAML aliases (``*name``) are refused: a few hundred bytes of nested aliases would expand to
millions of elements.  ``links[i]`` in messages counts from 0, whichever check speaks.  A top-level
``inertia_check = "warn"`` loads inertias no rigid body can have, as some published tables give them,
with a :class:`nedyn.ModelWarning` per body (``from_dh_file(path, inertia_check=)`` overrides it).
"""

from __future__ import annotations

import functools
import os
import re
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from nedyn.checks import did_you_mean
from nedyn.errors import ModelError
from nedyn.model.builders import DHLink, from_dh
from nedyn.model.spatial import is_symbolic
from nedyn.model.values import PLAIN_NUMBER, inertia_policy
from nedyn.model.values import array as _array
from nedyn.model.values import scalar as _scalar

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

_LINK_KEYS = {"a", "alpha", "d", "offset", "kind", "mass", "com", "inertia", "theta", "qlim",
              "viscous", "coulomb", "armature", "name"}
_NUMBER_KEYS = ("a", "alpha", "d", "offset", "mass", "theta", "viscous", "coulomb", "armature")
_TOP_KEYS = {"name", "convention", "gravity", "links", "tool", "inertia_check", "degrees"}


def _inertia_matrix(value, where):
    rule = "inertia must be 6 numbers (Ixx Iyy Izz Ixy Ixz Iyz) or a 3x3 list"
    six = isinstance(value, list) and len(value) == 6
    arr = _array(value, (6,) if six else (3, 3), f"{where}: {rule}")
    if six:
        ixx, iyy, izz, ixy, ixz, iyz = arr
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return arr


def _link_fields(entry, where):
    """DHLink keyword arguments of one table entry, every value checked (ModelError naming the key)."""
    fields = dict(entry)
    for key in _NUMBER_KEYS:
        if key in fields:
            fields[key] = _scalar(fields[key], f"{where}: {key}")
    for key in ("kind", "name"):
        if key in fields and not isinstance(fields[key], str):
            raise ModelError(f"{where}: {key}: expected a string, got {type(fields[key]).__name__}")
    if "inertia" in fields:
        fields["inertia"] = _inertia_matrix(fields["inertia"], where)
    if "com" in fields:
        fields["com"] = tuple(_array(fields["com"], (3,), f"{where}: com (3 numbers, m)"))
    if "qlim" in fields:
        fields["qlim"] = tuple(_array(fields["qlim"], (2,), f"{where}: qlim (2 numbers, lower and upper)"))
    return fields


# YAML 1.2's core schema for plain scalars (PyYAML resolves YAML 1.1's: 1:30 is 90, 010 is 8, 1e-3 text)
_CORE = (("bool", r"true|True|TRUE|false|False|FALSE", "tTfF"),
         ("int", r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+", "-+0123456789"),
         ("float", r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?|[-+]?\.(inf|Inf|INF)|\.(nan|NaN|NAN)",
          "-+.0123456789"),
         ("null", r"~|null|Null|NULL|", "~nN"))
# numbers only in YAML 1.1 (base 60, binary, underscores, a leading zero): refused, as 1.1 and 1.2 differ on them
_YAML11_NUMBER = r"[-+]?(0[0-9]+|0b[01_]+|[0-9][0-9_]*(:[0-5]?[0-9])+(\.[0-9_]*)?|[0-9][0-9_]*_[0-9_.]*)"


@functools.cache
def _no_alias_loader() -> type:
    """YAML's safe loader without aliases (``*name`` is refused where it is read, before anything expands),
    with YAML 1.2's core schema for numbers and booleans and no duplicate keys."""
    import yaml

    class NoAliasLoader(yaml.SafeLoader):
        yaml_implicit_resolvers: ClassVar[dict[str, list[tuple[str, re.Pattern[str]]]]] = {
            key: [(tag, regexp) for tag, regexp in resolvers
                  if tag.rsplit(":", 1)[1] not in ("bool", "int", "float", "null", "timestamp")]
            for key, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}

        def fetch_alias(self):
            raise yaml.MarkedYAMLError(problem="aliases (*name) are not allowed in a robot file",
                                       problem_mark=self.get_mark())

        def construct_mapping(self, node, deep=False):
            first = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if isinstance(key, (list, dict)):     # YAML's complex keys ("? [a, b]"): no field is named so
                    raise yaml.MarkedYAMLError(problem="a key must be a name, not a sequence or mapping",
                                               problem_mark=key_node.start_mark)
                if isinstance(key, str) and key in first:
                    raise yaml.MarkedYAMLError(problem=f"key '{key}' appears twice in one mapping (first at line "
                                               f"{first[key]})", problem_mark=key_node.start_mark)
                first.setdefault(key, key_node.start_mark.line + 1)
            return super().construct_mapping(node, deep)

    NoAliasLoader.add_implicit_resolver("tag:nedyn,2024:yaml11-number", re.compile(f"^(?:{_YAML11_NUMBER})$"),
                                        list("-+0123456789"))
    for name, pattern, first in _CORE:
        NoAliasLoader.add_implicit_resolver(f"tag:yaml.org,2002:{name}", re.compile(f"^(?:{pattern})$"), list(first))
    NoAliasLoader.add_constructor("tag:nedyn,2024:yaml11-number", _yaml11_number)
    NoAliasLoader.add_constructor("tag:yaml.org,2002:int", _core_int)
    NoAliasLoader.add_constructor("tag:yaml.org,2002:float", _core_float)
    return NoAliasLoader


def _yaml11_number(loader, node):
    """Refuse a scalar that YAML 1.1 and 1.2 read differently, saying how each reads it."""
    import yaml

    text = loader.construct_scalar(node)
    digits, sign = text.lstrip("+-"), "-" if text.startswith("-") else ""
    if ":" in digits:
        value = sum(float(part) * 60 ** k for k, part in enumerate(reversed(digits.replace("_", "").split(":"))))
        reading = f"a base-60 number in YAML 1.1 ({sign}{value:g}) and text in YAML 1.2"
    elif digits.startswith("0b"):
        reading = "a binary number in YAML 1.1 and text in YAML 1.2"
    elif "_" in digits:
        reading = "a number with its digits grouped by '_' in YAML 1.1 and text in YAML 1.2"
    else:
        octal = f"octal in YAML 1.1 ({sign}{int(digits, 8)})" if set(digits) <= set("01234567") else "text in YAML 1.1"
        reading = f"{octal} and {sign}{int(digits)} in YAML 1.2"
    raise yaml.MarkedYAMLError(problem=f"{text} is {reading}; write the number as plain decimal",
                               problem_mark=node.start_mark)


def _core_int(loader, node):
    text = loader.construct_scalar(node)
    base = {"0o": 8, "0x": 16}.get(text[:2], 10)
    return int(text if base == 10 else text[2:], base)


def _core_float(loader, node):
    text = loader.construct_scalar(node).lower()
    special = {".inf": float("inf"), "+.inf": float("inf"), "-.inf": float("-inf"), ".nan": float("nan")}
    return special[text] if text in special else float(text)


def _load_table(path):
    ext = os.path.splitext(path)[1].lower()
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise ModelError(f"{path}: cannot read ({exc.strerror})") from None
    if ext == ".toml":
        import tomllib
        try:
            return tomllib.loads(raw.decode("utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ModelError(f"{path}: not valid TOML ({exc})") from None
    import yaml

    try:
        doc = yaml.load(raw, Loader=_no_alias_loader())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        raise ModelError(f"{path}{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    if not isinstance(doc, dict):
        raise ModelError(f"{path}: expected a mapping with a 'links' list at the top")
    return doc


_SYMBOLIC_KEYS = ("a", "alpha", "d", "offset", "theta", "mass", "com", "inertia", "viscous", "coulomb", "armature",
                  "gravity")
_JOINT_SYMBOL = re.compile(r"^(theta|thetadot|thetaddot|q|qd|qdd)_?\d+$")


def symbolic_fields(fields, where):
    """A link's values given as text (``a = "l1"``, ``mass = "m1"``, ``com = ["-l1/2", 0, 0]``) as SymPy
    expressions, parsed by :func:`nedyn.expressions.parse_expression`; every name in them becomes a
    real symbol of that name.  A string holding a plain number is refused: numbers are written without
    quotes.  Returns (the fields, whether any value was symbolic)."""
    found = []

    def one(key, value):
        if isinstance(value, list):
            return [one(key, v) for v in value]
        if not isinstance(value, str):
            return value
        if PLAIN_NUMBER.match(value.strip()):
            raise ModelError(f"{where}: {key} = {value!r} is a number in quotes; write numbers without quotes "
                             f"({key} = {value.strip()}), text only for symbols such as \"l1\"")
        import sympy

        from nedyn.expressions import CONSTANTS, FUNCTIONS, parse_expression

        names = set(re.findall(r"[A-Za-z_]\w*", value)) - set(FUNCTIONS) - set(CONSTANTS)
        reserved = sorted(n for n in names if _JOINT_SYMBOL.match(n))
        if reserved:
            raise ModelError(f"{where}: {key}: the name {reserved[0]!r} is kept for the joint variables")
        try:
            expr = parse_expression(value, {n: sympy.Symbol(n, real=True) for n in names}, f"{where}: {key}")
        except ValueError as exc:
            raise ModelError(str(exc)) from None
        found.append(expr)
        return expr

    out = {k: (one(k, v) if k in _SYMBOLIC_KEYS else v) for k, v in fields.items()}
    return out, bool(found)


def _radians(fields, exact):
    """The link's angles from degrees: alpha, and offset, theta and qlim where they are angles."""
    import math

    revolute = fields.get("kind", "revolute") == "revolute"
    keys = ["alpha"] + (["offset", "qlim"] if revolute else ["theta"])

    def convert(v):
        if isinstance(v, (list, tuple)):
            return [convert(x) for x in v]
        if exact or not isinstance(v, (int, float)):
            import sympy

            number = sympy.Rational(repr(v)) if isinstance(v, (int, float)) else v
            return number * sympy.pi / 180
        return math.radians(v)

    return {k: (convert(v) if k in keys else v) for k, v in fields.items()}


def _top_fields(doc, path, inertia_check):
    """from_dh's keyword arguments from the top level of a table file, checked (gravity may name symbols)."""
    unknown_top = set(doc) - _TOP_KEYS
    if unknown_top:
        key = sorted(unknown_top, key=str)[0]
        raise ModelError(f"{path}: unknown key '{key}' at the top level ({did_you_mean(key, sorted(_TOP_KEYS))}"
                         f"known: {', '.join(sorted(_TOP_KEYS))})")
    for key in ("name", "convention", "inertia_check"):
        if key in doc and not isinstance(doc[key], str):
            raise ModelError(f"{path}: {key}: expected a string, got {type(doc[key]).__name__}")
    check = inertia_policy(inertia_check, doc.get("inertia_check"), f"{path}: inertia_check")
    gravity = symbolic_fields({"gravity": doc.get("gravity", [0.0, 0.0, -9.81])}, f"{path}")[0]["gravity"]
    gravity = _array(gravity, (3,), f"{path}: gravity (3 numbers, m/s^2)")
    if not is_symbolic(gravity) and not np.all(np.isfinite(gravity)):
        raise ModelError(f"{path}: gravity: must be finite, got {gravity}")
    tool = doc.get("tool")
    return dict(convention=doc.get("convention", "standard"), gravity=gravity, name=doc.get("name", "dh_robot"),
                tool=None if tool is None else _array(tool, (4, 4), f"{path}: tool (a 4x4 list)"),
                inertia_check=check)


def _degrees(doc, path, degrees):
    """True when the table's angles are in degrees (the file's ``degrees`` key, or the caller's)."""
    declared = doc.get("degrees", False)
    if not isinstance(declared, bool):
        raise ModelError(f"{path}: degrees: expected true or false, got {declared!r}")
    if degrees is not None and not isinstance(degrees, (bool, np.bool_)):
        raise ModelError(f"{path}: degrees=: expected True, False or None, got {degrees!r}")
    if degrees is not None and "degrees" in doc and bool(degrees) != declared:
        raise ModelError(f"{path}: the file says degrees = {str(declared).lower()} but degrees={bool(degrees)} "
                         "was asked for")
    return declared if degrees is None else bool(degrees)


def from_dh_file(path: str | os.PathLike[str], inertia_check: str | None = None,
                 degrees: bool | None = None) -> Robot:
    """A robot from a DH table file (``.toml``, ``.yaml`` or ``.yml``); see the module docstring.

    ``inertia_check`` (``"error"`` or ``"warn"``, see :func:`nedyn.from_dh`) overrides the file's
    own ``inertia_check`` key; by default (None) the file's, else ``"error"``.  ``degrees``: True
    when alpha, the revolute joints' offset and limits and the prismatic joints' theta are in
    degrees; default (None): the file's ``degrees`` key, else radians.  Values given as text name
    symbols (``a = "l1"``) and give a symbolic robot for :mod:`nedyn.symbolic`, built in exact
    arithmetic.
    """
    doc = _load_table(path)
    links = doc.get("links")
    if not isinstance(links, list) or not links:
        raise ModelError(f"{path}: needs a non-empty 'links' list")
    top = _top_fields(doc, path, inertia_check)
    degrees = _degrees(doc, path, degrees)
    table = []
    for i, entry in enumerate(links):        # links[i] counts from 0, as from_dh's messages do
        where = f"{path}: links[{i}]"
        if not isinstance(entry, dict):
            raise ModelError(f"{where}: expected a table of DH parameters")
        unknown = set(entry) - _LINK_KEYS
        if unknown:
            key = sorted(unknown, key=str)[0]
            raise ModelError(f"{where}: unknown key '{key}' ({did_you_mean(key, sorted(_LINK_KEYS))}"
                             f"known: {', '.join(sorted(_LINK_KEYS))})")
        fields, symbolic = symbolic_fields(dict(entry), where)
        fields = _link_fields(fields, where)                    # checked, then converted
        table.append(DHLink(**(_radians(fields, symbolic) if degrees else fields)))
    try:
        return from_dh(table, **top)
    except ModelError as exc:
        raise ModelError(f"{path}: {exc}") from None
