"""Mimic joints: a warning by default, and from_urdf(..., mimic="constrain") giving the constrained system.

The oracles: the reduction done here by hand -- G and the offsets read from the URDF's own
``<mimic>`` tags with the standard library's XML parser, M_r = G^T M G and tau_r = G^T tau with M
and tau from Pinocchio's model of the unconstrained tree -- and Pinocchio's own mimic support
(``buildModel(..., mimic=True)``), finite differences for the Jacobian.
"""

import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import pin_config, urdf_path

import nedyn
from nedyn import Mimic, ModelError, ModelWarning

pin = pytest.importorskip("pinocchio")

LINK = ('<link name="{0}"><inertial><origin xyz="{1}"/><mass value="{2}"/><inertia ixx="{3}" ixy="0.00002" '
        'ixz="0" iyy="{3}" iyz="0" izz="{4}"/></inertial></link>')
JOINT = ('<joint name="{0}" type="{1}"><parent link="{2}"/><child link="{3}"/><origin xyz="{4}" rpy="{5}"/>'
         '<axis xyz="{6}"/><limit lower="-1" upper="1" effort="5" velocity="2"/>{7}</joint>')
# a wrist, two fingers geared together (b = -2 a + 0.3) and two sliders (sb = 0.5 sa - 0.01)
GRIPPER = "<robot name=\"gripper\">\n<link name=\"base\"/>\n" + "\n".join([
    LINK.format("palm", "0.02 0 0.05", 1.2, 0.004, 0.003),
    LINK.format("finger_a", "0 0.01 0.04", 0.3, 0.0004, 0.0002),
    LINK.format("finger_b", "0 -0.01 0.04", 0.25, 0.0006, 0.0003),
    LINK.format("slider_a", "0.01 0 0", 0.1, 0.0004, 0.0003),
    LINK.format("slider_b", "-0.01 0 0", 0.15, 0.0004, 0.0005),
    JOINT.format("wrist", "revolute", "base", "palm", "0 0 0.1", "0.1 0 0", "0 0 1", ""),
    JOINT.format("a", "revolute", "palm", "finger_a", "0 0.03 0.1", "0 0 0", "1 0 0", ""),
    JOINT.format("b", "revolute", "palm", "finger_b", "0 -0.03 0.1", "0 0.2 0", "1 0 0",
                 '<mimic joint="a" multiplier="-2" offset="0.3"/>'),
    JOINT.format("sa", "prismatic", "palm", "slider_a", "0.05 0 0.02", "0 0 0", "1 0 0", ""),
    JOINT.format("sb", "prismatic", "palm", "slider_b", "-0.05 0 0.02", "0 0 0", "0 1 0",
                 '<mimic joint="sa" multiplier="0.5" offset="-0.01"/>')]) + "\n</robot>"


def _source(name):
    return GRIPPER if name == "gripper" else urdf_path(name)


def _text(name):
    if name == "gripper":
        return GRIPPER
    with open(urdf_path(name), encoding="utf-8") as fh:
        return fh.read()


def _reduction_by_hand(name, tree_joints):
    """G (tree joints x coordinates), the offsets and the coordinates' names, from the URDF's <mimic> tags."""
    rules = {}
    for joint in ET.fromstring(_text(name).encode()).iter("joint"):
        tag = joint.find("mimic")
        if tag is not None and joint.get("name") in tree_joints:
            rules[joint.get("name")] = (tag.get("joint"), float(tag.get("multiplier", 1)), float(tag.get("offset", 0)))
    coords = [j for j in tree_joints if j not in rules]
    G, offset = np.zeros((len(tree_joints), len(coords))), np.zeros(len(tree_joints))
    for i, joint in enumerate(tree_joints):
        if joint in rules:
            leader, multiplier, offset[i] = rules[joint]
            G[i, coords.index(leader)] = multiplier
        else:
            G[i, coords.index(joint)] = 1.0
    return G, offset, coords


