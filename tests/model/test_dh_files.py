"""DH table files: every value checked (file, key, rule), YAML aliases refused, inertia_check."""

import time

import pytest

import nedyn
from nedyn.model.dh_files import from_dh_file
from nedyn.model.specs import load_robot

TABLE = """name = "t"
{top}
[[links]]
a = 0.5
{link}
"""


@pytest.mark.parametrize("top, link, message", [
    ("gravity = [nan, 0, 0]", "", r"t.toml: gravity: must be finite"),
    ("gravity = [0, 0]", "", r"t.toml: gravity \(3 numbers, m/s\^2\): expected shape \(3,\), got \(2,\)"),
    ("", "d = true", r"t.toml: links\[0\]: d: expected a number, got the boolean True"),
    ("", 'mass = "2"', r"t.toml: links\[0\]: mass = '2' is a number in quotes; write numbers without quotes"),
    ("", "com = 0.5", r"t.toml: links\[0\]: com \(3 numbers, m\): expected shape \(3,\), got \(\)"),
    ("", "com = [0.1, 0.2]", r"t.toml: links\[0\]: com \(3 numbers, m\): expected shape \(3,\), got \(2,\)"),
    ("", "qlim = 1.0", r"t.toml: links\[0\]: qlim \(2 numbers, lower and upper\): expected shape \(2,\)"),
    ("", "qlim = [1, 2, 3]",
     r"t.toml: links\[0\]: qlim \(2 numbers, lower and upper\): expected shape \(2,\), got \(3,\)"),
    ("", "qlim = [1, nan]", r"t.toml: joint 'joint1': upper limit is NaN"),
    ("", "inertia = [1, 2]", r"t.toml: links\[0\]: inertia must be 6 numbers"),
    ("", "name = 5", r"t.toml: links\[0\]: name: expected a string, got int"),
    ('inertia_check = "maybe"', "", r"t.toml: inertia_check: expected one of \('error', 'warn'\)"),
    ("name2 = 1", "", r"t.toml: unknown key 'name2' at the top level"),
])
def test_bad_dh_files_name_file_key_and_rule(tmp_path, top, link, message):
    path = tmp_path / "t.toml"
    path.write_text(TABLE.format(top=top, link=link))
    with pytest.raises(nedyn.ModelError, match=message):
        from_dh_file(str(path))


def test_yaml_alias_bomb_is_refused_at_once(tmp_path):
    """Nine levels of ten aliases each would be 10^9 elements; refused at the first alias."""
    lines = ["l0: &l0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 10) + "]" for k in range(1, 9)]
    text = "\n".join(lines) + "\nlinks: [*l8]\n"
    assert len(text.encode()) < 600
    path = tmp_path / "bomb.yaml"
    path.write_text(text)
    start = time.process_time()
    with pytest.raises(nedyn.ModelError, match=r"bomb.yaml:2:\d+: not valid YAML \(aliases \(\*name\) are not allowed"):
        from_dh_file(str(path))
    assert time.process_time() - start < 1.0


