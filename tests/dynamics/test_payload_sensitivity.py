"""The payload sensitivity: the joint loads are linear in a payload's ten parameters, so the sensitivity is exact
against the loads of robots that carry the payload (Robot.with_payload), to rounding."""

import numpy as np
import pytest
from conftest import urdf_path

import nedyn

# a frame the model keeps, turned and offset from its body where the URDF has one (tool0, the TCP)
FRAMES = {"ur5": "tool0", "panda": "panda_hand_tcp", "baxter": "right_hand_range_link", "solo12": "HR_FOOT"}
TOL = 1e-11


def _close(actual, expected, tol=TOL):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale)


def _parameters(mass, com, inertia):
    """Pinocchio's ten parameters about the frame's origin from a payload as with_payload takes it."""
    c = np.asarray(com, dtype=float)
    about_origin = inertia + mass * ((c @ c) * np.eye(3) - np.outer(c, c))
    return np.array([mass, *(mass * c)] + [about_origin[r, k] for r, k in ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2),
                                                                           (2, 2))])


@pytest.fixture(scope="module", params=sorted(FRAMES))
def case(request):
    rng = np.random.default_rng(sum(map(ord, request.param)) + 2)
    robot = nedyn.from_urdf(urdf_path(request.param))
    n = robot.n
    robot = robot.with_joint_params(viscous=rng.uniform(0.1, 2, n), coulomb=rng.uniform(0.1, 3, n),
                                    armature=rng.uniform(0.01, 0.5, n))
    states = rng.uniform(-np.pi, np.pi, (5, n)), rng.uniform(-3, 3, (5, n)), rng.uniform(-10, 10, (5, n))
    com = rng.normal(size=3) * 0.1
    turn, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    inertia = turn @ np.diag(rng.uniform(0.004, 0.02, 3)) @ turn.T
    return robot, FRAMES[request.param], states, com, inertia


@pytest.mark.parametrize("axes", ["world", "local"])
def test_per_kg_is_the_difference_of_two_payload_masses(case, axes):
    robot, frame, states, com, inertia = case
    sens = nedyn.payload_sensitivity(robot, *states, frame=frame, axes=axes)
    heavy = nedyn.joint_loads(robot.with_payload(3.0, com, inertia, frame), *states, axes=axes)
    light = nedyn.joint_loads(robot.with_payload(1.0, com, inertia, frame), *states, axes=axes)
    per_kg = sens.per_kg(com)
    _close(2.0 * per_kg.wrench, heavy.wrench - light.wrench)
    _close(2.0 * per_kg.tau, heavy.tau - light.tau)
    assert per_kg.axes == axes and per_kg.force.shape == (5, robot.n, 3)


@pytest.mark.parametrize("axes", ["world", "local"])
def test_the_whole_payload_is_the_sensitivity_times_its_parameters(case, axes):
    robot, frame, states, com, inertia = case
    sens = nedyn.payload_sensitivity(robot, *states, frame=frame, axes=axes)
    loaded = nedyn.joint_loads(robot.with_payload(2.5, com, inertia, frame), *states, axes=axes)
    bare = nedyn.joint_loads(robot, *states, axes=axes)
    pi = _parameters(2.5, com, inertia)
    _close(sens.wrench @ pi, loaded.wrench - bare.wrench)
    _close(sens.tau @ pi, loaded.tau - bare.tau)
    _close(sens.along(pi).moment, loaded.moment - bare.moment)
    added = sens.added_to(bare, 2.5, com, inertia)
    _close(added.wrench, loaded.wrench)
    _close(added.tau, loaded.tau)
    assert sens.force.shape == sens.moment.shape == (5, robot.n, 3, 10)


def test_on_a_body_the_torques_are_its_regressor_columns_and_batch_equals_single(case):
    robot, frame, (q, qd, qdd), _, _ = case
    body, _ = robot.attachment(frame)
    sens = nedyn.payload_sensitivity(robot, q, qd, qdd, frame=body)
    y = nedyn.regressor(robot, q, qd, qdd)
    _close(sens.tau, y[..., 10 * body:10 * body + 10])
    single = nedyn.payload_sensitivity(robot, q[2], qd[2], qdd[2], frame=frame, axes="local")
    batch = nedyn.payload_sensitivity(robot, q, qd, qdd, frame=frame, axes="local")
    _close(batch.wrench[2], single.wrench, 1e-13)
    carriers = set()
    j = body
    while j >= 0:
        carriers.add(j)
        j = robot.bodies[j].parent
    others = [i for i in range(robot.n) if i not in carriers]
    assert not np.any(batch.wrench[:, others]) and not np.any(batch.tau[:, others])


def test_the_direction_of_one_kilogram_and_bad_arguments():
    np.testing.assert_allclose(nedyn.point_mass_direction([0.0, 0.0, 0.1]),
                               [1, 0, 0, 0.1, 0.01, 0, 0.01, 0, 0, 0], rtol=0, atol=1e-15)
    arm = nedyn.lecture_arm()
    with pytest.raises(ValueError, match="com: expected 3 finite numbers"):
        nedyn.point_mass_direction([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="axes: expected 'world' or 'local'"):
        nedyn.payload_sensitivity(arm, [0, 0], [0, 0], [0, 0], axes="base")
    with pytest.raises(nedyn.ModelError, match="no body, joint or frame named 'hand'"):
        nedyn.payload_sensitivity(arm, [0, 0], [0, 0], [0, 0], frame="hand")
    with pytest.raises(ValueError, match="qd contains NaN"):
        nedyn.payload_sensitivity(arm, [0, 0], [np.nan, 0], [0, 0])
    with pytest.raises(ValueError, match="direction: expected 10 parameters"):
        nedyn.payload_sensitivity(arm, [0, 0], [0, 0], [0, 0]).along(np.ones(3))
    with pytest.raises(ValueError, match="loads: expected loads in 'world' axes"):
        sens = nedyn.payload_sensitivity(arm, [0, 0], [0, 0], [0, 0])
        sens.added_to(nedyn.joint_loads(arm, [0, 0], [0, 0], [0, 0], axes="local"), 1.0)
