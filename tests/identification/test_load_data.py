"""Vendor load data: KUKA, ABB, UR, URDF and nedyn forms round-trip; a hand-worked box; from an estimate."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import urdf_path

import nedyn
from nedyn.identification import experiment
from nedyn.identification.load_data import VENDORS, load_data, principal_axes


def rot_x(a):
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def rot_y(a):
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def rot_z(a):
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def hamilton(p, q):
    w1, x1, y1, z1 = p
    w2, x2, y2, z2 = q
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


TURN = rot_z(0.7) @ rot_y(-1.1) @ rot_x(2.4)           # a general orientation, far from the frame's axes
CASES = {
    "general": TURN @ np.diag([0.012, 0.015, 0.008]) @ TURN.T,
    "cylinder, turned": TURN @ np.diag([0.02, 0.02, 0.005]) @ TURN.T,          # two repeated moments
    "cylinder, aligned": np.diag([0.004, 0.011, 0.011]),
    "sphere": np.diag([0.01, 0.01, 0.01]),
    "box at 45 degrees": rot_z(np.pi / 4) @ np.diag([0.002, 0.006, 0.007]) @ rot_z(np.pi / 4).T,   # a tie
    "point mass": np.zeros((3, 3)),
}
COM = np.array([0.012, -0.034, 0.0815])


@pytest.mark.parametrize("vendor", VENDORS)
@pytest.mark.parametrize("case", sorted(CASES))
def test_every_vendor_form_round_trips(vendor, case):
    inertia = CASES[case]
    ld = load_data(vendor, 3.25, COM, inertia, frame="tool0")
    assert ld.vendor == vendor and ld.frame == "tool0" and ld.text()
    mass, com, back = nedyn.load_data_inertia(ld)
    assert mass == 3.25
    np.testing.assert_allclose(com, COM, rtol=0, atol=1e-15)
    np.testing.assert_allclose(back, inertia, rtol=0, atol=1e-12 * max(np.abs(inertia).max(), 1e-3))


def test_principal_axes_closest_to_the_frame():
    """The ordering rule: inertia diagonal in the frame -> no rotation, whatever the moments (repeated or not)."""
    for inertia in (np.diag([0.03, 0.01, 0.02]), np.diag([0.004, 0.011, 0.011]), np.diag([0.01] * 3)):
        moments, R = principal_axes(inertia)
        np.testing.assert_array_equal(R, np.eye(3))
        np.testing.assert_array_equal(moments, np.diag(inertia))
        f = load_data("kuka", 1.0, np.zeros(3), inertia).fields
        assert (f["A"], f["B"], f["C"]) == (0.0, 0.0, 0.0)
        assert load_data("abb", 1.0, np.zeros(3), inertia).fields["aom"] == [1.0, 0.0, 0.0, 0.0]
    # a cylinder turned about its own axis is the same body: still no rotation
    cyl = rot_z(0.4) @ np.diag([0.02, 0.02, 0.005]) @ rot_z(0.4).T
    moments, R = principal_axes(cyl)
    np.testing.assert_allclose(R, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(moments, [0.02, 0.02, 0.005], rtol=1e-12)
    # a tie (45 degrees) is decided the same way every time: the labelling with ascending moments
    box = CASES["box at 45 degrees"]
    results = {tuple(np.round(principal_axes(box)[0], 15)) for _ in range(5)}
    assert results == {(0.002, 0.006, 0.007)}


def test_kuka_hand_worked_box():
    """A 4 kg box 200 x 100 x 50 mm (edges along its own x, y, z), centre at (10, 20, 150) mm in the flange frame,
    turned A = 30, B = 20, C = 10 degrees (Z-Y'-X''): KUKA's numbers are that pose and the box's moments."""
    m, a, b, c = 4.0, 0.2, 0.1, 0.05
    JX, JY, JZ = m / 12 * (b ** 2 + c ** 2), m / 12 * (a ** 2 + c ** 2), m / 12 * (a ** 2 + b ** 2)
    assert (JX, JY, JZ) == pytest.approx((0.00416667, 0.01416667, 0.01666667), rel=1e-6)
    R = rot_z(np.radians(30)) @ rot_y(np.radians(20)) @ rot_x(np.radians(10))
    inertia = R @ np.diag([JX, JY, JZ]) @ R.T                           # in the flange frame's axes
    f = load_data("kuka", m, [0.010, 0.020, 0.150], inertia, frame="flange").fields
    expected = dict(M=4.0, X=10.0, Y=20.0, Z=150.0, A=30.0, B=20.0, C=10.0, JX=JX, JY=JY, JZ=JZ)
    assert f.keys() == expected.keys()
    for key, value in expected.items():
        assert f[key] == pytest.approx(value, rel=1e-12, abs=1e-12), key
    line = load_data("kuka", m, [0.010, 0.020, 0.150], inertia).text().splitlines()[-1]
    # plain decimals: mm to 0.001, degrees to 0.001, kg m^2 to 1e-7 (0.0041666.. -> 0.0041667)
    assert line == "LOAD_DATA[1]={M 4,CM {X 10,Y 20,Z 150,A 30,B 20,C 10},J {X 0.0041667,Y 0.0141667,Z 0.0166667}}"
    # ABB: the same axes as a quaternion, composed by hand from the three half-angle rotations
    def half(angle, axis):
        return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * np.eye(3)[axis]])

    q = hamilton(hamilton(half(np.radians(30), 2), half(np.radians(20), 1)), half(np.radians(10), 0))
    abb = load_data("abb", m, [0.010, 0.020, 0.150], inertia).fields
    np.testing.assert_allclose(abb["aom"], q, atol=1e-12)
    np.testing.assert_allclose([abb["ix"], abb["iy"], abb["iz"]], [JX, JY, JZ], rtol=1e-12)
    np.testing.assert_allclose(abb["cog"], [10, 20, 150], rtol=1e-15)


