"""nedyn.dynamics.worst_loads.worst_bearing_loads against a brute-force reduction of the same batch.

The brute force takes every sample's loads from the public functions (``nedyn.joint_loads`` in
local axes, ``nedyn.bearing_loads``) and sorts each quantity's samples in Python by (-value,
index): the K best, ties to the lower sample index, fewer samples than K padded with -inf and -1.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import urdf_path

import nedyn
from nedyn.dynamics.components import axis_bases
from nedyn.dynamics.worst_loads import QUANTITIES, worst_bearing_loads


def brute_force(robot, q, qd, qdd, offset, keep):
    loads = nedyn.joint_loads(robot, q, qd, qdd, axes="local")
    split = nedyn.bearing_loads(robot, loads, offset=offset)
    every = {"torque": np.abs(split.torque), "axial": np.abs(split.axial), "radial": split.radial,
             "tilting": split.tilting, "drive_torque": np.abs(loads.tau)}          # each (m, n)
    values = np.full((len(QUANTITIES), robot.n, keep), -np.inf)
    index = np.full((len(QUANTITIES), robot.n, keep), -1, dtype=np.int64)
    for k, name in enumerate(QUANTITIES):
        for j in range(robot.n):
            column = every[name][:, j]
            order = sorted(range(column.size), key=lambda s: (-column[s], s))[:keep]
            values[k, j, :len(order)] = column[order]
            index[k, j, :len(order)] = order
    return values, index


@pytest.fixture(scope="module")
def ur5():
    robot = nedyn.from_urdf(urdf_path("ur5")).with_payload(3.0, [0.0, 0.0, 0.05], frame="tool0")
    return {"generic": robot, "specialised": nedyn.specialize(robot)}


def _states(robot, count, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-2.0, 2.0, (count, robot.n)) for _ in range(3)]


@pytest.mark.parametrize("kind", ["generic", "specialised"])
def test_the_k_best_equal_a_brute_force_over_the_public_loads_ties_to_the_lower_index(ur5, kind):
    """3001 samples on two threads (several chunks): the worst state of most quantities appears four times,
    three times in the first chunk and once in the last, so their best four are one value at the four
    indices in order, and the best two the first two (the third of the first chunk does not enter)."""
    robot = ur5[kind]
    q, qd, qdd = _states(robot, 3001, 5)
    qd[40], qdd[40] = 6.0, 12.0           # beyond every other sample's range: the worst of most quantities
    for copy in (7, 100, 2900):
        q[copy], qd[copy], qdd[copy] = q[40], qd[40], qdd[40]
    offset = np.linspace(0.0, 0.05, robot.n)
    before = nedyn.get_num_threads()
    try:
        nedyn.set_num_threads(2)
        values, index = worst_bearing_loads(robot, q, qd, qdd, axis_bases(robot), offset, keep=4)
        two = worst_bearing_loads(robot, q, qd, qdd, axis_bases(robot), offset, keep=2)
    finally:
        nedyn.set_num_threads(before)
    expected, where = brute_force(ur5["generic"], q, qd, qdd, offset, keep=4)
    assert values.shape == index.shape == (5, robot.n, 4) and index.dtype == np.int64
    np.testing.assert_allclose(values, expected, rtol=1e-12, atol=1e-9)
    rated = expected[:, :, 0] > 1e-6 * expected[:, :, 0].max(axis=1, keepdims=True)    # not zero by symmetry
    np.testing.assert_array_equal(index[rated], where[rated])
    tied = np.all(where == [7, 40, 100, 2900], axis=-1) & rated     # the tie decides the order here
    assert tied.sum() >= 0.8 * rated.sum(), tied
    assert np.all(values[tied][:, 0] == values[tied][:, 3])
    np.testing.assert_array_equal(two[0], values[..., :2])
    np.testing.assert_array_equal(two[1][rated], where[..., :2][rated])


@pytest.mark.parametrize("kind", ["generic", "specialised"])
def test_fewer_samples_than_k_are_padded_with_minus_inf_and_minus_one(ur5, kind):
    robot = ur5[kind]
    q, qd, qdd = _states(robot, 3, 8)
    offset = np.full(robot.n, 0.02)
    values, index = worst_bearing_loads(robot, q, qd[0], qdd, axis_bases(robot), offset, keep=5)   # qd broadcast
    expected, where = brute_force(ur5["generic"], q, np.broadcast_to(qd[0], q.shape), qdd, offset, keep=5)
    np.testing.assert_allclose(values[..., :3], expected[..., :3], rtol=1e-12, atol=1e-9)
    assert np.all(values[..., 3:] == -np.inf) and np.all(index[..., 3:] == -1)
    assert np.all(np.sort(index[..., :3], axis=-1) == [0, 1, 2])
    np.testing.assert_array_equal(index[..., 0], where[..., 0])


def test_bad_arguments_are_named(ur5):
    robot = ur5["generic"]
    q, qd, qdd = _states(robot, 4, 1)
    bases, offset = axis_bases(robot), np.zeros(robot.n)
    with pytest.raises(ValueError, match=r"bases: expected shape \(6, 3, 3\)"):
        worst_bearing_loads(robot, q, qd, qdd, bases[:5], offset)
    with pytest.raises(ValueError, match=r"offset: expected shape \(6,\)"):
        worst_bearing_loads(robot, q, qd, qdd, bases, np.zeros(5))
    with pytest.raises(ValueError, match="keep: expected a whole number >= 1"):
        worst_bearing_loads(robot, q, qd, qdd, bases, offset, keep=0)
    with pytest.raises(ValueError, match=r"robot: expected a nedyn\.Robot, got str"):
        worst_bearing_loads("ur5", q, qd, qdd, bases, offset)
    qdd[2, 1] = np.nan
    with pytest.raises(ValueError, match="qdd"):
        worst_bearing_loads(robot, q, qd, qdd, bases, offset)