def test_yaml_aliased_name_is_refused(tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text("big: &b [1, 2, 3]\nname: *b\nlinks:\n  - {a: 0.5, mass: 1.0}\n")
    with pytest.raises(nedyn.ModelError, match="aliases"):
        from_dh_file(str(path))


def test_yaml_table_loads_like_toml(tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text("name: arm\nlinks:\n  - {a: 0.5, mass: 1.0, com: [-0.25, 0, 0], qlim: [-1, 1]}\n")
    robot = from_dh_file(str(path))
    assert robot.name == "arm" and robot.upper[0] == 1.0


def test_inertia_check_argument_overrides_the_file(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(TABLE.format(top="", link="inertia = [0, 0, 1, 0, 0, 0]"))
    with pytest.raises(nedyn.ModelError, match="triangle inequality"):
        from_dh_file(str(path))
    with pytest.warns(nedyn.ModelWarning, match="body 'link1'"):
        load_robot(str(path), inertia_check="warn")


def _yaml(tmp_path, link, top=""):
    path = tmp_path / "t.yaml"
    path.write_text(f"name: t\n{top}links:\n  - a: 0.5\n    mass: 1.0\n{link}")
    return str(path)


@pytest.mark.parametrize("value, message", [
    ("1:30", r"t.yaml:5:8: not valid YAML \(1:30 is a base-60 number in YAML 1.1 \(90\) and text in YAML 1.2; "
             r"write the number as plain decimal\)"),
    ("010", r"t.yaml:5:8: not valid YAML \(010 is octal in YAML 1.1 \(8\) and 10 in YAML 1.2"),
    ("0b11", r"t.yaml:5:8: not valid YAML \(0b11 is a binary number in YAML 1.1 and text in YAML 1.2"),
    ("1_000", r"t.yaml:5:8: not valid YAML \(1_000 is a number with its digits grouped by '_' in YAML 1.1"),
])
def test_yaml_numbers_yaml_1_1_and_1_2_read_differently_are_refused(tmp_path, value, message):
    """PyYAML reads YAML 1.1: d: 1:30 would be 90 m and d: 010 would be 8 m, silently."""
    with pytest.raises(nedyn.ModelError, match=message):
        from_dh_file(_yaml(tmp_path, f"    d: {value}\n"))


@pytest.mark.parametrize("value, number", [("1e-3", 1e-3), ("-2E+1", -20.0), (".5", 0.5), ("3", 3.0), ("0", 0.0),
                                           ("0x10", 16.0), ("0o10", 8.0), ("1.", 1.0)])
def test_yaml_numbers_are_read_by_yaml_1_2_as_toml_reads_them(tmp_path, value, number):
    """1e-3 is a number (YAML 1.1 made it the text '1e-3', reported as 'a number in quotes': it has none)."""
    robot = from_dh_file(_yaml(tmp_path, f"    d: {value}\n"))
    toml = tmp_path / "t.toml"
    toml.write_text(TABLE.format(top="", link=f"mass = 1.0\nd = {number!r}"))
    tool_z = nedyn.frame_pose(robot, [0.0])[2, 3]          # standard DH: d is along z_0 to the tool frame
    assert tool_z == number == nedyn.frame_pose(from_dh_file(str(toml)), [0.0])[2, 3]


def test_a_quoted_number_in_yaml_is_still_a_number_in_quotes(tmp_path):
    with pytest.raises(nedyn.ModelError, match=r"t.yaml: links\[0\]: d = '1e-3' is a number in quotes"):
        from_dh_file(_yaml(tmp_path, '    d: "1e-3"\n'))


@pytest.mark.parametrize("text, message", [
    ("    a: 0.7\n", r"t.yaml:5:5: not valid YAML \(key 'a' appears twice in one mapping \(first at line 3\)\)"),
    ("", None),
])
def test_a_key_given_twice_in_yaml_is_refused_as_toml_refuses_it(tmp_path, text, message):
    path = _yaml(tmp_path, text)
    if message is None:
        assert nedyn.frame_pose(from_dh_file(path), [0.0])[0, 3] == 0.5
        return
    with pytest.raises(nedyn.ModelError, match=message):
        from_dh_file(path)
    top = tmp_path / "top.yaml"
    top.write_text("name: t\nname: u\nlinks:\n  - a: 0.5\n")
    with pytest.raises(nedyn.ModelError, match=r"top.yaml:2:1: not valid YAML \(key 'name' appears twice"):
        from_dh_file(str(top))


@pytest.mark.parametrize("tool, message", [
    ("[[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0.1], [5, 5, 5, 5]]",
     r"t.toml: tool: not a rigid transform: the last row is \[5.0, 5.0, 5.0, 5.0\], expected 0 0 0 1 "
     r"\(within 1e-06\)"),
    ("[[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0.1], [0, 0, 0, 1]]",
     r"t.toml: tool: not a rigid transform: its rotation is not orthonormal \(\|R R\^T - I\| = 3, at most 1e-06\)"),
    ("[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0.1], [0, 0, 0, 1]]",
     r"t.toml: tool: not a rigid transform: its rotation is a reflection \(det R = -1\)"),
    ("[[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]]", r"its rotation is not orthonormal"),
])
def test_a_dh_tool_must_be_a_rigid_transform(tmp_path, tool, message):
    path = tmp_path / "t.toml"
    path.write_text(TABLE.format(top=f"tool = {tool}", link=""))
    with pytest.raises(nedyn.ModelError, match=message):
        from_dh_file(str(path))
    with pytest.raises(nedyn.ModelError, match=message.split("tool: ")[-1]):
        nedyn.from_dh([nedyn.DHLink(a=0.5)], tool=eval(tool))


def test_a_rotated_tool_printed_to_seven_digits_is_rigid(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(TABLE.format(top="tool = [[0.7071068, -0.7071068, 0, 0], [0.7071068, 0.7071068, 0, 0], "
                                     "[0, 0, 1, 0.1], [0, 0, 0, 1]]", link=""))
    pose = nedyn.frame_pose(from_dh_file(str(path)), [0.0])
    assert pose[0, 3] == pytest.approx(0.5) and pose[2, 3] == pytest.approx(0.1)


@pytest.mark.parametrize("link, message", [
    ("d = inf", r"t.toml: links\[0\]: d must be finite, got inf"),
    ("d = true", r"t.toml: links\[0\]: d: expected a number"),
    ('kind = "ball"', r"t.toml: links\[0\]: unknown joint kind 'ball'"),
    ("lenght = 1", r"t.toml: links\[0\]: unknown key 'lenght'"),
])
def test_a_link_is_numbered_one_way_whichever_check_speaks(tmp_path, link, message):
    """An infinite d was links[0] (from_dh's count) while every other error on the first link said links[1]."""
    path = tmp_path / "t.toml"
    path.write_text(TABLE.format(top="", link=link))
    with pytest.raises(nedyn.ModelError, match=message):
        from_dh_file(str(path))
