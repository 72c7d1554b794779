"""The workspace envelope against the planar arm's closed form; sampling, refinement and bad input."""

import numpy as np
import pytest

import nedyn
from nedyn.design import chunk_worst, load_envelope

M1, M2, L1, L2, G = 2.0, 1.0, 1.0, 0.8, 9.81


def lecture_arm():
    return nedyn.planar_2r(m1=M1, m2=M2, l1=L1, l2=L2)


def worst_joint1_torque(a1, a2):
    """At rest (qd = 0): tau1 = M11(q2) a1 + M12(q2) a2 + g1(q1, q2); all three peak with the arm
    stretched out horizontally (q = 0) and both accelerations at their bounds."""
    lc1, lc2 = L1 / 2, L2 / 2
    i1, i2 = M1 * L1 ** 2 / 12, M2 * L2 ** 2 / 12
    m11 = i1 + i2 + M1 * lc1 ** 2 + M2 * (L1 ** 2 + lc2 ** 2 + 2 * L1 * lc2)
    m12 = i2 + M2 * (lc2 ** 2 + L1 * lc2)
    gravity = (M1 * lc1 + M2 * (L1 + lc2)) * G
    return m11 * a1 + m12 * a2 + gravity


def test_envelope_finds_the_closed_form_worst_torque():
    env = load_envelope(lecture_arm(), samples=4096, qd_max=0.0, qdd_max=[3.0, 5.0], seed=1, chunk_size=1024)
    expected = worst_joint1_torque(3.0, 5.0)
    assert env.peak_torque[0] == pytest.approx(expected, rel=1e-3)
    assert env.peak_torque[0] <= expected * (1 + 1e-9)              # never above what the box allows
    assert env.sampled["torque"][0] < env.peak_torque[0]             # the refinement reached the corner
    q, qd, qdd = env.worst_state("torque", "joint1")
    assert np.all(qd == 0) and np.all(np.abs(qdd) <= [3.0, 5.0])
    assert nedyn.inverse_dynamics(lecture_arm(), q, qd, qdd)[0] == pytest.approx(env.peak_torque[0] * np.sign(qdd[0]))


def test_same_seed_same_answer_other_seed_other_samples():
    kw = dict(samples=3000, qd_max=[1.0, 2.0], qdd_max=4.0, chunk_size=512, refine=False)
    first, again = load_envelope(lecture_arm(), seed=5, **kw), load_envelope(lecture_arm(), seed=5, **kw)
    other = load_envelope(lecture_arm(), seed=6, **kw)
    assert np.array_equal(first.states, again.states) and np.array_equal(first.peak_radial, again.peak_radial)
    assert not np.array_equal(first.states, other.states)


def test_chunk_worst_is_the_largest_of_the_world_axes_components():
    ur5 = nedyn.from_urdf(__import__("conftest").urdf_path("ur5"))
    rng = np.random.default_rng(11)
    q, qd, qdd = (rng.uniform(-3, 3, (500, 6)) for _ in range(3))
    offset = np.linspace(0.0, 0.05, 6)
    values, index = chunk_worst(ur5, q, qd, qdd, offset)
    parts = nedyn.joint_loads(ur5, q, qd, qdd, axes="world").components(offset, robot=ur5, q=q)
    for k, x in enumerate((np.abs(parts.torque), np.abs(parts.axial), parts.radial, parts.tilting)):
        np.testing.assert_allclose(values[k], x.max(axis=0), rtol=1e-12)
        np.testing.assert_allclose(x[index[k], np.arange(6)], x.max(axis=0), rtol=1e-12)


def test_payload_as_a_spec_or_a_tuple_on_a_frame():
    ur5 = nedyn.from_urdf(__import__("conftest").urdf_path("ur5"))
    kw = dict(samples=512, qdd_max=2.0, chunk_size=256, refine=False)
    bare = load_envelope(ur5, **kw)
    spec = load_envelope(ur5, payload="m=5,com=0,0,0.1,frame=tool0", **kw)
    tuple_ = load_envelope(ur5, payload=(5.0, [0, 0, 0.1], None, "tool0"), **kw)
    assert np.array_equal(spec.peak_torque, tuple_.peak_torque)
    assert np.all(spec.peak_torque[1:4] > bare.peak_torque[1:4])
    assert list(spec.table()["joint"]) == ur5.joint_names


