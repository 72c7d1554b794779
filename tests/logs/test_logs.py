"""nedyn.read_log: tables by convention and by pattern, UR's RTDE recorder, ROS 2 bags, degrees, resampling."""

import re

import numpy as np
import pytest
from bags import write_joint_states

import nedyn
from nedyn.errors import DataFileError

N = 200


def _table(path, header, rows, sep=","):
    path.write_text(sep.join(header) + "\n" + "\n".join(sep.join(repr(float(v)) for v in r) for r in rows) + "\n")
    return str(path)


@pytest.fixture
def arm():
    return nedyn.planar_2r()


@pytest.fixture
def motion():
    t = np.arange(N) * 0.002
    q = np.column_stack([np.sin(t), np.cos(2 * t)])
    return t, q, np.column_stack([np.cos(t), -2 * np.sin(2 * t)]), np.column_stack([3 * t, -t])


def test_named_columns_in_any_order_are_put_in_the_robots(tmp_path, arm, motion):
    t, q, _qd, tau = motion
    j1, j2 = arm.joint_names
    path = _table(tmp_path / "a.tsv", ["t", f"tau_{j2}", f"q_{j2}", f"tau_{j1}", f"q_{j1}"],
                  np.column_stack([t, tau[:, 1], q[:, 1], tau[:, 0], q[:, 0]]), sep="\t")
    log = nedyn.read_log(path, robot=arm)
    np.testing.assert_array_equal(log.q, q)
    np.testing.assert_array_equal(log.tau, tau)
    assert log.qd is None and log.qdd is None and log.joint_names == (j1, j2)
    # without a robot the log's own order and names are kept
    raw = nedyn.read_log(path)
    assert raw.joint_names == (j2, j1)
    np.testing.assert_array_equal(raw.q, q[:, ::-1])
    np.testing.assert_array_equal(raw.for_robot(arm).q, q)


def test_patterns_numbered_from_zero_or_named(tmp_path, arm, motion):
    t, q, qd, tau = motion
    path = _table(tmp_path / "p.csv", ["stamp", "pos1", "pos0", "vel0", "vel1", "eff0", "eff1"],
                  np.column_stack([t, q[:, 1], q[:, 0], qd, tau]))
    log = nedyn.read_log(path, robot=arm, columns={"t": "stamp", "q": "pos*", "qd": "vel*", "tau": "eff*"})
    np.testing.assert_array_equal(log.q, q)
    np.testing.assert_array_equal(log.qd, qd)
    j1, j2 = arm.joint_names
    path = _table(tmp_path / "n.csv", ["t", f"{j2}.angle", f"{j1}.angle", f"{j1}.torque", f"{j2}.torque"],
                  np.column_stack([t, q[:, 1], q[:, 0], tau]))
    log = nedyn.read_log(path, robot=arm, columns={"q": "*.angle", "tau": "*.torque"})
    np.testing.assert_array_equal(log.q, q)
    log = nedyn.read_log(path, robot=arm, columns={"q": [f"{j1}.angle", f"{j2}.angle"], "tau": "*.torque"})
    np.testing.assert_array_equal(log.q, q)


RTDE_VECTORS = ("target_q", "actual_q", "actual_qd", "target_moment", "actual_current")


def _rtde(path, t, q, qd, tau, vectors=RTDE_VECTORS):
    """The RTDE recorder's layout: space-separated, 'timestamp', vector fields as name_0 .. name_5."""
    data = {"target_q": q + 1e-3, "actual_q": q, "actual_qd": qd, "target_moment": tau, "actual_current": tau / 10,
            "actual_current_as_torque": tau + 0.5}
    header = ["timestamp"] + [f"{v}_{j}" for v in vectors for j in range(6)]
    rows = np.column_stack([t] + [data[v] for v in vectors])
    return _table(path, header, rows, sep=" ")


