"""Load data as controllers' text, and back: the writers and readers of :mod:`nedyn.identification.load_data`.

Numbers are written in plain decimal notation, never with an exponent (``7.365826E-06`` is not
a number every controller language reads), at fixed resolutions: mass to 0.1 g, lengths to
0.001 mm (0.000001 m), angles to 0.001 degrees, quaternion components to 0.000001, inertia to
1e-7 kg m^2 (:data:`PLACES`).  Reading is liberal where writing is strict: exponents are
accepted, comments (``;`` KRL, ``!`` RAPID, ``#`` URScript and nedyn, ``<!-- -->`` XML) ignored,
and a text that does not parse is a :class:`nedyn.ModelError` naming its line and field.

Each reader returns ``(fields, note)``: the vendor's fields in its own names and units (as
:func:`nedyn.identification.load_data.load_data` makes them), and what the text left implicit
(an ABB ``tooldata``'s ``tload`` is in the wrist frame; URScript without an inertia means a zero
one), else "".  The vendor whose syntax a text is in is ``detect``'s answer, and the frame
named in nedyn's own comment line (``payload from nedyn in frame 'tool0'``) ``frame_of``'s.
"""

from __future__ import annotations

import re
from typing import Any

from nedyn.errors import ModelError

# decimal places written per kind of field (see the module docstring)
PLACES = {"mass": 4, "mm": 3, "m": 6, "deg": 3, "quaternion": 6, "inertia": 7, "rad": 6}
NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NUMBER = re.compile(NUMBER + r"$")
_FRAME = re.compile(r"payload from nedyn in frame '([^']+)'")
KUKA_FIELDS = (("M", "mass"), ("X", "mm"), ("Y", "mm"), ("Z", "mm"), ("A", "deg"), ("B", "deg"), ("C", "deg"),
               ("JX", "inertia"), ("JY", "inertia"), ("JZ", "inertia"))


def decimal(x: float, places: int) -> str:
    """``x`` rounded to ``places`` decimals in plain notation, trailing zeros dropped, no '-0'."""
    text = f"{float(x):.{places}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _list(values, kind, separator=","):
    return "[" + separator.join(decimal(v, PLACES[kind]) for v in values) + "]"


# --- writers ---------------------------------------------------------------------------------------
def kuka_text(f: dict[str, Any], comment: str) -> str:
    cm = ",".join(f"{k} {decimal(f[k], PLACES[kind])}" for k, kind in KUKA_FIELDS[1:7])
    j = ",".join(f"{k[1]} {decimal(f[k], PLACES[kind])}" for k, kind in KUKA_FIELDS[7:])
    return (f"; {comment}: M kg; CM X Y Z mm, A B C deg (principal axes, Z-Y'-X''); J kg m^2 about them\n"
            f"; use the tool's number as the index\n"
            f"LOAD_DATA[1]={{M {decimal(f['M'], PLACES['mass'])},CM {{{cm}}},J {{{j}}}}}\n")


def abb_text(f: dict[str, Any], comment: str) -> str:
    moments = ",".join(decimal(f[k], PLACES["inertia"]) for k in ("ix", "iy", "iz"))
    return (f"! {comment}: mass kg, cog mm, aom principal axes (q1..q4), ix iy iz kg m^2 about them\n"
            f"PERS loaddata load_nedyn := [{decimal(f['mass'], PLACES['mass'])},{_list(f['cog'], 'mm')},"
            f"{_list(f['aom'], 'quaternion')},{moments}];\n")


def ur_text(f: dict[str, Any], comment: str) -> str:
    mass, cog = decimal(f["mass"], PLACES["mass"]), _list(f["cog"], "m", ", ")
    return (f"# {comment}: mass kg, cog m, inertia [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] kg m^2 about the cog, "
            "tool flange axes\n"
            f"set_target_payload({mass}, {cog}, {_list(f['inertia'], 'inertia', ', ')})\n"
            f"# software without set_target_payload: set_payload({mass}, {cog})\n")


URDF_INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def urdf_text(f: dict[str, Any], comment: str) -> str:
    xyz = " ".join(decimal(x, PLACES["m"]) for x in f["xyz"])
    rpy = " ".join(decimal(x, PLACES["rad"]) for x in f["rpy"])
    inertia = " ".join(f'{k}="{decimal(f[k], PLACES["inertia"])}"' for k in URDF_INERTIA)
    return (f"<!-- {comment} -->\n<inertial>\n  <origin xyz=\"{xyz}\" rpy=\"{rpy}\"/>\n"
            f"  <mass value=\"{decimal(f['mass'], PLACES['mass'])}\"/>\n  <inertia {inertia}/>\n</inertial>\n")


