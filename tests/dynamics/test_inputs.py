"""Batch rules and bad arrays: the same everywhere."""

import time

import numpy as np
import pytest
import sympy

import nedyn
from nedyn import ModelError


@pytest.fixture(scope="module")
def arm():
    return nedyn.planar_2r()


def test_batch_shapes_are_kept_and_match_single_calls(arm, rng):
    q, qd, qdd = (rng.normal(size=(4, 3, 2)) for _ in range(3))
    tau = nedyn.inverse_dynamics(arm, q, qd, qdd)
    assert tau.shape == (4, 3, 2)
    for idx in np.ndindex(4, 3):
        np.testing.assert_allclose(tau[idx], nedyn.inverse_dynamics(arm, q[idx], qd[idx], qdd[idx]), rtol=1e-14)
    loads = nedyn.joint_loads(arm, q, qd, qdd)
    assert loads.force.shape == (4, 3, 2, 3) and loads.moment.shape == (4, 3, 2, 3)


def test_leading_shapes_broadcast(arm, rng):
    q = rng.normal(size=(5, 2))
    tau = nedyn.inverse_dynamics(arm, q, np.zeros(2), [0.0, 1.0])
    assert tau.shape == (5, 2)
    np.testing.assert_allclose(tau[3], nedyn.inverse_dynamics(arm, q[3], [0, 0], [0, 1.0]))


def test_lists_and_integers_are_accepted(arm):
    assert nedyn.inverse_dynamics(arm, [0, 0], [0, 0], [0, 0]).shape == (2,)


def test_large_batches_run_in_parallel_chunks(arm, rng):
    q = rng.normal(size=(1003, 2))
    tau = nedyn.inverse_dynamics(arm, q, q, q)
    np.testing.assert_allclose(tau[-1], nedyn.inverse_dynamics(arm, q[-1], q[-1], q[-1]))


@pytest.mark.parametrize("bad, message", [
    (np.zeros(3), r"q: expected shape \(\.\.\., 2\) for a robot with 2 joints, got \(3,\)"),
    (np.float64(1.0), r"q: expected shape \(\.\.\., 2\)"),
    ("abc", r"q: expected real numbers, got an array of text"),
])
def test_wrong_shapes_name_the_argument(arm, bad, message):
    with pytest.raises(ValueError, match=message):
        nedyn.inverse_dynamics(arm, bad, np.zeros(2), np.zeros(2))


def test_mismatched_batches(arm):
    with pytest.raises(ValueError, match=r"batch shapes do not broadcast: q \(3, 2\), qd \(4, 2\)"):
        nedyn.inverse_dynamics(arm, np.zeros((3, 2)), np.zeros((4, 2)), np.zeros(2))


@pytest.mark.parametrize("which", ["q", "qd", "qdd"])
@pytest.mark.parametrize("batched", [False, True])
def test_nonfinite_values_are_refused(arm, which, batched):
    args = {name: np.zeros((3, 2) if batched else 2) for name in ("q", "qd", "qdd")}
    args[which][..., 1] = np.nan if which != "qd" else np.inf
    with pytest.raises(ValueError, match=f"^{which} contains NaN or infinite values"):
        nedyn.inverse_dynamics(arm, **args)
    with pytest.raises(ValueError, match=f"^{which} contains NaN or infinite values"):
        nedyn.joint_loads(arm, **args)


def test_bad_f_ext(arm):
    with pytest.raises(ValueError, match=r"f_ext: expected shape \(\.\.\., 2, 6\)"):
        nedyn.inverse_dynamics(arm, np.zeros(2), np.zeros(2), np.zeros(2), f_ext=np.zeros(6))
    f_ext = np.zeros((2, 6))
    f_ext[1, 0] = np.nan
    with pytest.raises(ValueError, match="f_ext contains NaN"):
        nedyn.inverse_dynamics(arm, np.zeros(2), np.zeros(2), np.zeros(2), f_ext=f_ext)
    with pytest.raises(ValueError, match="f_ext_axes: expected 'world' or 'local'"):
        nedyn.inverse_dynamics(arm, np.zeros(2), np.zeros(2), np.zeros(2), f_ext=np.zeros((2, 6)), f_ext_axes="base")


def test_bad_axes(arm):
    with pytest.raises(ValueError, match="axes: expected 'world' or 'local', got 'tool'"):
        nedyn.joint_loads(arm, np.zeros(2), np.zeros(2), np.zeros(2), axes="tool")


