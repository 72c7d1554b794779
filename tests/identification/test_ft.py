"""A payload from a wrist force/torque sensor, against a simulated sensor: the frame's motion from Pinocchio and the
load's Newton-Euler equations written here; 10 s at 500 Hz, white noise of 0.5 % of each channel's range and a
constant bias on all six channels: mass within 0.2 %, centre of mass within 1 mm, inertia within 5 % of its
largest principal moment -- on the UR5 (tool0) and on the Panda (panda_link8, fingers locked)."""

import numpy as np
import payload_cases as cases
import pytest
from conftest import pin_config, urdf_path

import nedyn

pin = pytest.importorskip("pinocchio")

RATE = 500.0
BIAS = np.array([2.0, -1.5, 3.0, 0.15, -0.2, 0.1])         # N, N m
FINGERS = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}


def sensor_wrench(model, frame, q, qd, qdd, mass, com, inertia):
    """The wrench the sensor exerts on a rigid load (sensor axes, about the sensor frame's origin), and its frame's
    world orientation and position: Newton and Euler for the load at the frame's motion from Pinocchio."""
    data = model.createData()
    fid = model.getFrameId(frame)
    out, R, p = np.empty((q.shape[0], 6)), np.empty((q.shape[0], 3, 3)), np.empty((q.shape[0], 3))
    for k in range(q.shape[0]):
        pin.forwardKinematics(model, data, pin_config(model, q[k]), qd[k], qdd[k])
        pin.updateFramePlacements(model, data)
        v = pin.getFrameVelocity(model, data, fid, pin.LOCAL)
        a = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL)
        R[k], p[k] = data.oMf[fid].rotation, data.oMf[fid].translation
        w, wd = v.angular, a.angular
        g = R[k].T @ model.gravity.linear
        acc_c = a.linear + np.cross(wd, com) + np.cross(w, np.cross(w, com))
        f = mass * (acc_c - g)
        out[k] = np.concatenate([f, inertia @ wd + np.cross(w, inertia @ w) + np.cross(com, f)])
    return out, R, p


def noisy(wrench, rng):
    span = wrench.max(axis=0) - wrench.min(axis=0)
    return wrench + BIAS + 0.005 * span * rng.normal(size=wrench.shape)


def check(est, inertia=cases.INERTIA):
    assert est.fit_ok, est.warnings
    assert abs(est.mass - cases.MASS) / cases.MASS < 2e-3, est.mass
    assert np.abs(est.com - cases.COM).max() < 1e-3, est.com
    assert np.abs(est.inertia - inertia).max() < 0.05 * np.linalg.eigvalsh(inertia).max(), est.inertia


@pytest.fixture(scope="module")
def ur5_sensor():
    path = urdf_path("ur5")
    ur5 = nedyn.from_urdf(path)
    traj = cases.excitation(ur5, 0)
    t = np.arange(round(cases.DURATION * RATE) + 1) / RATE
    q, qd, qdd = traj(t)
    wrench, R, p = sensor_wrench(pin.buildModelFromUrdf(path), "tool0", q, qd, qdd, cases.MASS, cases.COM,
                                 cases.INERTIA)
    return ur5, t, q, wrench, R, p


def test_ur5_wrist_sensor(ur5_sensor):
    ur5, t, q, wrench, _, _ = ur5_sensor
    est = nedyn.identify_payload_ft(t, noisy(wrench, np.random.default_rng(0)), robot=ur5, q=q, frame="tool0")
    check(est)
    assert est.frame == "tool0" and est.body_name == "wrist_3_link"
    np.testing.assert_allclose([est.diagnostics["bias"][c] for c in ("fx", "fy", "fz", "nx", "ny", "nz")], BIAS,
                               atol=0.05 * np.abs(BIAS).max())
    # load data from it, in the frame it was measured in
    assert est.to_load_data("ur").fields["mass"] == pytest.approx(est.mass)