def nedyn_text(f: dict[str, Any], comment: str) -> str:
    spec = (f"m={decimal(f['m'], PLACES['mass'])},com={','.join(decimal(x, PLACES['m']) for x in f['com'])},"
            f"inertia={','.join(decimal(x, PLACES['inertia']) for x in f['inertia'])}"
            + (f",frame={f['frame']}" if f.get("frame") not in (None, "") else ""))
    return f"# {comment}; nedyn control --model-payload @FILE\n{spec}\n"


WRITERS = dict(kuka=kuka_text, abb=abb_text, ur=ur_text, urdf=urdf_text, nedyn=nedyn_text)


# --- readers ---------------------------------------------------------------------------------------
class _Text:
    """The text with one vendor's comments blanked out (offsets kept, so errors can name lines)."""

    def __init__(self, text: str, comment: str, source: str, what: str):
        self.raw, self.source, self.what = text, source, what
        pattern = {";": r";[^\n]*", "!": r"![^\n]*", "#": r"#[^\n]*", "xml": r"<!--.*?-->"}[comment]
        self.text = re.sub(pattern, lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)

    def line(self, offset: int) -> int:
        return self.raw.count("\n", 0, max(offset, 0)) + 1

    def error(self, offset: int, message: str) -> ModelError:
        return ModelError(f"{self.source}:{self.line(offset)}: {self.what}: {message}")

    def number(self, token: str, offset: int, field: str, allow_negative: bool = True) -> float:
        token = token.strip()
        if not _NUMBER.match(token):
            raise self.error(offset, f"field {field}: expected a plain number, got {token!r}")
        value = float(token)
        if not allow_negative and value < 0:
            raise self.error(offset, f"field {field}: must not be negative, got {token}")
        return value


def frame_of(text: str) -> str | None:
    """The frame nedyn's own comment names (``payload from nedyn in frame 'tool0'``), or None."""
    match = _FRAME.search(text)
    return match.group(1) if match else None


def _krl_struct(t: _Text, start: int) -> tuple[dict[str, Any], int]:
    """KRL ``{NAME value, NAME {...}}`` at ``start`` -> ({NAME: (value text, offset) or dict}, end offset)."""
    out: dict[str, Any] = {}
    pos = start + 1
    while True:
        m = re.compile(r"\s*([A-Za-z_$][\w$]*)\s*").match(t.text, pos)
        if not m:
            raise t.error(pos, "expected NAME value inside { } (e.g. M 3.5)")
        name, pos = m.group(1).upper(), m.end()
        if t.text.startswith("{", pos):
            out[name], pos = _krl_struct(t, pos)
        else:
            v = re.compile(r"([^,{}]*)").match(t.text, pos)
            assert v is not None
            out[name], pos = (v.group(1), pos), v.end()
        m = re.compile(r"\s*([,}])").match(t.text, pos)
        if not m:
            raise t.error(pos, f"field {name}: expected ',' or '}}' after it")
        pos = m.end()
        if m.group(1) == "}":
            return out, pos


KUKA_PATHS = {"M": (None, "M"), "X": ("CM", "X"), "Y": ("CM", "Y"), "Z": ("CM", "Z"), "A": ("CM", "A"),
              "B": ("CM", "B"), "C": ("CM", "C"), "JX": ("J", "X"), "JY": ("J", "Y"), "JZ": ("J", "Z")}


def _kuka(text: str, source: str) -> tuple[dict[str, Any], str]:
    t = _Text(text, ";", source, "KUKA LOAD_DATA")
    m = re.search(r"(LOAD_DATA\s*\[[^\]]*\]|\$LOAD\w*|\w+)\s*=\s*\{", t.text, re.I)
    if not m:
        raise t.error(0, "no '{M ..,CM {..},J {..}}' structure found")
    struct, _ = _krl_struct(t, m.end() - 1)
    fields: dict[str, Any] = {}
    for key, kind in KUKA_FIELDS:
        group, name = KUKA_PATHS[key]
        inner = struct.get(group) if group else struct
        path = f"{group}.{name}" if group else name
        if not isinstance(inner, dict) or name not in inner or isinstance(inner[name], dict):
            raise t.error(m.start(), f"field {path} missing (M, CM {{X,Y,Z,A,B,C}} and J {{X,Y,Z}} are needed)")
        token, offset = inner[name]
        fields[key] = t.number(token, offset, path, allow_negative=kind != "inertia")
    if fields["M"] < 0:
        raise t.error(m.start(), f"field M: {fields['M']:g} is KUKA's 'default load' marker, not a mass")
    return fields, ""