def test_ur_inertia_order_and_text():
    inertia = np.array([[0.011, -0.001, 0.002], [-0.001, 0.012, -0.003], [0.002, -0.003, 0.013]])
    ld = load_data("ur", 2.0, [0.0, 0.01, 0.05], inertia)
    assert ld.fields["inertia"] == [0.011, 0.012, 0.013, -0.001, 0.002, -0.003]     # Ixx Iyy Izz Ixy Ixz Iyz
    text = ld.text()
    assert "set_target_payload(2, [0, 0.01, 0.05], [0.011, 0.012, 0.013, -0.001, 0.002, -0.003])" in text
    assert "set_payload(2, [0, 0.01, 0.05])" in text


def test_urdf_inertial_is_valid_xml_with_the_numbers_to_their_resolution():
    inertia = 0.5 * (CASES["general"] + CASES["general"].T)       # symmetric to the last bit
    root = ET.fromstring(load_data("urdf", 1.5, COM, inertia).text().split("-->", 1)[1])
    assert root.tag == "inertial"
    np.testing.assert_array_equal([float(x) for x in root.find("origin").get("xyz").split()], COM)   # 1e-6 m
    assert float(root.find("mass").get("value")) == 1.5
    i = root.find("inertia")
    assert abs(float(i.get("ixy")) - inertia[0, 1]) <= 5e-8 and abs(float(i.get("iyz")) - inertia[1, 2]) <= 5e-8
    assert i.get("ixy") == "0.0003081"                    # 0.00030807756.. to 1e-7 kg m^2, no exponent


def test_bad_payloads_and_vendors():
    with pytest.raises(ValueError, match="vendor: expected one of kuka, abb, ur, urdf, nedyn"):
        load_data("fanuc", 1.0, COM, np.eye(3))
    with pytest.raises(ValueError, match="positive mass"):
        load_data("kuka", 0.0, COM, np.eye(3))
    with pytest.raises(ValueError, match="not symmetric"):
        load_data("kuka", 1.0, COM, np.triu(np.ones((3, 3))))


@pytest.fixture(scope="module")
def box_on_tool0():
    """The hand-worked box on the UR5's tool0 (turned against wrist_3_link), identified from noise-free data."""
    ur5 = nedyn.from_urdf(urdf_path("ur5"))
    m, a, b, c = 4.0, 0.2, 0.1, 0.05
    J = np.array([m / 12 * (b ** 2 + c ** 2), m / 12 * (a ** 2 + c ** 2), m / 12 * (a ** 2 + b ** 2)])
    R = rot_z(np.radians(30)) @ rot_y(np.radians(20)) @ rot_x(np.radians(10))
    truth = ur5.with_payload(m, [0.010, 0.020, 0.150], R @ np.diag(J) @ R.T, frame="tool0")
    traj = nedyn.excitation_trajectory(ur5, 4.0, seed=1, iterations=2)
    t, q, qd, qdd, tau = experiment.measure(truth, traj, 200)
    return ur5, nedyn.identify_payload(ur5, t, q, tau, qd=qd, qdd=qdd, frame="tool0"), J


def test_an_estimate_in_tool0_gives_the_box_back(box_on_tool0):
    ur5, est, J = box_on_tool0
    f = est.to_load_data("kuka").fields                    # the estimate's own frame, tool0
    for key, value in dict(M=4.0, X=10.0, Y=20.0, Z=150.0, A=30.0, B=20.0, C=10.0).items():
        assert f[key] == pytest.approx(value, abs=1e-5), key
    np.testing.assert_allclose([f["JX"], f["JY"], f["JZ"]], J, rtol=1e-6)
    # the same payload in the body's frame: other numbers, the same body
    body = est.to_load_data("ur", frame="wrist_3_link")
    assert body.frame == "wrist_3_link"
    pose = ur5.frame("tool0").transform
    com = nedyn.load_data_inertia(body)[1]
    np.testing.assert_allclose(com, pose[:3, :3] @ [0.010, 0.020, 0.150] + pose[:3, 3], atol=1e-8)
    with pytest.raises(ValueError, match="frame: 'forearm_link' is fixed to body 'forearm_link'"):
        est.to_load_data("kuka", frame="forearm_link")


def test_undetermined_quantities_are_not_guessed_silently():
    arm = nedyn.planar_2r(m1=2.0, m2=1.5, l1=0.7, l2=0.5)
    traj = nedyn.excitation_trajectory(arm, 5.0, seed=0, iterations=5)
    t, q, qd, qdd, tau = experiment.measure(arm.with_payload(0.8, [0.12, -0.04, 0.03], np.diag([4e-3, 5e-3, 6e-3])),
                                            traj, 200)
    est = nedyn.identify_payload(arm, t, q, tau, qd=qd, qdd=qdd)
    with pytest.raises(ValueError, match=r"does not determine com_z, ixx, ixy, iyy, ixz, iyz .*fill=True"):
        est.to_load_data("kuka")
    ld = est.to_load_data("kuka", fill=True)
    assert "completed by the constrained solve: com_z" in ld.text()
    assert ld.fields["M"] == pytest.approx(0.8, rel=1e-6)