def test_orientation_and_position_instead_of_the_robot(ur5_sensor):
    _, t, _, wrench, R, p = ur5_sensor
    est = nedyn.identify_payload_ft(t, noisy(wrench, np.random.default_rng(1)), orientation=R, position=p)
    check(est)
    assert est.frame == "sensor"


def test_a_sensor_of_the_opposite_sign(ur5_sensor):
    ur5, t, q, wrench, _, _ = ur5_sensor
    flipped = -noisy(wrench, np.random.default_rng(2))            # the wrench the load exerts on the sensor
    with pytest.raises(ValueError, match=r"the fitted mass is -\d.* kg: the sensor reports the opposite sign.*sign=-1"):
        nedyn.identify_payload_ft(t, flipped, robot=ur5, q=q, frame="tool0")
    check(nedyn.identify_payload_ft(t, flipped, robot=ur5, q=q, frame="tool0", sign=-1))


def test_panda_wrist_sensor_with_the_fingers_locked():
    path = urdf_path("panda")
    arm = nedyn.from_urdf(path).locked(FINGERS)
    traj = nedyn.excitation_trajectory(arm, cases.DURATION, seed=1, frame="panda_link8", iterations=10)
    t = np.arange(round(cases.DURATION * RATE) + 1) / RATE
    q, qd, qdd = traj(t)
    full = [np.column_stack([x, np.tile(v, (t.size, 1))]) for x, v in
            ((q, list(FINGERS.values())), (qd, [0.0, 0.0]), (qdd, [0.0, 0.0]))]
    wrench, _, _ = sensor_wrench(pin.buildModelFromUrdf(path), "panda_link8", *full, cases.MASS, cases.COM,
                                 cases.INERTIA)
    est = nedyn.identify_payload_ft(t, noisy(wrench, np.random.default_rng(3)), robot=arm, q=q, frame="panda_link8")
    check(est)


def test_an_ft_log_without_orientation_or_robot_is_refused(ur5_sensor):
    _, t, _, wrench, _, _ = ur5_sensor
    with pytest.raises(ValueError, match="an F/T log needs the sensor's orientation: give orientation="):
        nedyn.identify_payload_ft(t, wrench)


def test_a_bag_with_a_wrench_topic_and_an_rtde_file_with_actual_tcp_force(ur5_sensor, tmp_path):
    """read_log takes the wrench from a bag's WrenchStamped topic (sensor axes) and from RTDE's actual_TCP_force
    (the base's axes), and identify_payload_ft takes the Log."""
    from bags import write_joint_states
    from rtde_files import write_rtde

    ur5, t, q, wrench, R, _ = ur5_sensor
    measured = noisy(wrench, np.random.default_rng(4))
    stamps = (1_700_000_000 + t) * 1e9
    bag = write_joint_states(tmp_path / "ft", stamps.astype(np.int64), [list(ur5.joint_names)] * t.size, q,
                             wrench=("/ft_sensor/wrench", "tool0", stamps.astype(np.int64), measured))
    log = nedyn.read_log(str(bag), robot=ur5, torque_source="none")
    assert log.wrench.shape == (t.size, 6) and log.wrench_axes == "sensor" and log.wrench_frame == "tool0"
    check(nedyn.identify_payload_ft(log, robot=ur5, frame="tool0"))
    # RTDE: force and moment at the TCP in the base's axes
    world = np.concatenate([np.einsum("nij,nj->ni", R, measured[:, :3]), np.einsum("nij,nj->ni", R, measured[:, 3:])],
                           axis=1)
    path = write_rtde(tmp_path / "ft.csv", dict(timestamp=t, actual_q=q, actual_TCP_force=world))
    log = nedyn.read_log(path, robot=ur5, torque_source="none")
    assert log.wrench_axes == "world"
    check(nedyn.identify_payload_ft(log, robot=ur5, frame="tool0"))