def test_ur_rtde_recording(tmp_path):
    ur5 = nedyn.from_urdf(__import__("conftest").urdf_path("ur5"))
    t = 1234.5 + np.arange(N) * 0.002
    rng = np.random.default_rng(0)
    q, qd, tau = rng.normal(size=(3, N, 6))
    path = _rtde(tmp_path / "robot_data.csv", t, q, qd, tau)
    for fmt in ("ur-rtde", None):            # named, or recognised by its header
        # target_moment is the controller's model torque: only when asked for, and said so
        with pytest.raises(DataFileError, match="target_moment_\\* is the controller's model torque"):
            nedyn.read_log(path, robot=ur5, format=fmt)
        log = nedyn.read_log(path, robot=ur5, format=fmt, torque_source="model")
        np.testing.assert_array_equal(log.t, t)
        np.testing.assert_array_equal(log.q, q)
        np.testing.assert_array_equal(log.qd, qd)
        np.testing.assert_array_equal(log.tau, tau)
        assert log.joint_names == tuple(ur5.joint_names) and "target_moment_*" in log.notes[0]
        assert log.torque_source == "model" and "MODEL torque" in log.notes[-1]
    # measured torques are preferred when recorded
    path = _rtde(tmp_path / "new.csv", t, q, qd, tau, RTDE_VECTORS + ("actual_current_as_torque",))
    log = nedyn.read_log(path, format="ur-rtde")
    np.testing.assert_array_equal(log.tau, tau + 0.5)
    assert log.torque_source == "measured"
    # currents alone are not torques, mapped explicitly or not ...
    path = _rtde(tmp_path / "amps.csv", t, q, qd, tau, ("actual_q", "actual_qd", "actual_current"))
    for columns in (None, {"tau": "actual_current_*"}):
        with pytest.raises(DataFileError, match="actual_current_\\* are motor currents in A: give each joint's"):
            nedyn.read_log(path, format="ur-rtde", columns=columns)
    # ... until their torque constants are given (N m per A at the joint)
    log = nedyn.read_log(path, format="ur-rtde", columns={"tau": "actual_current_*"}, torque_constant=10.0)
    np.testing.assert_allclose(log.tau, tau, rtol=1e-15)
    assert log.torque_source == "current"
    # an RTDE file is six joints numbered from 0: a two-joint robot is refused, naming the first extra column
    with pytest.raises(DataFileError,
                       match=r"column 'actual_q_2': robot .* has 2 joints \('actual_q_0'\.\.'actual_q_1'\)"):
        nedyn.read_log(path, robot=nedyn.planar_2r(), format="ur-rtde", columns={"tau": "actual_current_*"})


@pytest.mark.parametrize("header, message", [
    (["t", "q1", "q2", "q3", "tau1", "tau2"], "column 'q3': robot .* has 2 joints"),
    (["t", "q1", "q_wrist", "tau1", "tau2"], "column 'q_wrist': robot .* has no joint 'wrist'"),
    (["t", "q1", "q2", "tau1"], "missing column 'tau2' \\(or 'tau_joint2'\\) for joint 2 of 2"),
    (["t", "q1", "q2"], "missing column 'tau1'"),
    (["time_s", "q1", "q2", "tau1", "tau2"], "missing column 't' \\(time stamps in s; or name it"),
    (["t", "q1", "q2", "qdd1", "qdd2", "tau1", "tau2"], "qdd columns without qd"),
])
def test_columns_that_do_not_fit_the_robot(tmp_path, arm, header, message):
    path = _table(tmp_path / "x.csv", header, np.arange(3 * len(header)).reshape(3, -1) + 1.0)
    with pytest.raises(DataFileError, match=message):
        nedyn.read_log(path, robot=arm)


def test_time_must_increase_or_be_resampled(tmp_path, arm, motion):
    t, q, _, tau = motion
    t = t.copy()
    t[[40, 41]] = t[[41, 40]]
    path = _table(tmp_path / "swap.csv", ["t", "q1", "q2", "tau1", "tau2"], np.column_stack([t, q, tau]))
    with pytest.raises(DataFileError, match=r"swap\.csv:43:1: column 't': time stamp .* does not follow .*--resample"):
        nedyn.read_log(path, robot=arm)
    log = nedyn.read_log(path, robot=arm, resample=500)
    assert log.resampling["sorted"] == 2 and "2 samples out of order were sorted" in log.notes[-1]


def test_degrees_convert_only_revolute_joints(tmp_path, motion):
    scara = nedyn.from_dh([nedyn.DHLink(a=0.4, mass=1.0), nedyn.DHLink(kind="prismatic", mass=1.0)])
    t, q, qd, tau = motion
    path = _table(tmp_path / "deg.csv", ["t", "q1", "q2", "qd1", "qd2", "tau1", "tau2"],
                  np.column_stack([t, q, qd, tau]))
    log = nedyn.read_log(path, robot=scara, degrees=True)
    np.testing.assert_allclose(log.q, q * [np.pi / 180, 1.0], rtol=1e-15)
    np.testing.assert_allclose(log.qd, qd * [np.pi / 180, 1.0], rtol=1e-15)
    np.testing.assert_array_equal(log.tau, tau)
    with pytest.raises(ValueError, match="degrees=True: give the robot"):
        nedyn.read_log(path, degrees=True)
    with pytest.raises(ValueError, match="degrees: expected True or False, got 'deg'"):
        nedyn.read_log(path, robot=scara, degrees="deg")


