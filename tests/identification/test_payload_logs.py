"""Identification from logs as robots write them: a ROS 2 bag (joints shuffled per message, jittery stamps)
gives the same estimate as the equivalent CSV; an RTDE recording is read as such."""

import numpy as np
import payload_cases as cases
import pytest
from bags import write_joint_states
from conftest import urdf_path

import nedyn
from nedyn.identification import experiment


@pytest.fixture(scope="module")
def ur5():
    return nedyn.from_urdf(urdf_path("ur5"))


@pytest.fixture(scope="module")
def jittery(ur5):
    """4 s at 250 Hz whose stamps jitter by up to 0.8 ms (20 % of the period), 1 % torque noise."""
    rng = np.random.default_rng(21)
    traj = nedyn.excitation_trajectory(ur5, 4.0, seed=4, iterations=2)
    stamps = 1_700_000_000 * 10 ** 9 + np.arange(1001) * 4_000_000 + rng.integers(-800_000, 800_000, 1001)
    t = (stamps - stamps.min()) * 1e-9                 # what a reader makes of the stamps
    q, qd, qdd = traj(t)
    tau = nedyn.inverse_dynamics(ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA), q, qd, qdd)
    tau = tau + 0.01 * np.sqrt(np.mean(tau ** 2, axis=0)) * rng.normal(size=tau.shape)
    return stamps, t, q, qd, tau


def test_ros2_bag_with_shuffled_joints_equals_the_csv(ur5, jittery, tmp_path):
    stamps, t, q, qd, tau = jittery
    rng = np.random.default_rng(0)
    names = np.array(ur5.joint_names)
    perms = [rng.permutation(ur5.n) for _ in stamps]
    bag = write_joint_states(tmp_path / "bag", stamps, [list(names[p]) for p in perms],
                             np.array([q[k, p] for k, p in enumerate(perms)]),
                             np.array([qd[k, p] for k, p in enumerate(perms)]),
                             np.array([tau[k, p] for k, p in enumerate(perms)]), extra=("gripper_finger_joint", 0.04))
    csv = tmp_path / "same.csv"
    header = ["t"] + [f"{x}_{j}" for x in ("q", "qd", "tau") for j in names]
    rows = np.column_stack([t, q, qd, tau])
    csv.write_text(",".join(header) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
    from_bag = nedyn.read_log(str(bag), robot=ur5, resample=250)
    from_csv = nedyn.read_log(str(csv), robot=ur5, resample=250)
    np.testing.assert_array_equal(from_bag.t, from_csv.t)
    for name in ("q", "qd", "tau"):
        np.testing.assert_allclose(getattr(from_bag, name), getattr(from_csv, name), rtol=0, atol=1e-12)
    a, b = nedyn.identify_payload(ur5, from_bag), nedyn.identify_payload(ur5, from_csv)
    assert a.mass == pytest.approx(b.mass, rel=1e-9)
    np.testing.assert_allclose(a.com, b.com, rtol=0, atol=1e-11)
    np.testing.assert_allclose(a.inertia, b.inertia, rtol=0, atol=1e-10)
    # and resampling made the jittery log usable: the estimate is the payload
    assert a.fit_ok and abs(a.mass - cases.MASS) / cases.MASS < 5e-3
    assert np.abs(a.com - cases.COM).max() < 1e-3
    assert any("stamps moved by up to" in note for note in a.notes)
    # without resampling the uneven stamps are refused, saying what to do
    with pytest.raises(ValueError, match=r"uneven time stamps.*resample=RATE"):
        nedyn.identify_payload(ur5, nedyn.read_log(str(bag), robot=ur5))


def test_rtde_recording_identified(ur5, tmp_path):
    traj = nedyn.excitation_trajectory(ur5, 4.0, seed=4, iterations=2)
    t, q, qd, _, tau = experiment.measure(ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA), traj, 500, 0.01,
                                          0.0, np.random.default_rng(2))
    header = (["timestamp"] + [f"actual_q_{j}" for j in range(6)] + [f"actual_qd_{j}" for j in range(6)]
              + [f"actual_current_as_torque_{j}" for j in range(6)])       # the measured torque (software 5.23+)
    rows = np.column_stack([812.25 + t, q, qd, tau])
    path = tmp_path / "robot_data.csv"
    path.write_text(" ".join(header) + "\n" + "\n".join(" ".join(f"{v:.12g}" for v in r) for r in rows) + "\n")
    log = nedyn.read_log(str(path), robot=ur5, format="ur-rtde")
    est = nedyn.identify_payload(ur5, log)
    assert est.fit_ok and abs(est.mass - cases.MASS) / cases.MASS < 2e-3
    assert "qd given, qdd estimated from it" in " ".join(est.notes)