def _aggregate(t: _Text, pos: int) -> tuple[list[Any], int]:
    """RAPID ``[a, [b, c], ...]`` at ``pos`` -> (nested list of (token, offset)), end offset)."""
    out: list[Any] = []
    pos += 1
    while True:
        m = re.compile(r"\s*").match(t.text, pos)
        assert m is not None
        pos = m.end()
        if t.text.startswith("[", pos):
            item, pos = _aggregate(t, pos)
            out.append(item)
        else:
            v = re.compile(r"([^,\[\]]*)").match(t.text, pos)
            assert v is not None
            out.append((v.group(1).strip(), pos))
            pos = v.end()
        m = re.compile(r"\s*([,\]])").match(t.text, pos)
        if not m:
            raise t.error(pos, "expected ',' or ']' in the aggregate")
        pos = m.end()
        if m.group(1) == "]":
            return out, pos


def _abb_numbers(t: _Text, item: Any, size: int | None, field: str, offset: int) -> Any:
    if size is None:
        if isinstance(item, list):
            raise t.error(offset, f"field {field}: expected a number, got a list")
        return t.number(item[0], item[1], field, allow_negative=field.split(".")[-1] not in ("mass", "ix", "iy", "iz"))
    if not isinstance(item, list) or len(item) != size:
        raise t.error(offset, f"field {field}: expected [{size} numbers]")
    return [_abb_numbers(t, x, None, f"{field}[{k + 1}]", offset) for k, x in enumerate(item)]


def _abb(text: str, source: str) -> tuple[dict[str, Any], str]:
    t = _Text(text, "!", source, "ABB loaddata")
    m = re.search(r":=\s*\[", t.text)
    if not m:
        raise t.error(0, "no ':= [mass, [cog], [aom], ix, iy, iz]' found")
    value, _ = _aggregate(t, m.end() - 1)
    tool = re.search(r"\btooldata\b", t.text[:m.start()], re.I) is not None or (
        len(value) == 3 and isinstance(value[0], tuple) and value[0][0].upper() in ("TRUE", "FALSE"))
    prefix, note = "", ""
    if tool:
        if len(value) != 3 or not isinstance(value[2], list):
            raise t.error(m.start(), "tooldata: expected [robhold, [[x,y,z],[q1,q2,q3,q4]], [tload]]")
        value, prefix = value[2], "tload."
        note = "an ABB tooldata's tload: cog and aom in the wrist frame (tool0), not the tool frame"
    if len(value) != 6:
        raise t.error(m.start(), f"{prefix or 'loaddata'}: expected 6 components [mass, [x,y,z], [q1,q2,q3,q4], "
                                 f"ix, iy, iz], got {len(value)}")
    names, sizes = ("mass", "cog", "aom", "ix", "iy", "iz"), (None, 3, 4, None, None, None)
    fields = {n: _abb_numbers(t, v, s, prefix + n, m.start()) for n, v, s in zip(names, value, sizes, strict=True)}
    norm = sum(x * x for x in fields["aom"]) ** 0.5
    if not abs(norm - 1.0) <= 1e-5:
        raise t.error(m.start(), f"field {prefix}aom: a unit quaternion is needed, got {fields['aom']} "
                                 f"(norm {norm:.7g})")
    return fields, note


def _call_arguments(t: _Text, start: int) -> list[tuple[str, int]]:
    """Top-level comma-separated arguments of the call whose '(' is at ``start``: [(text, offset)]."""
    depth, pos, begin, out = 0, start + 1, start + 1, []
    while pos < len(t.text):
        ch = t.text[pos]
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        elif (ch == "," and depth == 0) or (ch == ")" and depth == 0):
            out.append((t.text[begin:pos], begin))
            begin = pos + 1
            if ch == ")":
                return out
        pos += 1
    raise t.error(start, "the call's ')' is missing")


def _ur_vector(t: _Text, arg: tuple[str, int], size: int, field: str) -> list[float]:
    text, offset = arg
    m = re.fullmatch(r"\s*\[(.*)\]\s*", text, re.S)
    if not m:
        raise t.error(offset, f"field {field}: expected a list [{size} numbers]")
    parts = m.group(1).split(",")
    if len(parts) != size:
        raise t.error(offset, f"field {field}: expected {size} numbers, got {len(parts)}")
    return [t.number(p, offset, f"{field}[{k + 1}]") for k, p in enumerate(parts)]