def _load(name, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        return nedyn.from_urdf(_source(name), joint_dynamics=False, **kw)


CASES = ["gripper", "panda", "baxter"]


@pytest.mark.parametrize("name, joints", [("panda", ["panda_finger_joint2"]),
                                          ("baxter", ["l_gripper_r_finger_joint", "r_gripper_r_finger_joint"]),
                                          ("gripper", ["b", "sb"])])
def test_by_default_mimic_joints_load_as_today_with_a_warning_naming_each(name, joints):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = nedyn.from_urdf(_source(name))
    texts = [str(w.message) for w in caught if issubclass(w.category, ModelWarning) and "mimics" in str(w.message)]
    assert len(texts) == len(joints)
    for joint, text in zip(joints, texts, strict=True):
        assert f"joint '{joint}' mimics" in text and "loaded as an independent joint" in text
        assert "mimic='constrain'" in text
    assert set(joints) <= set(robot.joint_names) and not robot.mimic
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        same = nedyn.from_urdf(_source(name), mimic="independent")
    assert not [w for w in caught if "mimics" in str(w.message)]
    assert same.joint_names == robot.joint_names


@pytest.mark.parametrize("name", CASES)
def test_the_constrained_model_is_the_reduction_of_the_tree_by_hand(name, rng):
    free, robot = _load(name, mimic="independent"), _load(name, mimic="constrain")
    G, offset, coords = _reduction_by_hand(name, free.joint_names)
    assert robot.joint_names == coords and robot.n == len(coords) and len(robot.bodies) == free.n
    model = pin.buildModelFromXML(_text(name))
    data = model.createData()
    for _ in range(4):
        q, qd, qdd = rng.uniform(-0.6, 0.6, size=(3, robot.n))
        q_tree = G @ q + offset
        tau_tree = pin.rnea(model, data, pin_config(model, q_tree), G @ qd, G @ qdd)
        M_tree = pin.crba(model, data, pin_config(model, q_tree))
        M_tree = np.triu(M_tree) + np.triu(M_tree, 1).T
        np.testing.assert_allclose(nedyn.inverse_dynamics(robot, q, qd, qdd), G.T @ tau_tree, rtol=1e-10,
                                   atol=1e-12)
        np.testing.assert_allclose(nedyn.mass_matrix(robot, q), G.T @ M_tree @ G, rtol=1e-10, atol=1e-12)
        tau = G.T @ tau_tree
        bias = G.T @ pin.rnea(model, data, pin_config(model, q_tree), G @ qd, np.zeros(free.n))
        np.testing.assert_allclose(nedyn.forward_dynamics(robot, q, qd, tau),
                                   np.linalg.solve(G.T @ M_tree @ G, tau - bias), rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("name", CASES)
def test_the_constrained_model_equals_pinocchios_mimic_model(name, rng):
    robot = _load(name, mimic="constrain")
    model = pin.buildModelFromXML(_text(name), mimic=True)
    data = model.createData()
    assert model.nv == robot.n
    q, qd, qdd = rng.uniform(-0.6, 0.6, size=(3, robot.n))
    np.testing.assert_allclose(nedyn.inverse_dynamics(robot, q, qd, qdd), pin.rnea(model, data, q, qd, qdd),
                               rtol=1e-10, atol=1e-12)
    M = pin.crba(model, data, q)
    np.testing.assert_allclose(nedyn.mass_matrix(robot, q), np.triu(M) + np.triu(M, 1).T, rtol=1e-10, atol=1e-12)


def test_every_numeric_function_takes_the_coordinates(rng):
    robot, free = _load("gripper", mimic="constrain"), _load("gripper", mimic="independent")
    G, offset, _ = _reduction_by_hand("gripper", free.joint_names)
    q, qd, qdd = rng.uniform(-0.5, 0.5, size=(3, 5, robot.n))
    tree = (q @ G.T + offset, qd @ G.T, qdd @ G.T)
    # batches: the coordinates' leading shapes, the same as single calls
    tau = nedyn.inverse_dynamics(robot, q, qd, qdd)
    assert tau.shape == (5, 3)
    np.testing.assert_allclose(tau[2], nedyn.inverse_dynamics(robot, q[2], qd[2], qdd[2]), rtol=1e-13)
    np.testing.assert_allclose(tau, nedyn.inverse_dynamics(free, *tree) @ G, rtol=1e-12, atol=1e-14)
    # per body: the tree's, at the mapped state
    loads, free_loads = nedyn.joint_loads(robot, q, qd, qdd), nedyn.joint_loads(free, *tree)
    np.testing.assert_allclose(loads.wrench, free_loads.wrench, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(loads.tau, tau, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(nedyn.body_poses(robot, q), nedyn.body_poses(free, tree[0]), atol=1e-14)
    bearing = loads.components()
    assert bearing.torque.shape == (5, len(robot.bodies))
    # energies, C and the split: of the reduced system
    np.testing.assert_allclose(nedyn.kinetic_energy(robot, q, qd),
                               0.5 * np.einsum("...i,...ij,...j", qd, nedyn.mass_matrix(robot, q), qd), rtol=1e-12)
    np.testing.assert_allclose(nedyn.potential_energy(robot, q), nedyn.potential_energy(free, tree[0]), rtol=1e-12)
    velocity = nedyn.nonlinear_effects(robot, q, qd) - nedyn.gravity_torques(robot, q)
    np.testing.assert_allclose(np.einsum("...ij,...j", nedyn.coriolis_matrix(robot, q, qd), qd), velocity,
                               rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(nedyn.torque_terms(robot, q, qd, qdd).total, tau, rtol=1e-10, atol=1e-13)
    # the regressor's rows are the coordinates', its columns the tree's bodies: Y pi = tau
    Y = nedyn.regressor(robot, q, qd, qdd)
    assert Y.shape == (5, 3, 10 * len(robot.bodies))
    np.testing.assert_allclose(Y @ nedyn.inertial_parameters(robot), tau, rtol=1e-10, atol=1e-13)
    # the joint-space torques of a wrench: f_ext is per body
    f_ext = nedyn.external_wrench(robot, (0.0, 1.0, -2.0), frame="finger_b")
    assert f_ext.shape == (len(robot.bodies), 6)
    np.testing.assert_allclose(nedyn.inverse_dynamics(robot, q, qd, qdd, f_ext),
                               nedyn.inverse_dynamics(free, *tree, f_ext) @ G, rtol=1e-12, atol=1e-14)
    rhs = tau - 0.1 - nedyn.inverse_dynamics(robot, q, qd, 0 * qdd, f_ext)
    np.testing.assert_allclose(nedyn.forward_dynamics(robot, q, qd, tau - 0.1, f_ext),
                               np.linalg.solve(nedyn.mass_matrix(robot, q), rhs[..., None])[..., 0],
                               rtol=1e-9, atol=1e-11)


def test_the_jacobian_of_a_follower_is_the_derivative_of_its_pose(rng):
    robot = _load("gripper", mimic="constrain")
    q = rng.uniform(-0.5, 0.5, size=robot.n)
    J = nedyn.jacobian(robot, q, "finger_b")
    assert J.shape == (6, robot.n)
    h = 1e-6
    for k in range(robot.n):
        step = np.eye(robot.n)[k] * h
        d = (nedyn.frame_pose(robot, q + step, "finger_b") - nedyn.frame_pose(robot, q - step, "finger_b")) / (2 * h)
        np.testing.assert_allclose(J[:3, k], d[:3, 3], atol=1e-8)


def test_a_simulation_keeps_the_followers_on_the_constraint():
    robot = _load("gripper", mimic="constrain")
    result = nedyn.simulate(robot, [0.1, 0.2, 0.01], [0.0, 0.0, 0.0], duration=0.2, torque=lambda t: [0.0, 0.01, 0.5])
    assert result.success and result.q.shape[1] == robot.n == 3
    tau = nedyn.inverse_dynamics(robot, result.q, result.qd, result.qdd)
    np.testing.assert_allclose(tau, np.broadcast_to([0.0, 0.01, 0.5], tau.shape), atol=1e-6)


def test_the_tree_s_own_coordinates_are_refused_not_computed():
    robot = _load("gripper", mimic="constrain")
    for q in (np.zeros(5), [0.0] * 5, np.zeros((4, 5))):
        with pytest.raises(ValueError, match=r"q: expected shape \(\.\.\., 3\) for a robot with 3 joints"):
            nedyn.inverse_dynamics(robot, q, np.zeros(5), np.zeros(5))
    with pytest.raises(ValueError, match=r"f_ext: expected shape \(\.\.\., 5, 6\)"):
        nedyn.inverse_dynamics(robot, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros((3, 6)))


@pytest.mark.parametrize("change, message", [
    (('<mimic joint="a"', '<mimic joint="nothing"'), "joint 'b' mimics 'nothing', which is not a moving joint"),
    (('<mimic joint="sa"', '<mimic joint="b"'), "mimic joint 'sb' follows 'b', which itself follows another joint"),
    (('<mimic joint="a" multiplier="-2"', '<mimic multiplier="-2"'),
     "joint 'b': <mimic> without joint=... (the joint it follows)"),
])
def test_bad_mimic_tags_name_the_joint(change, message):
    with pytest.raises(ModelError, match=message.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")):
        nedyn.from_urdf(GRIPPER.replace(*change), mimic="constrain")


def test_mimic_rules_of_a_robot_are_checked():
    free = _load("gripper", mimic="independent")
    assert free.replace(mimic=(Mimic("b", "a", -2.0, 0.3),)).n == 4
    with pytest.raises(ModelError, match="mimic: expected 'independent' or 'constrain'"):
        nedyn.from_urdf(GRIPPER, mimic="yes")
    with pytest.raises(ModelError, match="mimic joint 'b': multiplier must be a finite number"):
        Mimic("b", "a", np.inf)
    with pytest.raises(ModelError, match="robot 'gripper': mimic joint 'b': no joint named 'x'"):
        free.replace(mimic=(Mimic("b", "x"),))
    with pytest.raises(ModelError, match="mimic joint 'b' is given two rules"):
        free.replace(mimic=(Mimic("b", "a"), Mimic("b", "wrist")))


@pytest.mark.parametrize("call", [
    lambda r: nedyn.duty_cycle(r, np.linspace(0, 1, 101), np.zeros((101, 3))),
    lambda r: nedyn.load_envelope(r, samples=100, qdd_max=1.0),
    lambda r: nedyn.excitation_trajectory(r, 2.0, frame="palm"),
])
def test_what_needs_every_joint_as_a_coordinate_refuses_a_constrained_robot(call):
    with pytest.raises(ModelError, match="robot 'gripper' is constrained \\(mimic joints b, sb follow others\\)"):
        call(_load("gripper", mimic="constrain"))
