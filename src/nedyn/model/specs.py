"""Robots and payloads named in text, as the command line and the library both take them.

* ``2r`` (the lecture's arm) or ``2r:m1=2,l2=0.8`` with some parameters changed;
* a ROBOT argument: one of those, a URDF file or a DH table file (:func:`load_robot`);
* a payload: ``m=5,com=0,0,0.1[,inertia=...][,frame=NAME]`` or ``@FILE`` (:func:`parse_payload`).

Every error is a :class:`nedyn.ModelError` naming the spec and the rule.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.checks import did_you_mean
from nedyn.errors import ModelError, excerpt
from nedyn.model.builders import PARAMS_2R, lecture_arm
from nedyn.model.dh_files import from_dh_file
from nedyn.model.urdf import from_urdf
from nedyn.model.values import PLAIN_NUMBER

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

ARM_NAMES = ("2r", "planar_2r", "lecture")
_NON_NEGATIVE = ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2")


def arm_parameters(text: str, what: str = "ROBOT") -> dict[str, float]:
    """``m1=2,l2=0.8`` (the part after ``2r:``) -> {name: float}; ModelError naming a bad entry.

    Names: those of :func:`nedyn.planar_2r` (``m1 m2 l1 l2 lc1 lc2 I1 I2 g``); values plain
    decimal numbers (no nan, inf or expressions); masses, lengths and inertias non-negative.
    """
    out = {}
    for item in (part.strip() for part in text.split(",")):
        name, sep, value = (s.strip() for s in item.partition("="))
        if not sep or not name:
            raise ModelError(f"{what}: expected name=value pairs such as 2r:m1=2,l2=0.8, got {item!r}")
        if name not in PARAMS_2R:
            raise ModelError(f"{what}: unknown parameter {name!r} of the 2r arm ({did_you_mean(name, PARAMS_2R)}"
                             f"known: {' '.join(PARAMS_2R)})")
        if name in out:
            raise ModelError(f"{what}: parameter {name} given twice")
        number = float(value) if PLAIN_NUMBER.match(value) else float("nan")
        if not np.isfinite(number):
            raise ModelError(f"{what}: {name}={value!r} is not a plain finite number")
        if name in _NON_NEGATIVE and number < 0:
            unit = {"m": "kg", "l": "m", "I": "kg m^2"}[name[0]]
            raise ModelError(f"{what}: {name}={value} is negative (a mass, length or inertia, {unit})")
        out[name] = number
    return out


def split_arm_spec(spec: str) -> dict[str, float] | None:
    """``"2r:m1=2"`` -> {"m1": 2.0}; ``"2r"`` -> {}; None when ``spec`` does not name the two-link arm."""
    name, sep, rest = spec.partition(":")
    if name.strip() not in ARM_NAMES:
        return None
    if sep and not rest.strip():
        raise ModelError(f"{spec}: nothing after ':'; give parameters such as 2r:m1=2,l2=0.8")
    return arm_parameters(rest, spec) if sep else {}


def arm_from_spec(spec: str) -> Robot | None:
    """:func:`nedyn.lecture_arm` for ``2r`` or ``2r:NAME=VALUE,...``; None when ``spec`` names something else."""
    params = split_arm_spec(spec)
    return None if params is None else lecture_arm(**params)


def load_robot(spec: str, inertia_check: str | None = None) -> Robot:
    """The CLI's ROBOT argument: ``2r`` (the lecture's arm, :func:`nedyn.lecture_arm`), ``2r:m1=2,l2=0.8``
    (that arm with some parameters changed), a ``.urdf`` file or a DH table file.

    ``inertia_check``: ``"error"`` or ``"warn"`` (see :func:`nedyn.from_urdf`); by default (None)
    a DH file's own key, else ``"error"``."""
    arm = arm_from_spec(spec)
    if arm is not None:
        return arm
    ext = os.path.splitext(spec)[1].lower()
    if ext == ".urdf" or ext == ".xml":
        return from_urdf(spec, inertia_check=inertia_check)
    if ext in (".toml", ".yaml", ".yml"):
        return from_dh_file(spec, inertia_check=inertia_check)
    raise ModelError(f"{spec}: unknown robot; expected '2r' (or 2r:m1=2,l2=0.8,...), a .urdf file, "
                     "or a DH table (.toml, .yaml)")


SPEC_FILE_LIMIT = 64 * 1024     # bytes: a payload spec is a line or a few (a device or a log read by mistake is not)


def _spec_file(text, what):
    """The payload spec written in file ``@PATH`` (as ``nedyn calibrate --vendor nedyn`` writes it): '#' comments
    and blank lines ignored, the rest joined."""
    path = text[1:]
    try:
        with open(path, "rb") as fh:
            raw = fh.read(SPEC_FILE_LIMIT + 1)
    except OSError as exc:
        raise ModelError(f"{what}: {path}: cannot read ({exc.strerror})") from None
    if len(raw) > SPEC_FILE_LIMIT:
        raise ModelError(f"{what}: {path}: more than {SPEC_FILE_LIMIT // 1024} KiB; a payload spec file holds "
                         "a spec such as m=5,com=0,0,0.1 (and # comments)")
    try:
        lines = [line.split("#", 1)[0].strip() for line in raw.decode("utf-8").splitlines()]
    except UnicodeDecodeError:
        raise ModelError(f"{what}: {path}: not a text file") from None
    spec = ",".join(line.strip(",") for line in lines if line)
    if not spec:
        raise ModelError(f"{what}: {path}: holds no payload spec (m=...,com=...)")
    return spec