def _ur(text: str, source: str) -> tuple[dict[str, Any], str]:
    t = _Text(text, "#", source, "UR set_target_payload")
    m = re.search(r"\bset_target_payload\s*\(", t.text) or re.search(r"\bset_payload\s*\(", t.text)
    if not m:
        raise t.error(0, "no set_target_payload(m, cog, inertia) or set_payload(m, cog) call found")
    args = _call_arguments(t, m.end() - 1)
    if not 1 <= len(args) <= 4 or not args[0][0].strip():
        raise t.error(m.start(), f"expected (mass, [cx, cy, cz], [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]), got {len(args)} "
                                 "arguments")
    fields = {"mass": t.number(args[0][0], args[0][1], "mass", allow_negative=False),
              "cog": _ur_vector(t, args[1], 3, "cog") if len(args) > 1 else [0.0, 0.0, 0.0],
              "inertia": _ur_vector(t, args[2], 6, "inertia") if len(args) > 2 else [0.0] * 6}
    if "target" in m.group(0):
        t.what = "UR set_target_payload"
    note = "" if len(args) > 2 else "no inertia given: the controller takes a zero inertia (a point mass)"
    return fields, note


def _urdf(text: str, source: str) -> tuple[dict[str, Any], str]:
    import defusedxml.ElementTree as SafeET

    t = _Text(text, "xml", source, "URDF <inertial>")
    found = [m.start() for m in re.finditer(r"<inertial\b", t.text)]
    if len(found) != 1:
        raise t.error(found[1] if found else 0, f"expected one <inertial> element, found {len(found)}")
    end = t.text.find("</inertial>", found[0])
    if end < 0:
        raise t.error(found[0], "<inertial> is not closed")
    try:
        node = SafeET.fromstring(t.text[found[0]:end + len("</inertial>")])
    except Exception as exc:             # defusedxml's and expat's errors: not well-formed
        raise t.error(found[0], f"not well-formed XML ({exc})") from None
    fields: dict[str, Any] = {}
    origin, mass, inertia = node.find("origin"), node.find("mass"), node.find("inertia")
    for key, element, attr, size in (("xyz", origin, "xyz", 3), ("rpy", origin, "rpy", 3), ("mass", mass, "value", 1)):
        raw = element.get(attr) if element is not None else None
        if raw is None and key != "mass":
            fields[key] = [0.0, 0.0, 0.0]
            continue
        if raw is None:
            raise t.error(found[0], "field mass: <mass value=...> is required")
        parts = raw.split()
        if len(parts) != size:
            raise t.error(found[0], f"field {key}: expected {size} numbers, got {raw!r}")
        numbers = [t.number(p, found[0], key, allow_negative=key != "mass") for p in parts]
        fields[key] = numbers[0] if size == 1 else numbers
    for key in URDF_INERTIA:
        raw = inertia.get(key) if inertia is not None else None
        if raw is None:
            raise t.error(found[0], f"field inertia.{key}: all six of {' '.join(URDF_INERTIA)} are required")
        fields[key] = t.number(raw, found[0], f"inertia.{key}")
    return fields, ""


def _nedyn(text: str, source: str) -> tuple[dict[str, Any], str]:
    from nedyn.model.specs import parse_payload

    t = _Text(text, "#", source, "nedyn payload spec")
    lines = [(k, line.strip()) for k, line in enumerate(t.text.splitlines(), start=1) if line.strip()]
    spec = ",".join(line.strip(",") for _, line in lines)
    try:
        parsed = parse_payload(spec, f"{source}:{lines[0][0] if lines else 1}")
    except ModelError as exc:
        raise ModelError(f"{exc}") from None
    inertia = parsed.get("inertia")
    six = [0.0] * 6 if inertia is None else [float(inertia[r][c]) for r, c in ((0, 0), (1, 1), (2, 2), (0, 1),
                                                                              (0, 2), (1, 2))]
    return dict(m=parsed["mass"], com=[float(x) for x in parsed["com"]], inertia=six,
                frame=parsed.get("frame")), ""


READERS = dict(kuka=_kuka, abb=_abb, ur=_ur, urdf=_urdf, nedyn=_nedyn)
SIGNATURES = (("urdf", "xml", r"<inertial\b"), ("abb", "!", r"\b(loaddata|tooldata)\b|:=\s*\["),
              ("kuka", ";", r"LOAD_DATA\s*\[|\$LOAD\w*\s*=|=\s*\{\s*M\s"),
              ("ur", "#", r"\bset_(target_)?payload\s*\("), ("nedyn", "#", r"(^|[,\s])m\s*="))


def detect(text: str) -> str | None:
    """The vendor whose syntax ``text`` is in (comments aside), or None."""
    for vendor, comment, pattern in SIGNATURES:
        if re.search(pattern, _Text(text, comment, "", "").text, re.I if vendor in ("kuka", "abb") else 0):
            return vendor
    return None


def read(text: str, vendor: str, source: str) -> tuple[dict[str, Any], str]:
    """(fields, note) of ``vendor``'s text (see the module docstring)."""
    return READERS[vendor](text, source)
