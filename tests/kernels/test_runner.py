"""The batch runner: chunks give the serial answer, a forked child can still compute after a parallel
batch, user threads may call kernels at once, and the thread count is a setting."""

import itertools
import multiprocessing
import pickle
import threading

import numpy as np
import pytest
from conftest import urdf_path

import nedyn
from nedyn.kernels import rne_lanes, runner


@pytest.fixture
def ur5():
    return nedyn.from_urdf(urdf_path("ur5"))


@pytest.fixture
def two_threads():
    before = nedyn.get_num_threads()
    nedyn.set_num_threads(2)
    yield
    nedyn.set_num_threads(before)


def _states(rng, n, count):
    return tuple(rng.uniform(-2, 2, (count, n)) for _ in range(3))


def _serial(fn, *states):
    return np.array([fn(*(s[k] for s in states)) for k in range(states[0].shape[0])])


@pytest.mark.parametrize("count", [1, 7, runner.SERIAL_BELOW - 1, runner.SERIAL_BELOW, 5003])
def test_chunked_batches_equal_one_sample_at_a_time(ur5, rng, two_threads, count):
    q, qd, qdd = _states(rng, ur5.n, count)
    tau = nedyn.inverse_dynamics(ur5, q, qd, qdd)
    np.testing.assert_allclose(tau, _serial(lambda a, b, c: nedyn.inverse_dynamics(ur5, a, b, c), q, qd, qdd),
                               rtol=1e-13, atol=1e-12)
    qdd_fd = nedyn.forward_dynamics(ur5, q, qd, tau)
    np.testing.assert_allclose(qdd_fd, qdd, rtol=1e-9, atol=1e-9)


def test_the_first_failing_sample_is_reported_in_order(ur5, rng, two_threads):
    q, qd, qdd = _states(rng, ur5.n, 4000)
    qd[3001, 2] = np.nan
    qd[3999, 0] = np.nan
    with pytest.raises(ValueError, match=r"^qd contains NaN or infinite values \(first at batch index \(3001,\)\)"):
        nedyn.inverse_dynamics(ur5, q, qd, qdd)


def _child_torques(args):
    robot, q = args
    return nedyn.inverse_dynamics(robot, q, q, q), len(rne_lanes.tau_lanes_block.signatures)


def test_a_forked_pool_works_after_a_parallel_batch(ur5, rng, two_threads):
    q = rng.uniform(-2, 2, (4000, ur5.n))
    expected = nedyn.inverse_dynamics(ur5, q, q, q)           # the parallel batch, in the parent
    versions = len(rne_lanes.tau_lanes_block.signatures)
    context = multiprocessing.get_context("fork")
    with context.Pool(2) as pool:
        got = pool.map(_child_torques, [(ur5, q[:2000]), (ur5, q[2000:])], chunksize=1)
    # Bit for bit, because the children run the very machine code the parent ran (inherited by the fork).  They
    # did not always: the robot reaches a child pickled, and its model array came back writable -- to numba
    # another argument type -- so each child compiled, or loaded from the disk cache, a second version of the
    # kernel.  A kernel loaded from numba's cache need not equal the same kernel compiled in the process to the
    # last bit (fast-math; measured on the UR5: 6,208 of 24,000 torques 1 ulp apart), so the test failed when
    # the cache held one version and not the other (full runs on a clean clone), never alone.  Different chunk
    # boundaries or thread counts change nothing: every chunk runs the same eight-lane code for every sample.
    assert [count for _, count in got] == [versions, versions]      # no second version of the kernel in a child
    np.testing.assert_array_equal(np.concatenate([tau for tau, _ in got]), expected)


def test_a_pickled_robot_keeps_its_read_only_model(ur5):
    assert not ur5.compiled.array.flags.writeable
    copy = pickle.loads(pickle.dumps(ur5, protocol=4))         # the model travels with the robot once built
    assert "compiled" in vars(copy) and not copy.compiled.array.flags.writeable
    np.testing.assert_array_equal(copy.compiled.array, ur5.compiled.array)


def test_threads_calling_at_once_get_the_serial_results(ur5, rng, two_threads):
    batches = [_states(rng, ur5.n, 3000) for _ in range(4)]
    expected = [nedyn.joint_loads(ur5, *b).wrench for b in batches]
    results, errors = [None] * 4, []

    def work(k):
        try:
            for _ in range(5):
                results[k] = nedyn.joint_loads(ur5, *batches[k]).wrench
        except Exception as exc:   # reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for got, want in zip(results, expected, strict=True):
        np.testing.assert_array_equal(got, want)


def test_thread_count_setting(ur5, rng):
    before = nedyn.get_num_threads()
    try:
        nedyn.set_num_threads(1)
        assert nedyn.get_num_threads() == 1
        q = rng.uniform(-2, 2, (2000, ur5.n))
        one = nedyn.mass_matrix(ur5, q)
        nedyn.set_num_threads(3)
        np.testing.assert_array_equal(nedyn.mass_matrix(ur5, q), one)
        for bad in (0, -1, 2.5, True, "2"):
            with pytest.raises(ValueError, match="count: expected a positive integer"):
                nedyn.set_num_threads(bad)
    finally:
        nedyn.set_num_threads(before)


def test_bounds_cover_every_sample_once():
    for count, parts in ((10, 3), (7, 7), (1000, 8)):
        edges = runner.bounds(count, parts)
        assert edges[0] == 0 and edges[-1] == count and len(edges) == parts + 1
        assert all(a <= b for a, b in itertools.pairwise(edges))
