"""Model validation, immutability, copies with changes, payloads."""

import numpy as np
import pytest

import nedyn
from nedyn import Body, ModelError, Robot


def _body(**kw):
    base = dict(name="b", joint="j", parent=-1, mass=1.0, com=(0, 0, 0), inertia=np.eye(3) * 0.1)
    base.update(kw)
    return Body(**base)


@pytest.mark.parametrize("kw, message", [
    (dict(mass=-1.0), "body 'b': mass must be finite and non-negative"),
    (dict(inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "body 'b': inertia is not symmetric"),
    (dict(inertia=np.diag([1.0, 1.0, -1.0])), "body 'b': inertia is not positive semi-definite"),
    (dict(inertia=np.diag([0.1, 0.1, 1.0])), "body 'b': inertia breaks the triangle inequality"),
    (dict(axis=(0, 0, 0)), "joint 'j': axis has zero length"),
    (dict(joint_type="spherical"), "joint 'j': unknown joint type 'spherical'"),
    (dict(rotation=np.diag([1.0, 1.0, -1.0])), "joint 'j': rotation is not a proper rotation"),
    (dict(com=(0, np.nan, 0)), "body 'b': com must be finite"),
    (dict(lower=1.0, upper=-1.0), "joint 'j': lower limit 1.0 is above upper limit -1.0"),
    (dict(viscous=-0.1), "joint 'j': viscous must be finite and non-negative"),
    (dict(lower=np.nan), "joint 'j': lower limit is NaN"),
    (dict(upper=np.nan), "joint 'j': upper limit is NaN"),
    (dict(velocity_limit=-1.0), "joint 'j': velocity_limit must be positive"),
    (dict(velocity_limit=0.0), "joint 'j': velocity_limit must be positive"),
    (dict(effort_limit=np.nan), "joint 'j': effort_limit must be positive"),
    (dict(mass="2"), "body 'b': mass: expected a number, got the string '2'"),
    (dict(mass=True), "body 'b': mass: expected a number, got the boolean True"),
    (dict(com=(0, "0.1", 0)), "body 'b': com: expected a number, got the string '0.1'"),
    (dict(translation=np.array([True, False, True])), "joint 'j': translation: expected numbers, got booleans"),
    (dict(inertia=np.eye(3) * (1 + 1j)), "body 'b': inertia: expected numbers, got complex numbers"),
    (dict(mass=10 ** 400), "body 'b': mass: expected a number, got 1000"),
    (dict(parent=True), "body 'b': parent must be an integer index"),
    (dict(name=3), "body name: expected a string, got int"),
    (dict(inertia_check="ignore"), "body 'b': inertia_check: expected one of"),
])
def test_bad_bodies_raise_model_error(kw, message):
    with pytest.raises(ModelError, match=message.replace("(", r"\(")):
        _body(**kw)


def test_model_error_is_value_error():
    assert issubclass(ModelError, ValueError)


def test_loops_and_forward_parents_are_refused():
    with pytest.raises(ModelError, match="body 'b0': parent index 1 must be -1"):
        Robot(bodies=(_body(name="b0", joint="j0", parent=1), _body(name="b1", joint="j1", parent=0)))


def test_duplicate_joint_names_are_refused():
    with pytest.raises(ModelError, match="joint name 'j' is used more than once"):
        Robot(bodies=(_body(name="a"), _body(name="c", parent=0)))


def test_robot_is_immutable_and_arrays_read_only():
    robot = nedyn.planar_2r()
    with pytest.raises(AttributeError):
        robot.gravity = np.zeros(3)
    with pytest.raises(ValueError):
        robot.bodies[0].com[0] = 5.0
    with pytest.raises(ValueError):
        robot.compiled.array[0, 0] = 2.0
    with pytest.raises(ValueError):
        robot.compiled.mass[0] = 2.0


def test_replace_gives_a_new_validated_robot():
    robot = nedyn.planar_2r()
    flat = robot.replace(gravity=(0, 0, 0))
    assert np.all(flat.gravity == 0) and robot.gravity[1] == -9.81
    assert nedyn.inverse_dynamics(flat, [0.3, 0.2], [0, 0], [0, 0]) == pytest.approx([0, 0], abs=1e-15)


def test_with_payload_equals_a_point_mass_by_hand():
    m2, mp, l2 = 1.0, 0.7, 1.0
    robot = nedyn.planar_2r(m2=m2, l2=l2)
    loaded = robot.with_payload(mp, com=(l2, 0, 0))
    body = loaded.bodies[1]
    assert body.mass == pytest.approx(m2 + mp)
    assert body.com[0] == pytest.approx((m2 * l2 / 2 + mp * l2) / (m2 + mp))
    # a point mass at the tip of link 2 adds mp g (l1 + l2) to tau1 at rest, horizontal
    rest = ([0, 0], [0, 0], [0, 0])
    extra = nedyn.inverse_dynamics(loaded, *rest) - nedyn.inverse_dynamics(robot, *rest)
    np.testing.assert_allclose(extra, [mp * 9.81 * 2.0, mp * 9.81 * 1.0], rtol=1e-12)


def test_with_payload_inertia_adds_to_rotation_only():
    robot = nedyn.planar_2r()
    loaded = robot.with_payload(0.0, com=(0, 0, 0), inertia=np.diag([0.1, 0.1, 0.2]), frame="link2")
    state = ([0, 0], [0, 0], [0, 1.0])
    extra = nedyn.inverse_dynamics(loaded, *state) - nedyn.inverse_dynamics(robot, *state)
    np.testing.assert_allclose(extra, [0.2, 0.2], rtol=1e-12)


def test_with_payload_unknown_link():
    with pytest.raises(ModelError, match="no body, joint or frame named 'wrist'"):
        nedyn.planar_2r().with_payload(1.0, (0, 0, 0), frame="wrist")


def test_friction_and_armature_enter_inverse_dynamics():
    robot = nedyn.planar_2r().with_joint_params(viscous=[0.5, 0.2], coulomb=[1.0, 0.3], armature=[0.05, 0.01])
    base = nedyn.planar_2r()
    q, qd, qdd = np.array([0.1, 0.2]), np.array([2.0, -1.0]), np.array([3.0, 4.0])
    diff = nedyn.inverse_dynamics(robot, q, qd, qdd) - nedyn.inverse_dynamics(base, q, qd, qdd)
    np.testing.assert_allclose(diff, [0.5 * 2 + 1.0 + 0.05 * 3, -0.2 - 0.3 + 0.01 * 4], rtol=1e-12)


def test_symbolic_robot_cannot_be_compiled():
    robot = nedyn.planar_2r(symbolic=True)
    assert robot.is_symbolic
    with pytest.raises(ModelError, match="symbolic parameters"):
        nedyn.inverse_dynamics(robot, [0, 0], [0, 0], [0, 0])


def test_nan_gravity_and_a_non_string_name_are_refused():
    with pytest.raises(ModelError, match=r"robot 'robot': gravity must be finite"):
        Robot(bodies=(_body(),), gravity=(0, 0, np.nan))
    with pytest.raises(ModelError, match="robot 'robot': gravity: expected a number, got the boolean True"):
        Robot(bodies=(_body(),), gravity=(0, 0, True))
    with pytest.raises(ModelError, match="robot name: expected a string, got list"):
        Robot(bodies=(_body(),), name=["a"] * 3)


def test_inertia_check_warn_keeps_a_published_inertia_with_a_warning():
    bad = np.diag([0.1, 0.1, 1.0])
    with pytest.raises(ModelError, match=r"triangle inequality.*pass inertia_check='warn'"):
        _body(inertia=bad)
    with pytest.warns(nedyn.ModelWarning, match=r"body 'b': inertia breaks the triangle inequality .*loaded as given"):
        body = _body(inertia=bad, inertia_check="warn")
    np.testing.assert_array_equal(body.inertia, bad)
    # never for a non-finite or asymmetric inertia
    with pytest.raises(ModelError, match="inertia is not symmetric"):
        _body(inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], inertia_check="warn")