@pytest.mark.parametrize("function, old, new", [
    ("inverse_dynamics", "f_ext_frame", "f_ext_axes"), ("forward_dynamics", "f_ext_frame", "f_ext_axes"),
    ("joint_loads", "frame", "axes"), ("joint_loads", "f_ext_frame", "f_ext_axes"),
    ("link_kinematics", "frame", "axes"),
])
def test_keywords_never_released_are_pythons_own_error(arm, function, old, new):
    with pytest.raises(TypeError, match=f"unexpected keyword argument '{old}'"):
        getattr(nedyn, function)(arm, np.zeros(2), np.zeros(2), np.zeros(2), **{old: "world"})
    getattr(nedyn, function)(arm, np.zeros(2), np.zeros(2), np.zeros(2), **{new: "world"})
    with pytest.raises(TypeError, match="unexpected keyword argument 'fram'"):
        getattr(nedyn, function)(arm, np.zeros(2), np.zeros(2), np.zeros(2), fram="world")


def test_f_ext_axes_default_is_the_result_axes_default(arm):
    """Both default to world axes: a tip force given in world axes needs no keyword."""
    q = [0.4, 0.9]
    f_ext = nedyn.external_wrench(arm, force=(0, -3.0, 0))
    world = nedyn.joint_loads(arm, q, [0, 0], [0, 0], f_ext=f_ext)
    assert world.axes == "world"
    np.testing.assert_array_equal(world.tau, nedyn.inverse_dynamics(arm, q, [0, 0], [0, 0], f_ext=f_ext,
                                                                      f_ext_axes="world"))
    assert not np.allclose(world.tau, nedyn.inverse_dynamics(arm, q, [0, 0], [0, 0], f_ext=f_ext, f_ext_axes="local"))


def test_external_force_at_the_tip_by_hand(arm):
    """A downward force F at the tip of the horizontal arm adds F (l1 + l2) and F l2 to the torques."""
    F = 3.0
    f_ext = nedyn.external_wrench(arm, force=(0, -F, 0), point=(1.0, 0, 0))
    tau = nedyn.inverse_dynamics(arm, [0, 0], [0, 0], [0, 0], f_ext=f_ext, f_ext_axes="world")
    base = nedyn.inverse_dynamics(arm, [0, 0], [0, 0], [0, 0])
    np.testing.assert_allclose(tau - base, [2 * F, F], rtol=1e-12)


def test_overflow_is_reported_not_returned(arm):
    with pytest.raises(ValueError, match="overflowed to a non-finite torque"):
        nedyn.inverse_dynamics(arm, np.zeros(2), np.array([1e200, 0.0]), np.zeros(2))
    with pytest.raises(ValueError, match=r"overflowed to a non-finite torque at batch index \(1,\)"):
        nedyn.joint_loads(arm, np.zeros((2, 2)), np.array([[0.0, 0.0], [1e200, 0.0]]), np.zeros(2))


def test_nonfinite_in_a_massless_chain_is_still_caught():
    """0 * NaN is NaN: a NaN on a joint carrying nothing still reaches a torque."""
    robot = nedyn.planar_2r(m2=0.0, I2=0.0)
    with pytest.raises(ValueError, match=r"^qdd contains NaN"):
        nedyn.inverse_dynamics(robot, np.zeros(2), np.zeros(2), np.array([0.0, np.nan]))


def test_nonfinite_in_the_last_short_block_of_a_batch(arm):
    q = np.zeros((21, 2))
    q[20, 0] = np.inf
    with pytest.raises(ValueError, match=r"^q contains NaN or infinite values \(first at batch index \(20,\)\)"):
        nedyn.inverse_dynamics(arm, q, np.zeros(2), np.zeros(2))


def test_every_kind_of_vector_gives_the_same_single_call(arm):
    """The lean single-call path takes only C-contiguous writable float64; the rest must agree with it."""
    q, qd, qdd = np.array([0.3, -0.2]), np.array([1.0, 0.5]), np.array([-0.7, 0.1])
    expected = nedyn.inverse_dynamics(arm, q, qd, qdd)
    strided = np.zeros((2, 3))
    strided[:, 1] = q
    readonly = q.copy()
    readonly.setflags(write=False)
    for variant in (strided[:, 1], readonly, q.astype(np.float32), [0.3, -0.2], tuple(q), q.reshape(1, 2)[0]):
        np.testing.assert_allclose(nedyn.inverse_dynamics(arm, variant, qd, qdd), expected, rtol=1e-6)
    assert nedyn.inverse_dynamics(arm, np.array([0, 0]), np.array([0, 0]), np.array([0, 0])).dtype == np.float64


