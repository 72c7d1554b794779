"""URDF loading: fixed joints merged, safety against entity tricks, errors with lines."""

import numpy as np
import pytest

import nedyn
from nedyn import ModelError

LINK = '<link name="{0}"><inertial><origin xyz="{1}" rpy="0 0 0"/><mass value="{2}"/>' \
       '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'


def arm_urdf(extra_joint=""):
    return f"""<?xml version="1.0"?>
<robot name="arm">
  {LINK.format("base", "0 0 0", 5)}
  {LINK.format("upper", "0.2 0 0", 2)}
  {LINK.format("tool", "0.05 0 0", 0.5)}
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="upper"/><child link="tool"/><origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
  {extra_joint}
</robot>"""


def test_fixed_joints_are_merged_into_the_parent():
    robot = nedyn.from_urdf(arm_urdf())
    assert robot.n == 1 and robot.joint_names == ["shoulder"]
    body = robot.bodies[0]
    assert body.mass == pytest.approx(2.5)
    assert body.com[0] == pytest.approx((2 * 0.2 + 0.5 * 0.45) / 2.5)
    assert np.isinf(body.lower) and np.isinf(body.upper)          # continuous
    np.testing.assert_allclose(robot.frame("tool").transform[:3, 3], [0.4, 0, 0])


def test_merged_robot_has_the_dynamics_of_the_unmerged_one(rng):
    pin = pytest.importorskip("pinocchio")
    text = arm_urdf().replace('type="continuous"', 'type="revolute"').replace(
        '<axis xyz="0 0 1"/>', '<axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="10" velocity="2"/>')
    robot = nedyn.from_urdf(text)
    model = pin.buildModelFromXML(text)
    data = model.createData()
    for _ in range(10):
        q, qd, qdd = rng.normal(size=(3, 1))
        np.testing.assert_allclose(nedyn.inverse_dynamics(robot, q, qd, qdd), pin.rnea(model, data, q, qd, qdd),
                                   rtol=1e-12)
    assert robot.bodies[0].upper == 3 and robot.effort_limit[0] == 10


BOMB = """<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">]>
<robot name="&c;"><link name="x"/></robot>"""

EXTERNAL = """<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
<robot name="r"><link name="&secret;"/></robot>"""


@pytest.mark.parametrize("text", [BOMB, EXTERNAL])
def test_entities_are_refused_not_expanded(text):
    with pytest.raises(ModelError, match="refused: the XML declares entities"):
        nedyn.from_urdf(text)


@pytest.mark.parametrize("text, message", [
    ("<robot name='r'><link name='a'></robot>", r"<urdf string>:1:\d+: not well-formed XML"),
    ("<model name='r'/>", r"<urdf string>:1: the root element is <model>, expected <robot>"),
    (arm_urdf('<joint name="elbow" type="revolute">\n<parent link="upper"/></joint>'),
     r"<urdf string>:12: joint 'elbow' has no <child link=...>"),
    (arm_urdf('<joint name="wrist" type="planar"><parent link="upper"/><child link="x"/></joint>'),
     r"joint 'wrist': joint type 'planar' is not supported"),
    (arm_urdf('<joint name="elbow" type="revolute"><parent link="upper"/><child link="ghost"/></joint>'),
     r"joint 'elbow' names link 'ghost', which is not defined"),
    (arm_urdf('<joint name="again" type="revolute"><parent link="base"/><child link="tool"/></joint>'),
     r"link 'tool' has two parent joints"),
    (arm_urdf().replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'),
     r"<urdf string>:\d+: joint 'shoulder': axis has zero length"),
    (arm_urdf().replace('<mass value="2"/>', '<mass value="-2"/>'),
     r"body 'upper': mass must be finite and non-negative"),
])
def test_bad_urdfs_name_the_line_and_rule(text, message):
    with pytest.raises(ModelError, match=message):
        nedyn.from_urdf(text)


def test_missing_file():
    with pytest.raises(ModelError, match="nope.urdf: cannot read URDF file"):
        nedyn.from_urdf("nope.urdf")


def test_file_errors_name_the_file(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text("<robot name='r'>\n<link name='a'>\n</robot>\n")
    with pytest.raises(ModelError, match=r"broken.urdf:3:\d+: not well-formed XML"):
        nedyn.from_urdf(str(path))