def test_table_csv_and_report(tmp_path):
    env = load_envelope(lecture_arm(), samples=256, qd_max=1.0, qdd_max=1.0, chunk_size=256)
    path = tmp_path / "env.csv"
    env.to_csv(str(path))
    lines = path.read_text().splitlines()
    assert lines[0] == ("joint,peak_torque,peak_axial,peak_radial,peak_tilting,peak_drive_torque,gap_torque,gap_axial,"
                        "gap_radial,gap_tilting,gap_drive_torque") and lines[1].startswith("joint1,")
    assert float(lines[1].split(",")[1]) == pytest.approx(env.peak_torque[0], rel=1e-9)
    with pytest.raises(FileExistsError):
        env.to_csv(str(path))
    assert "| joint1 |" in env.report()


@pytest.mark.parametrize("kwargs, message", [
    (dict(qd_max=1.0), "qdd_max: required"),
    (dict(qdd_max=1.0), "qd_max: joint 'joint1' has no velocity limit"),
    (dict(qd_max=1.0, qdd_max=-1.0), "qdd_max: must be finite and non-negative"),
    (dict(qd_max=1.0, qdd_max=[1.0, 2.0, 3.0]), "qdd_max: expected one value or 2 values"),
    (dict(qd_max=1.0, qdd_max=1.0, q_range=[[0, 1], [1, 1]]), "q_range: joint 'joint2': lower 1 >= upper 1"),
    (dict(qd_max=1.0, qdd_max=1.0, q_range=[[0, 1]]), r"q_range: expected shape \(2, 2\)"),
    (dict(qd_max=1.0, qdd_max=1.0, samples=0), "samples: expected at least 1"),
    (dict(qd_max=1.0, qdd_max=1.0, samples=2.5), "samples: expected a whole number"),
    (dict(qd_max=1.0, qdd_max=1.0, chunk_size=1000), "chunk_size: expected a power of two"),
    (dict(qd_max=1.0, qdd_max=1.0, payload="m=-1"), "payload: m must be one non-negative number"),
])
def test_bad_input_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        load_envelope(lecture_arm(), **kwargs)


def test_unlimited_prismatic_joint_needs_a_range():
    slider = nedyn.Robot(bodies=(nedyn.Body("s", "slide", -1, joint_type="prismatic", mass=1.0),), name="slider")
    with pytest.raises(ValueError, match="q_range: joint 'slide' is prismatic without position limits"):
        load_envelope(slider, qd_max=1.0, qdd_max=1.0)
    env = load_envelope(slider, samples=64, qd_max=1.0, qdd_max=2.0, q_range=[[0, 0.5]], chunk_size=64)
    assert env.peak_torque[0] == pytest.approx(1.0 * (9.81 + 2.0), rel=1e-9)    # axis z against gravity


def test_the_compiled_reduction_equals_the_split_of_every_sample():
    """worst_bearing_loads (reduced in the kernel, in chunks on threads) against the bearing split of each
    sample in numpy, on a tree with prismatic fingers (the Panda) and a count that is not a multiple of 8."""
    from nedyn.design.envelope_search import sample_values

    panda = nedyn.from_urdf(__import__("conftest").urdf_path("panda"))
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-2, 2, (3001, panda.n)) for _ in range(3))
    offset = np.linspace(0.0, 0.04, panda.n)
    before = nedyn.get_num_threads()
    try:
        nedyn.set_num_threads(2)
        values, index = chunk_worst(panda, q, qd, qdd, offset)
    finally:
        nedyn.set_num_threads(before)
    every = sample_values(panda, q, qd, qdd, offset)          # (4, n, samples), numpy
    np.testing.assert_allclose(values, every.max(axis=2), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(index, np.argmax(every, axis=2))


def test_on_a_six_joint_arm_two_seeds_agree_and_more_samples_never_lower_a_worst_value():
    """The UR5 with 5 kg on tool0: each seed's two streams agree within 1 %, so do two seeds, and 10^7 samples
    (which hold the samples and refinement starts of 10^6 with the same seed) find no lower worst value."""
    from nedyn.design.envelope_search import QUANTITIES

    ur5 = nedyn.from_urdf(__import__("conftest").urdf_path("ur5")).with_payload(5.0, [0, 0, 0.05], frame="tool0")
    small, other = (load_envelope(ur5, samples=10 ** 6, qdd_max=10.0, seed=seed) for seed in (0, 1))
    big = load_envelope(ur5, samples=10 ** 7, qdd_max=10.0, seed=0)
    assert small.converged and other.converged and big.converged
    for name in QUANTITIES:
        a, b, c = (getattr(env, f"peak_{name}") for env in (small, other, big))
        np.testing.assert_allclose(a, b, rtol=0.01, err_msg=name)
        assert np.all(c >= a), name
        assert np.all(getattr(small, f"peak_{name}") >= small.sampled[name])     # the max of raw and refined
    assert big.samples >= 10 ** 7 > small.samples
