"""Vendor text in as well as out: every text nedyn writes reads back through parse_load_data, in plain
decimals at the stated resolutions; controllers' own texts read in; text that does not parse names line and field."""

import re

import numpy as np
import pytest
from test_load_data import CASES, COM, rot_z

import nedyn
from nedyn.identification.load_data import VENDORS, load_data

# half the written resolution of each kind of field, and which fields are of which kind
HALF = {"mass": 5e-5, "mm": 5e-4, "m": 5e-7, "deg": 5e-4, "quaternion": 5e-7, "inertia": 5e-8}
KIND = {"M": "mass", "X": "mm", "Y": "mm", "Z": "mm", "A": "deg", "B": "deg", "C": "deg", "JX": "inertia",
        "JY": "inertia", "JZ": "inertia", "mass": "mass", "cog": "mm", "aom": "quaternion", "ix": "inertia",
        "iy": "inertia", "iz": "inertia", "inertia": "inertia", "xyz": "m", "rpy": "quaternion", "m": "mass",
        "com": "m", **{k: "inertia" for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}}


def data_lines(text):
    return [line for line in text.splitlines() if line.strip() and not re.match(r"\s*(;|!|#|<!--)", line)]


@pytest.mark.parametrize("vendor", VENDORS)
@pytest.mark.parametrize("case", sorted(CASES) + ["tiny"])
def test_every_vendor_text_round_trips(vendor, case):
    mass, inertia = (7.365826e-06, np.zeros((3, 3))) if case == "tiny" else (3.25, CASES[case])
    ld = load_data(vendor, mass, COM, inertia, frame="tool0")
    text = ld.text()
    assert not re.search(r"\d[eE][+-]?\d", text), text                  # plain decimals, never an exponent
    back = nedyn.parse_load_data(text)
    assert back.vendor == vendor and back.frame == "tool0"
    for key, value in ld.fields.items():
        if key == "frame":
            assert back.fields[key] == value
            continue
        half = HALF["m" if vendor == "ur" and key == "cog" else KIND[key]]
        np.testing.assert_allclose(back.fields[key], value, rtol=0, atol=half * (1 + 1e-9), err_msg=key)
    assert data_lines(back.text()) == data_lines(text)                 # what is read writes the same text
    m, c, J = nedyn.load_data_inertia(text)
    assert abs(m - mass) <= 5e-5 and np.abs(c - COM).max() <= 5e-7 * (1 + 1e-9)
    # rounding the angles by 0.0005 degrees turns the moments' axes by ~1e-5 rad
    np.testing.assert_allclose(J, inertia, rtol=0, atol=1e-5 * max(np.abs(inertia).max(), 0.0) + 2e-7)


def test_an_unloaded_estimate_prints_zero_not_an_exponent():
    text = load_data("ur", 7.365826e-06, (0.0, 0.0, 0.0), np.zeros((3, 3))).text()
    assert "set_target_payload(0, [0, 0, 0], [0, 0, 0, 0, 0, 0])" in text


def test_controllers_own_texts_read_in():
    # KUKA $config.dat: A = 90 degrees turns the principal axes by a quarter about Z: Jx, Jy swap in the flange axes
    kuka = "DECL LOAD LOAD_DATA[3]={M 5.5,CM {X 0.0,Y 0.0,Z 120.0,A 90.0,B 0.0,C 0.0},J {X 0.01,Y 0.02,Z 0.03}}"
    m, c, J = nedyn.load_data_inertia(kuka)
    assert m == 5.5 and nedyn.parse_load_data(kuka).frame is None
    np.testing.assert_allclose(c, [0, 0, 0.12], atol=1e-15)
    np.testing.assert_allclose(J, np.diag([0.02, 0.01, 0.03]), atol=1e-15)
    # ABB: the RAPID manual's gripper tooldata; its tload is in the wrist frame
    abb = ("PERS tooldata gripper := [ TRUE, [[97.4, 0, 223.1], [0.924, 0, 0.383 ,0]],\n"
           "[5, [23, 0, 75], [1, 0, 0, 0], 0, 0, 0]];")
    ld = nedyn.parse_load_data(abb)
    assert ld.vendor == "abb" and ld.fields["mass"] == 5 and ld.fields["cog"] == [23, 0, 75]
    assert "wrist frame (tool0)" in ld.note
    # UR: the older set_payload has no inertia (the controller takes zero); exponents are read
    ld = nedyn.parse_load_data("set_payload(1.2, [0, 0, 0.05])")
    assert ld.fields["inertia"] == [0.0] * 6 and "zero inertia" in ld.note
    assert nedyn.parse_load_data("set_target_payload(7.365826E-06, [0.0, 0.0, 0.0])").fields["mass"] == 7.365826e-06
    # a URDF link's <inertial> with a turned origin: the inertia comes back in the link's axes
    urdf = ('<link name="tool"><inertial><origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/><mass value="2"/>'
            '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>')
    m, c, J = nedyn.load_data_inertia(urdf)
    np.testing.assert_allclose(J, rot_z(np.pi / 2) @ np.diag([0.01, 0.02, 0.03]) @ rot_z(np.pi / 2).T, atol=1e-15)
    assert nedyn.parse_load_data("m=2.5,com=0,0,0.1,frame=flange").frame == "flange"


@pytest.mark.parametrize("text, message", [
    ("; a tool\nLOAD_DATA[1]={M 3,CM {X 1,Y 2,Z 3,A 0,B 0,C 0},J {X 0.1,Y 0.1}}",
     "load data:2: KUKA LOAD_DATA: field J.Z missing"),
    ("LOAD_DATA[1]={M 3,\nCM {X 1,Y abc,Z 3,A 0,B 0,C 0},J {X 0.1,Y 0.1,Z 0.1}}",
     "load data:2: KUKA LOAD_DATA: field CM.Y: expected a plain number, got 'abc'"),
    ("LOAD_DATA[1]={M -1,CM {X 0,Y 0,Z 0,A 0,B 0,C 0},J {X 0,Y 0,Z 0}}",
     "field M: -1 is KUKA's 'default load' marker, not a mass"),
    ("PERS loaddata l := [2,[0,0,50],[0.9,0,0,0],0.1,0.1,0.1];", "ABB loaddata: field aom: a unit quaternion"),
    ("PERS loaddata l := [2,[0,0,50],[1,0,0,0],0.1,0.1];", "ABB loaddata: loaddata: expected 6 components"),
    ("PERS tooldata t := [TRUE,[[0,0,0],[1,0,0,0]],[2,[0,0],[1,0,0,0],0,0,0]];",
     "ABB loaddata: field tload.cog: expected [3 numbers]"),
    ("# my payload\n\nset_target_payload(1.5, [0, 0.1], [0,0,0,0,0,0])",
     "load data:3: UR set_target_payload: field cog: expected 3 numbers, got 2"),
    ("set_target_payload(-1.5, [0, 0, 0.1])", "field mass: must not be negative, got -1.5"),
    ('<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>',
     "URDF <inertial>: field inertia.ixz: all six"),
    ('<inertial><mass value="heavy"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>',
     "field mass: expected a plain number, got 'heavy'"),
    ("m=2,com=0,0", "com needs 3 numbers"),
    ("payload: two kilograms", "load data:1: not load data in a known syntax"),
])
def test_text_that_does_not_parse_names_line_and_field(text, message):
    with pytest.raises(nedyn.ModelError) as info:
        nedyn.parse_load_data(text)
    assert message in str(info.value)
