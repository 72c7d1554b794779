"""robot.locked(): joints fixed at values, against Pinocchio's buildReducedModel and against the full model there."""

import re

import numpy as np
import pytest
from conftest import urdf_path

import nedyn

pin = pytest.importorskip("pinocchio")

FINGERS = {"panda_finger_joint1": 0.031, "panda_finger_joint2": 0.012}      # two different openings


@pytest.fixture(scope="module")
def panda():
    return nedyn.from_urdf(urdf_path("panda")).with_joint_params(viscous=0.0, coulomb=0.0)


def test_locked_fingers_match_pinocchios_reduced_model(panda, rng):
    arm = panda.locked(FINGERS)
    assert arm.n == 7 and arm.joint_names == panda.joint_names[:7] and arm.tips == ["panda_link7"]
    model = pin.buildModelFromUrdf(urdf_path("panda"))
    q_ref = pin.neutral(model)
    for name, value in FINGERS.items():
        q_ref[model.joints[model.getJointId(name)].idx_q] = value
    reduced = pin.buildReducedModel(model, [model.getJointId(n) for n in FINGERS], q_ref)
    data = reduced.createData()
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (20, 7)) for _ in range(3))
    q[:, 3] = rng.uniform(-3.0, -0.1, 20)          # inside joint 4's limits (as any would do: rnea has none)
    tau = nedyn.inverse_dynamics(arm, q, qd, qdd)
    M = nedyn.mass_matrix(arm, q)
    for k in range(20):
        expected = pin.rnea(reduced, data, q[k], qd[k], qdd[k])
        np.testing.assert_allclose(tau[k], expected, rtol=0, atol=1e-10 * np.abs(expected).max())
        np.testing.assert_allclose(M[k], pin.crba(reduced, data, q[k]), rtol=0, atol=1e-11)
    # the fingers' frames stay where they were, now fixed to the hand's body
    pin.framesForwardKinematics(reduced, data, q[0])
    for name in ("panda_leftfinger", "panda_rightfinger", "panda_hand_tcp"):
        np.testing.assert_allclose(nedyn.frame_pose(arm, q[0], name),
                                   data.oMf[reduced.getFrameId(name)].homogeneous, rtol=0, atol=1e-12)


def test_locked_model_equals_the_full_model_at_the_locked_values(panda, rng):
    arm = panda.locked(FINGERS)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (10, 7)) for _ in range(3))
    q[:, 3] = rng.uniform(-3.0, -0.1, 10)
    full = [np.column_stack([x, np.tile(v, (10, 1))]) for x, v in
            ((q, list(FINGERS.values())), (qd, [0.0, 0.0]), (qdd, [0.0, 0.0]))]
    tau_full = nedyn.inverse_dynamics(panda, *full)
    np.testing.assert_allclose(nedyn.inverse_dynamics(arm, q, qd, qdd), tau_full[:, :7], rtol=0, atol=1e-11)
    np.testing.assert_allclose(nedyn.gravity_torques(arm, q), nedyn.gravity_torques(panda, full[0])[:, :7],
                               rtol=0, atol=1e-11)
    # the total mass is kept (the fingers ride on link 7), and a payload on a finger's frame lands the same
    assert sum(b.mass for b in arm.bodies) == pytest.approx(sum(b.mass for b in panda.bodies), rel=1e-14)
    loaded_full = panda.with_payload(0.4, (0.0, 0.01, 0.02), frame="panda_leftfinger")
    loaded_arm = arm.with_payload(0.4, (0.0, 0.01, 0.02), frame="panda_leftfinger")
    np.testing.assert_allclose(nedyn.inverse_dynamics(loaded_arm, q, qd, qdd),
                               nedyn.inverse_dynamics(loaded_full, *full)[:, :7], rtol=0, atol=1e-11)


def test_a_locked_revolute_joint_mid_chain(rng):
    """Locking the UR5's elbow at 0.7 rad: the forearm becomes part of the upper arm, the wrist hangs from it."""
    ur5 = nedyn.from_urdf(urdf_path("ur5")).with_joint_params(viscous=0.0, coulomb=0.0)
    four = ur5.locked({"elbow_joint": 0.7, "wrist_3_joint": -0.4})
    assert four.joint_names == ["shoulder_pan_joint", "shoulder_lift_joint", "wrist_1_joint", "wrist_2_joint"]
    q, qd, qdd = (rng.uniform(-2, 2, (10, 4)) for _ in range(3))
    fill = [np.insert(x, 2, v, axis=1) for x, v in ((q, 0.7), (qd, 0.0), (qdd, 0.0))]
    fill = [np.column_stack([x, np.full(10, v)]) for x, v in zip(fill, (-0.4, 0.0, 0.0), strict=True)]
    tau = nedyn.inverse_dynamics(ur5, *fill)
    np.testing.assert_allclose(nedyn.inverse_dynamics(four, q, qd, qdd), tau[:, [0, 1, 3, 4]], rtol=0, atol=1e-10)
    np.testing.assert_allclose(nedyn.frame_pose(four, q, "tool0"), nedyn.frame_pose(ur5, fill[0], "tool0"),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("values, message", [
    ({"panda_finger_joint9": 0.01}, "lock: robot 'panda' has no joint 'panda_finger_joint9' (joints: panda_joint1"),
    ({"panda_finger_joint1": 0.2}, "lock: joint 'panda_finger_joint1' at 0.2 m is outside its limits [0, 0.04] m"),
    ({"panda_finger_joint1": "0.01"}, "lock: joint 'panda_finger_joint1': expected a number (rad or m), got '0.01'"),
    ({"panda_finger_joint1": float("nan")}, "lock: joint 'panda_finger_joint1' at nan m is outside its limits"),
])
def test_bad_locks_name_the_joint(panda, values, message):
    with pytest.raises(nedyn.ModelError) as info:
        panda.locked(values)
    assert message in str(info.value)


def test_locking_a_mimic_leader_locks_its_follower():
    from nedyn import Mimic

    tree = nedyn.from_dh([nedyn.DHLink(a=0.5, alpha=0.3, mass=1.0, com=(-0.2, 0, 0)),
                          nedyn.DHLink(a=0.4, alpha=-0.7, mass=2.0, com=(-0.1, 0.05, 0)),
                          nedyn.DHLink(a=0.3, mass=0.5, com=(-0.1, 0, 0.02))])
    names = tree.joint_names
    constrained = tree.replace(mimic=(Mimic(names[2], names[1], multiplier=-2.0, offset=0.1),))
    locked = constrained.locked({names[1]: 0.3})
    # the follower sits where its rule puts it: -2 * 0.3 + 0.1 = -0.5, the same model as locking both by hand
    by_hand = tree.locked({names[1]: 0.3, names[2]: -0.5})
    q, qd, qdd = np.array([0.7]), np.array([-0.4]), np.array([1.1])
    assert locked.n == 1 and not locked.mimic
    np.testing.assert_allclose(nedyn.inverse_dynamics(locked, q, qd, qdd),
                               nedyn.inverse_dynamics(by_hand, q, qd, qdd), rtol=1e-13, atol=1e-13)
    with pytest.raises(nedyn.ModelError, match=re.escape(f"mimic joint '{names[2]}' follows '{names[1]}'; lock")):
        constrained.locked({names[2]: 0.1})
    with pytest.raises(nedyn.ModelError, match=r"follows .* to -0\.5, not 0"):
        constrained.locked({names[1]: 0.3, names[2]: 0.0})