def test_resampling_jittery_stamps_recovers_the_signal_and_says_how_far_it_moved_them(tmp_path, arm):
    rng = np.random.default_rng(3)
    step = 0.004
    t = np.arange(500) * step + rng.uniform(-0.4, 0.4, 500) * step         # jitter up to 40 % of the period
    q = np.column_stack([np.sin(2 * t), 0.3 * np.cos(3 * t)])
    tau = np.column_stack([t, 2 * t])                                       # linear: interpolated exactly
    path = _table(tmp_path / "j.csv", ["t", "q1", "q2", "tau1", "tau2"], np.column_stack([t, q, tau]))
    log = nedyn.read_log(path, robot=arm, resample=250)
    grid = t[0] + np.arange(log.t.size) / 250
    np.testing.assert_allclose(log.t, grid, rtol=0, atol=1e-12)
    assert log.t[-1] <= t[-1]
    np.testing.assert_allclose(log.q, np.column_stack([np.sin(2 * grid), 0.3 * np.cos(3 * grid)]), atol=1e-8)
    np.testing.assert_allclose(log.tau, np.column_stack([grid, 2 * grid]), atol=1e-12)
    # how far the stamps moved: the distance of each original stamp to its nearest grid point (the tail
    # after the last grid point, less than one step, is dropped rather than moved)
    inside = t[t <= log.t[-1]]
    shift = np.abs((inside - t[0]) * 250 - np.rint((inside - t[0]) * 250)) / 250
    assert log.resampling["max_shift"] == pytest.approx(shift.max(), abs=1e-12)
    assert log.resampling["rms_shift"] == pytest.approx(np.sqrt(np.mean(shift ** 2)), abs=1e-12)
    assert f"up to {1e3 * shift.max():.3g} ms" in log.notes[-1]


def test_resampling_reports_a_gap(arm):
    t = np.concatenate([np.arange(100), np.arange(130, 200)]) * 0.002
    log = nedyn.Log(t=t, q=np.zeros((t.size, 2)), tau=np.zeros((t.size, 2))).resample(rate=500)
    assert log.t.size == 200 and "a gap of 62 ms after t = 0.198 s was bridged" in log.notes[-1]
    with pytest.raises(ValueError, match="positive number of Hz"):
        log.resample(rate=-1)


@pytest.mark.parametrize("rate, samples", [(1e6, "1e+07"), (2e5 + 1, "2e+06"), (1e308, "inf")])
def test_resampling_to_more_samples_than_a_log_holds_is_refused_before_any_work(rate, samples):
    t = np.arange(11) * 1.0                  # 10 s
    log = nedyn.Log(t=t, q=np.zeros((11, 2)), tau=np.zeros((11, 2)))
    message = (f"resample: {rate:g} Hz over the log's 10 s is {samples} samples, more than the 2,000,000 a resampled "
               "log holds; resample at a lower rate")
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        log.resample(rate=rate)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_ros2_bag_joints_matched_by_name(tmp_path, arm, motion, storage):
    t, q, qd, tau = motion
    j1, j2 = arm.joint_names
    rng = np.random.default_rng(1)
    stamps = 1_700_000_000_000_000_000 + np.round(t * 1e9).astype(np.int64) + rng.integers(-300_000, 300_000, N)
    flip = rng.random(N) < 0.5              # each message lists the joints in its own order
    names = [[j2, j1] if f else [j1, j2] for f in flip]

    def order(x):
        return np.where(flip[:, None], x[:, ::-1], x)

    bag = write_joint_states(tmp_path / "bag", stamps, names, order(q), order(qd), order(tau), storage=storage,
                             extra=("finger_joint", 0.02))
    suffix = ".mcap" if storage == "mcap" else ".db3"
    for path in (bag, bag / f"bag{suffix}"):           # the folder, or its storage file
        log = nedyn.read_log(str(path), robot=arm)
        np.testing.assert_array_equal(log.q, q)
        np.testing.assert_array_equal(log.qd, qd)
        np.testing.assert_array_equal(log.tau, tau)
        np.testing.assert_allclose(log.t, (stamps - stamps[0]) * 1e-9, rtol=0, atol=1e-12)
        assert "joints left out: finger_joint" in log.notes[0]
    with pytest.raises(DataFileError, match="no topic '/robot/joint_states' in the bag \\(topics: /joint_states"):
        nedyn.read_log(str(bag), robot=arm, topic="/robot/joint_states")
    with pytest.raises(DataFileError,
                       match=r"has no joint 'joint9' of robot .*the log's joints: joint1, joint2, finger_joint"):
        nedyn.read_log(str(bag), robot=nedyn.planar_2r().replace(
            bodies=(arm.bodies[0], arm.bodies[1].replace(joint="joint9"))))


def test_ros2_stamps_out_of_order(tmp_path, arm, motion):
    t, q, _, tau = motion
    stamps = np.round(t * 1e9).astype(np.int64) + 10 ** 9
    recorded = stamps + 1_000_000            # the bag keeps messages in the order they arrived ...
    stamps[[10, 11]] = stamps[[11, 10]]      # ... which need not be the order they were measured in
    bag = write_joint_states(tmp_path / "b", stamps, [list(arm.joint_names)] * N, q, effort=tau, recorded_ns=recorded)
    with pytest.raises(DataFileError, match=r"/joint_states message 11: stamp .* does not follow .*--resample"):
        nedyn.read_log(str(bag), robot=arm)
    log = nedyn.read_log(str(bag), robot=arm, resample=500)
    assert log.qd is None and log.resampling["sorted"] == 2
    expected = q.copy()
    expected[[10, 11]] = expected[[11, 10]]  # the values measured at each stamp, back in time order
    np.testing.assert_allclose(log.q, expected, atol=1e-12)
