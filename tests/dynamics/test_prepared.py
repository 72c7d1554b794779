"""nedyn.prepare: the prepared calls equal the public functions bit for bit (generic and specialised UR5),
raise their named errors, and fill and return ``out``."""

import numpy as np
import pytest
from specialised import suite_robot

import nedyn


@pytest.fixture(scope="module", params=["generic", "specialised"])
def ur5(request):
    generic, specialised = suite_robot("ur5")
    return generic if request.param == "generic" else specialised


def _states(n, seed=3):
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-2.0, 2.0, n) for _ in range(3))


def test_prepared_calls_equal_the_public_functions_bit_for_bit(ur5):
    arm = nedyn.prepare(ur5)
    q, qd, qdd = _states(ur5.n)
    np.testing.assert_array_equal(arm.inverse_dynamics(q, qd, qdd), nedyn.inverse_dynamics(ur5, q, qd, qdd))
    np.testing.assert_array_equal(arm.gravity_torques(q), nedyn.gravity_torques(ur5, q))
    np.testing.assert_array_equal(arm.mass_matrix(q), nedyn.mass_matrix(ur5, q))
    np.testing.assert_array_equal(arm.forward_dynamics(q, qd, qdd), nedyn.forward_dynamics(ur5, q, qd, qdd))
    tau, wrench = arm.joint_loads(q, qd, qdd)
    loads = nedyn.joint_loads(ur5, q, qd, qdd)
    np.testing.assert_array_equal(tau, loads.tau)
    np.testing.assert_array_equal(wrench, loads.wrench)


def test_a_specialised_robot_runs_its_generated_kernels():
    generic, specialised = suite_robot("ur5")
    entry = nedyn.prepare(specialised)._tau
    assert entry is not nedyn.prepare(generic)._tau
    assert entry.py_func.__module__ == specialised.generated.module.__name__


def test_out_is_filled_and_returned(ur5):
    arm = nedyn.prepare(ur5)
    n = ur5.n
    q, qd, qdd = _states(n, seed=4)
    for name, args, shape in [("inverse_dynamics", (q, qd, qdd), (n,)), ("gravity_torques", (q,), (n,)),
                              ("mass_matrix", (q,), (n, n)), ("forward_dynamics", (q, qd, qdd), (n,))]:
        out = np.full(shape, np.nan)
        assert getattr(arm, name)(*args, out=out) is out
        np.testing.assert_array_equal(out, getattr(nedyn, name)(ur5, *args))
    pair = (np.full(n, np.nan), np.full((n, 6), np.nan))
    tau, wrench = arm.joint_loads(q, qd, qdd, out=pair)
    assert tau is pair[0] and wrench is pair[1]
    np.testing.assert_array_equal(wrench, nedyn.joint_loads(ur5, q, qd, qdd).wrench)


@pytest.mark.parametrize("bad", [np.empty(5), np.empty(7), np.empty((6, 1)), np.empty(6, dtype=np.float32),
                                 np.empty(12)[::2], [0.0] * 6])
def test_a_wrong_out_is_refused(ur5, bad):
    arm = nedyn.prepare(ur5)
    q, qd, qdd = _states(ur5.n)
    with pytest.raises(ValueError, match=r"out: expected a writable C-contiguous float64 array of shape \(6,\)"):
        arm.inverse_dynamics(q, qd, qdd, out=bad)
    with pytest.raises(ValueError, match=r"out\[1\]: expected .* shape \(6, 6\)"):
        arm.joint_loads(q, qd, qdd, out=(np.empty(6), bad))


def _same_error(call, public):
    """``call()`` raises exactly what ``public()`` raises: the same type and message."""
    with pytest.raises(Exception) as expected:
        public()
    with pytest.raises(type(expected.value)) as got:
        call()
    assert str(got.value) == str(expected.value)
    return got.value


def test_a_wrong_shape_gives_the_public_error(ur5):
    arm = nedyn.prepare(ur5)
    q, qd, qdd = _states(ur5.n)
    short = q[:5].copy()
    error = _same_error(lambda: arm.inverse_dynamics(q, short, qdd), lambda: nedyn.inverse_dynamics(ur5, q, short, qdd))
    assert isinstance(error, ValueError) and "qd" in str(error)
    _same_error(lambda: arm.mass_matrix(np.zeros(7)), lambda: nedyn.mass_matrix(ur5, np.zeros(7)))
    _same_error(lambda: arm.forward_dynamics(q, qd, short), lambda: nedyn.forward_dynamics(ur5, q, qd, short))
    _same_error(lambda: arm.joint_loads(short, qd, qdd), lambda: nedyn.joint_loads(ur5, short, qd, qdd))
    _same_error(lambda: arm.gravity_torques(short), lambda: nedyn.gravity_torques(ur5, short))


def test_a_nan_gives_the_public_error(ur5):
    arm = nedyn.prepare(ur5)
    q, qd, qdd = _states(ur5.n)
    bad = qd.copy()
    bad[2] = np.nan
    error = _same_error(lambda: arm.inverse_dynamics(q, bad, qdd), lambda: nedyn.inverse_dynamics(ur5, q, bad, qdd))
    assert isinstance(error, ValueError) and "NaN" in str(error)
    _same_error(lambda: arm.forward_dynamics(q, bad, qdd), lambda: nedyn.forward_dynamics(ur5, q, bad, qdd))
    _same_error(lambda: arm.joint_loads(q, bad, qdd), lambda: nedyn.joint_loads(ur5, q, bad, qdd))
    _same_error(lambda: arm.mass_matrix(bad), lambda: nedyn.mass_matrix(ur5, bad))
    _same_error(lambda: arm.gravity_torques(bad), lambda: nedyn.gravity_torques(ur5, bad))


@pytest.mark.parametrize("kind", ["generic", "specialised"])
def test_a_singular_mass_matrix_gives_the_public_error(kind):
    robot = nedyn.planar_2r(m2=0.0, I2=0.0)          # a massless end body and no armature
    robot = robot if kind == "generic" else nedyn.specialize(robot)
    arm = nedyn.prepare(robot)
    zero = np.zeros(2)
    error = _same_error(lambda: arm.forward_dynamics(zero, zero, zero),
                        lambda: nedyn.forward_dynamics(robot, zero, zero, zero))
    assert isinstance(error, nedyn.ModelError) and "singular" in str(error)


def test_converted_inputs_take_the_public_path_into_out():
    arm = nedyn.prepare(nedyn.lecture_arm())
    out = np.empty(2)
    assert arm.inverse_dynamics([0.1, 0.2], [0, 0], np.zeros(2, dtype=np.float32), out=out) is out
    np.testing.assert_array_equal(out, nedyn.inverse_dynamics(nedyn.lecture_arm(), [0.1, 0.2], [0, 0], [0, 0]))


def test_a_robot_with_mimic_joints_takes_the_public_path():
    robot = nedyn.planar_2r().replace(mimic=(nedyn.Mimic(nedyn.planar_2r().bodies[1].joint,
                                                         nedyn.planar_2r().bodies[0].joint, 0.5, 0.1),))
    assert robot.n == 1
    arm = nedyn.prepare(robot)
    q = np.array([0.3])
    np.testing.assert_array_equal(arm.inverse_dynamics(q, q, q), nedyn.inverse_dynamics(robot, q, q, q))
    np.testing.assert_array_equal(arm.mass_matrix(q), nedyn.mass_matrix(robot, q))


def test_prepare_refuses_what_is_not_a_robot():
    with pytest.raises(ValueError, match=r"robot: expected a nedyn\.Robot"):
        nedyn.prepare("ur5")
