"""URDF structure the tree walk must not lose silently: links beside the tree, namespaced elements, tiny axes,
and the links whose inertia nedyn leaves out or merges (a warning naming each)."""

import os
import warnings

import numpy as np
import pytest
from conftest import ROBOTS_DIR, pin_config, urdf_path
from test_urdf import LINK, arm_urdf

import nedyn
from nedyn import ModelError, ModelWarning


def _warnings(load):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load()
    return robot, [str(w.message) for w in caught if issubclass(w.category, ModelWarning)]


def test_a_loop_beside_the_tree_is_refused_naming_its_links_and_joints():
    loop = "".join(LINK.format(name, "0 0 0", 1) for name in ("c", "d")) + (
        '<joint name="j2" type="revolute"><parent link="c"/><child link="d"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        '<joint name="j3" type="revolute"><parent link="d"/><child link="c"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    with pytest.raises(ModelError, match=r"^<urdf string>: links c, d and joints j2, j3 are not reachable from the "
                                         r"root link 'base' \(their joints form a loop\); every link must hang from"):
        nedyn.from_urdf(arm_urdf(loop))


def test_a_default_namespace_on_robot_reads_as_urdf(rng):
    plain = arm_urdf()
    spaced = plain.replace('<robot name="arm">', '<robot name="arm" xmlns="http://example.invalid/urdf">')
    a, b = nedyn.from_urdf(plain), nedyn.from_urdf(spaced)
    assert a.joint_names == b.joint_names == ["shoulder"]
    q, qd, qdd = rng.normal(size=(3, 1))
    np.testing.assert_array_equal(nedyn.inverse_dynamics(a, q, qd, qdd), nedyn.inverse_dynamics(b, q, qd, qdd))
    # and its numbers are checked with their lines like any others
    with pytest.raises(ModelError, match=r"<urdf string>:4: <mass> value='nan': expected 1 plain number"):
        nedyn.from_urdf(spaced.replace('<mass value="2"/>', '<mass value="nan"/>'))


def test_an_axis_of_tiny_components_is_a_direction(rng):
    """The squared norm of (0, 1e-160, 1e-160) underflows; normalised by its largest component first it is
    the direction (0, 1, 1)/sqrt(2), and only an all-zero axis has no direction."""
    text = arm_urdf().replace('type="continuous"', 'type="revolute"')
    limit = '<limit lower="-3" upper="3" effort="10" velocity="2"/>'
    tiny = nedyn.from_urdf(text.replace('<axis xyz="0 0 1"/>', f'<axis xyz="0 1e-160 1e-160"/>{limit}'))
    unit = nedyn.from_urdf(text.replace('<axis xyz="0 0 1"/>', f'<axis xyz="0 1 1"/>{limit}'))
    np.testing.assert_allclose(tiny.bodies[0].axis, [0, 2 ** -0.5, 2 ** -0.5], rtol=1e-15)
    q, qd, qdd = rng.normal(size=(3, 1))
    np.testing.assert_allclose(nedyn.inverse_dynamics(tiny, q, qd, qdd), nedyn.inverse_dynamics(unit, q, qd, qdd),
                               rtol=1e-14)
    body = nedyn.Body("b", "j", -1, axis=(1e-300, 0, 0), mass=1.0, inertia=np.eye(3) * 0.1)
    np.testing.assert_array_equal(body.axis, [1.0, 0.0, 0.0])
    for zero in ((0, 0, 0), (0, -0.0, 0)):
        with pytest.raises(ModelError, match="joint 'j': axis has zero length"):
            nedyn.Body("b", "j", -1, axis=zero)


def test_a_massless_link_with_an_inertia_is_left_out_with_a_warning_naming_it():
    """Bolt's feet: mass 0, a nonzero inertia.  nedyn leaves them out (a body without mass has no inertia);
    Pinocchio keeps the inertia, and equals nedyn once those inertias are zero in its model too."""
    pin = pytest.importorskip("pinocchio")
    if ROBOTS_DIR is None:
        pytest.skip("example-robot-data is not installed")
    path = os.path.join(ROBOTS_DIR, "bolt_description", "robots", "bolt.urdf")
    robot, texts = _warnings(lambda: nedyn.from_urdf(path))
    feet = [t for t in texts if "mass 0 with a nonzero inertia, which is left out" in t]
    assert [t.split("link '")[1].split("'")[0] for t in feet] == ["FL_FOOT", "FR_FOOT"], texts
    assert all("Pinocchio keeps it" in t and "bolt.urdf:" in t for t in feet)
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-1, 1, size=(3, robot.n))
    differs = nedyn.inverse_dynamics(robot, q, qd, qdd) - pin.rnea(model, data, pin_config(model, q), qd, qdd)
    assert np.max(np.abs(differs)) > 1e-7          # the README's "where it differs from Pinocchio"
    zeroed = pin.buildModelFromXML(_without_foot_inertia(path))
    np.testing.assert_allclose(nedyn.inverse_dynamics(robot, q, qd, qdd),
                               pin.rnea(zeroed, zeroed.createData(), pin_config(zeroed, q), qd, qdd), atol=1e-12)


def _without_foot_inertia(path):
    """Bolt's URDF text with the feet's inertias set to zero (so Pinocchio drops what nedyn drops)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        if link.get("name") in ("FL_FOOT", "FR_FOOT"):
            inertia = link.find("inertial").find("inertia")
            for key in inertia.attrib:
                inertia.set(key, "0")
    return ET.tostring(root, encoding="unicode")


def test_a_link_whose_own_inertia_is_not_physical_but_merged_body_is_gets_a_warning():
    """The Allegro hand's link_3.0 (and the other fingers' last links): principal moments that break the triangle
    inequality, merged with the fingertip fixed to it into a physical body, which is kept."""
    robot, texts = _warnings(lambda: nedyn.from_urdf(urdf_path("allegro")))
    named = sorted(t.split("link '")[1].split("'")[0] for t in texts if "its own inertia breaks" in t)
    assert named == ["link_11.0", "link_15.0", "link_3.0", "link_7.0"], texts
    text = next(t for t in texts if "link 'link_3.0'" in t)
    assert "merged with the links fixed to it into body 'link_3.0', whose inertia is physical: loaded" in text
    assert robot.n == 16