NUMERIC = {
    "inverse_dynamics": lambda r, z: nedyn.inverse_dynamics(r, z, z, z),
    "inverse_dynamics(f_ext)": lambda r, z: nedyn.inverse_dynamics(r, z, z, z, np.zeros((2, 6))),
    "joint_loads": lambda r, z: nedyn.joint_loads(r, z, z, z),
    "mass_matrix": lambda r, z: nedyn.mass_matrix(r, z),
    "coriolis_matrix": lambda r, z: nedyn.coriolis_matrix(r, z, z),
    "gravity_torques": lambda r, z: nedyn.gravity_torques(r, z),
    "kinetic_energy": lambda r, z: nedyn.kinetic_energy(r, z, z),
    "forward_dynamics": lambda r, z: nedyn.forward_dynamics(r, z, z, z),
    "forward_dynamics(f_ext)": lambda r, z: nedyn.forward_dynamics(r, z, z, z, np.zeros((2, 6))),
    "link_kinematics": lambda r, z: nedyn.link_kinematics(r, z),
    "regressor": lambda r, z: nedyn.regressor(r, z, z, z),
    "nonlinear_effects": lambda r, z: nedyn.nonlinear_effects(r, z, z),
    "potential_energy": lambda r, z: nedyn.potential_energy(r, z),
    "jacobian": lambda r, z: nedyn.jacobian(r, z),
    "frame_pose": lambda r, z: nedyn.frame_pose(r, z),
    "torque_terms": lambda r, z: nedyn.torque_terms(r, z, z, z),
    "inverse_dynamics_derivatives": lambda r, z: nedyn.inverse_dynamics_derivatives(r, z, z, z),
    "forward_dynamics_derivatives": lambda r, z: nedyn.forward_dynamics_derivatives(r, z, z, z),
    "joint_loads_derivatives": lambda r, z: nedyn.joint_loads_derivatives(r, z, z, z),
    "payload_sensitivity": lambda r, z: nedyn.payload_sensitivity(r, z, z, z),
    "linearize": lambda r, z: nedyn.linearize(r, z, z, z),
}


@pytest.mark.parametrize("name", sorted(NUMERIC))
@pytest.mark.parametrize("robot", ["2r", None, 3.0])
@pytest.mark.parametrize("q", [np.zeros(2), [0.0, 0.0], np.zeros((3, 2))])
def test_what_is_not_a_robot_is_named_with_the_type_it_should_be(name, robot, q):
    hint = r"; for a robot named in text, nedyn.load_robot\('2r'\)" if robot == "2r" else ""
    with pytest.raises(ValueError, match=rf"^robot: expected a nedyn.Robot, got {type(robot).__name__}{hint}$"):
        NUMERIC[name](robot, q)


@pytest.mark.parametrize("name", sorted(NUMERIC))
def test_more_dimensions_than_numpy_broadcasts_are_named(arm, name):
    deep = np.zeros((1,) * 40 + (2,))
    with pytest.raises(ValueError, match=r"^q: has 41 dimensions; at most 32 \(numpy's limit for broadcasting\)"):
        NUMERIC[name](arm, deep)
    with pytest.raises(ValueError, match=r"^f_ext: has 42 dimensions; at most 32"):
        nedyn.inverse_dynamics(arm, np.zeros(2), np.zeros(2), np.zeros(2), np.zeros((1,) * 40 + (2, 6)))
    assert NUMERIC[name](arm, np.zeros((1,) * 31 + (2,))) is not None       # 32 dimensions: computed


@pytest.mark.parametrize("name", sorted(NUMERIC))
@pytest.mark.parametrize("make", [
    lambda: nedyn.planar_2r(symbolic=True),
    lambda: nedyn.planar_2r(symbolic=True, m1=2, m2=1, l1=1, l2=0.8, lc1=0.5, lc2=0.4, I1=0.1, I2=0.05, g=9.81),
    lambda: nedyn.planar_2r().replace(gravity=np.array([0, -sympy.exp(sympy.exp(sympy.exp(sympy.exp(1)))), 0],
                                                       dtype=object)),
], ids=["symbols", "sympy-numbers", "exp-tower"])
def test_a_symbolic_robot_gets_the_clear_message_at_once(name, make):
    """No SymPy TypeError and no evaluation of an exp tower (which would run for minutes): the model is
    refused before anything is computed, pointing to nedyn.symbolic."""
    robot = make()
    start = time.process_time()
    with pytest.raises(ModelError, match=r"robot 'planar_2r': has symbolic parameters \(.*\); the numeric functions "
                                         r"need numbers: nedyn.symbolic.derive\(robot\) gives its equations of motion"):
        NUMERIC[name](robot, np.zeros(2))
    assert time.process_time() - start < 1.0


def test_batches_reach_the_compiled_block_read_only_whatever_the_caller_passes(arm, rng):
    # numba compiles once per signature and a writable and a read-only array are two: a writable batch after a
    # broadcast one (read-only) would compile the block a second time (3-7 s)
    from nedyn.dynamics.derivatives import INVERSE
    q = rng.normal(size=(3, 2))
    nedyn.inverse_dynamics_derivatives(arm, q, q.copy(), q.copy())          # writable arrays
    nedyn.inverse_dynamics_derivatives(arm, q, np.zeros(2), q[0])          # broadcast: read-only
    nedyn.inverse_dynamics_derivatives(arm, q, q, q, f_ext=np.zeros((3, 2, 6)))
    count = len(INVERSE.spec.states) + 1                                    # the states, then f_ext
    for signature in INVERSE.spec.block.signatures:
        assert not any(arg.mutable for arg in signature[1:1 + count]), signature