PAYLOAD_KEYS = ("m", "com", "inertia", "rpy", "frame")


def key_fields(text: str, keys: tuple[str, ...], what: str, example: str,
               error: type[Exception] = ModelError) -> dict[str, list[str]]:
    """``m=5,com=0,0,0.1`` -> {"m": ["5"], "com": ["0", "0", "0.1"]}: comma-separated ``key=value`` pairs
    whose values run on to the next key, each key one of ``keys`` (else ``error`` naming the nearest)
    and given once; the values are left as text.  ``what`` opens each message, ``example`` shows the form."""
    fields: dict[str, list[str]] = {}
    key = None
    for token in (t.strip() for t in text.split(",")):
        if "=" in token:
            key, token = (s.strip() for s in token.split("=", 1))
            if key not in keys:
                raise error(f"{what}: unknown key {key!r} ({did_you_mean(key, keys)}expected {', '.join(keys)})")
            if key in fields:
                raise error(f"{what}: {key} given twice")
            fields[key] = []
        if key is None:
            raise error(f"{what}: expected key=value pairs such as {example}, got {excerpt(text)}")
        if token:
            fields[key].append(token)
    return fields


def _payload_fields(text, what):
    """The payload spec's fields (:func:`key_fields`), the mass required."""
    fields = key_fields(text, PAYLOAD_KEYS, what, "m=5,com=0,0,0.1")
    if "m" not in fields:
        raise ModelError(f"{what}: the payload mass m=... is required")
    return fields


def _inertia(values, what):
    """3 principal moments or the six entries Ixx,Iyy,Izz,Ixy,Ixz,Iyz -> the (3, 3) inertia (kg m^2)."""
    if len(values) == 3:
        return np.diag(values)
    if len(values) == 6:
        ixx, iyy, izz, ixy, ixz, iyz = values
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    raise ModelError(f"{what}: inertia needs 3 (principal) or 6 numbers (Ixx,Iyy,Izz,Ixy,Ixz,Iyz) in kg m^2")


def _turned(inertia: np.ndarray, values: list[float], what: str) -> np.ndarray:
    """``inertia`` given in axes turned by roll, pitch, yaw (rad, fixed axes x, y, z as in URDF) from the
    frame's, expressed in the frame's axes: R I R^T."""
    if len(values) != 3 or not all(np.isfinite(values)):
        raise ModelError(f"{what}: rpy needs three finite numbers (roll, pitch, yaw in rad, fixed axes as in URDF), "
                         f"got {','.join(f'{v:g}' for v in values)}")
    from nedyn.model.spatial import rpy_matrix

    rotation = np.asarray(rpy_matrix(values), dtype=float)
    return rotation @ inertia @ rotation.T


def parse_payload(text: str, what: str = "--payload") -> dict[str, Any]:
    """``m=5,com=0,0,0.1[,inertia=Ixx,Iyy,Izz[,Ixy,Ixz,Iyz]][,rpy=R,P,Y][,frame=NAME]`` -> Robot.with_payload's
    arguments.

    ``com`` (m) is in ``frame``: a body or any frame the model keeps (``tool0``), by name or 0-based
    body index; default the last body.  ``inertia`` (kg m^2, about the centre of mass) is in the
    frame's axes, or in axes turned from them by ``rpy`` (roll, pitch, yaw in rad about the fixed
    x, y, z axes, as a URDF origin: a tool whose axis is not the flange's).
    ``@FILE`` reads the spec from a file (such as ``load_data_nedyn.txt`` from ``nedyn calibrate
    --vendor nedyn``).  An unknown key is an error naming the nearest known one."""
    if not isinstance(text, str):
        raise ModelError(f"{what}: expected a payload spec such as m=5,com=0,0,0.1, got {type(text).__name__}")
    if not text.strip():
        raise ModelError(f"{what}: an empty payload spec; give m=KG[,com=X,Y,Z][,inertia=...][,frame=NAME], "
                         "or leave the payload out for none")
    if text.startswith("@"):
        text = _spec_file(text, what)
    fields = _payload_fields(text, what)
    try:
        numbers = {k: [float(v) for v in vals] for k, vals in fields.items() if k != "frame"}
    except ValueError:
        raise ModelError(f"{what}: values must be numbers, got {excerpt(text)}") from None
    if len(numbers["m"]) != 1 or not numbers["m"][0] >= 0:
        raise ModelError(f"{what}: m must be one non-negative number (kg)")
    out = {"mass": numbers["m"][0], "com": np.zeros(3)}
    if "com" in numbers:
        if len(numbers["com"]) != 3:
            raise ModelError(f"{what}: com needs 3 numbers (m, in the payload's frame)")
        out["com"] = np.array(numbers["com"])
    if "inertia" in numbers:
        out["inertia"] = _inertia(numbers["inertia"], what)
    if "rpy" in numbers:
        inertia = out["inertia"] if "inertia" in out else np.zeros((3, 3))
        out["inertia"] = _turned(np.asarray(inertia, dtype=float), numbers["rpy"], what)
    if "frame" in fields:
        if len(fields["frame"]) != 1:
            raise ModelError(f"{what}: frame takes one name or body index")
        name = fields["frame"][0]
        out["frame"] = int(name) if name.lstrip("-").isdigit() else name
    return out