def test_from_dh_checks_numbers_and_sizes():
    with pytest.raises(ModelError, match=r"links\[0\]: a: expected a number, got the boolean True"):
        nedyn.from_dh([nedyn.DHLink(a=True)])
    with pytest.raises(ModelError, match=r"links\[0\]: d must be finite"):
        nedyn.from_dh([nedyn.DHLink(d=np.inf)])
    with pytest.raises(ModelError, match=r"links\[0\]: qlim \(lower, upper\): expected shape \(2,\), got \(3,\)"):
        nedyn.from_dh([nedyn.DHLink(qlim=(1, 2, 3))])
    with pytest.raises(ModelError, match=r"links\[0\]: com: expected shape \(3,\), got \(2,\)"):
        nedyn.from_dh([nedyn.DHLink(com=(1, 2))])
    with pytest.warns(nedyn.ModelWarning, match="body 'link1'"):
        nedyn.from_dh([nedyn.DHLink(mass=1.0, inertia=np.diag([0.0, 0.0, 1.0]))], inertia_check="warn")


def test_with_joint_params_checks_its_numbers():
    robot = nedyn.planar_2r()
    with pytest.raises(ModelError, match="viscous: expected a number, got the string '2'"):
        robot.with_joint_params(viscous="2")
    with pytest.raises(ModelError, match=r"armature: expected a number or one per joint \(2,\), got shape \(3,\)"):
        robot.with_joint_params(armature=[0.1, 0.2, 0.3])
    with pytest.raises(ModelError, match="joint 'joint1': coulomb must be finite and non-negative, got nan"):
        robot.with_joint_params(coulomb=np.nan)


@pytest.mark.parametrize("flag", [True, False, np.bool_(True)])
def test_a_boolean_names_no_frame(flag):
    """True is 1 to Python: with_payload(frame=True) put the payload on body 1.  Booleans are refused here as
    everywhere else a number or name is expected."""
    robot = nedyn.planar_2r()
    message = rf"^frame: expected a body, joint or frame name or a body index, got the boolean {flag!r}$"
    for call in (lambda: robot.with_payload(1.0, (0.1, 0, 0), frame=flag), lambda: robot.attachment(flag),
                 lambda: robot.frame(flag), lambda: robot.body_index(flag), lambda: nedyn.jacobian(robot, [0, 0], flag),
                 lambda: nedyn.external_wrench(robot, (0, 1, 0), frame=flag)):
        with pytest.raises(ModelError, match=message):
            call()
    assert robot.with_payload(1.0, (0.1, 0, 0), frame=1).bodies[1].mass == 2.0       # the index itself still works


@pytest.mark.parametrize("text", ["", "   ", "@{empty}"])
def test_an_empty_payload_spec_is_an_error(tmp_path, text):
    empty = tmp_path / "empty.txt"
    empty.write_text("# nothing\n\n")
    with pytest.raises(ModelError, match=r"--payload: (an empty payload spec|.*holds no payload spec)"):
        nedyn.parse_payload(text.format(empty=empty))
    with pytest.raises(ModelError, match=r"--payload: expected a payload spec such as m=5,com=0,0,0\.1, got NoneType"):
        nedyn.parse_payload(None)


def test_an_unpickled_robot_keeps_its_model_read_only_and_the_fast_path():
    import pickle

    robot = nedyn.planar_2r()
    assert robot.compiled.n == 2                     # built: the cached model travels with the robot
    again = pickle.loads(pickle.dumps(robot))
    assert not again.compiled.array.flags.writeable  # as the kernels' lean signatures take it
    q = np.array([0.3, -0.4])
    np.testing.assert_array_equal(nedyn.inverse_dynamics(again, q, q, q), nedyn.inverse_dynamics(robot, q, q, q))
