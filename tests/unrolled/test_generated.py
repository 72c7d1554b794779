"""The robot's own kernels (nedyn.specialize) equal the generic ones: every quantity, single and batched, on
every robot of the suite and on random robots; what the generated code keeps (friction, armature, payloads,
external wrenches, non-finite inputs, singular mass matrices), the snap tolerance's bound, the printed program
and the cache (two processes generating at once, a later process loading).

The oracle is the generic kernels, themselves tested against Pinocchio (tests/dynamics); tolerance 1e-12
relative to the largest entry, or 1."""

import math
import os
import pickle
import platform
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import GENERATED_URDFS, urdf_path
from specialised import close, compare_everything, random_robot, random_tree, states, suite_robot

import nedyn
from nedyn import Body, DHLink, Robot
from nedyn.unrolled import generated, tracing
from nedyn.unrolled.python_source import python_function, read_function


@pytest.mark.parametrize("name", GENERATED_URDFS)
def test_every_quantity_equals_the_generic_kernels(name):
    generic, fast = suite_robot(name)
    assert fast.generated is not None and generic.generated is None
    compare_everything(generic, fast, seed=sum(map(ord, name)))


@pytest.mark.parametrize("kind", ["chain", "tree", "dh"])
def test_random_robots_equal_the_generic_kernels(kind):
    generic, fast = random_robot(kind)
    compare_everything(generic, fast, seed=7)


def test_friction_armature_payload_and_external_wrenches_are_kept():
    ur5 = nedyn.from_urdf(urdf_path("ur5"))
    robot = ur5.with_joint_params(viscous=0.3, coulomb=[0.5, 0.4, 0.3, 0.2, 0.1, 0.05], armature=0.02) \
        .with_payload(3.0, [0.01, 0.02, 0.05], np.diag([0.01, 0.02, 0.03]), frame="tool0")
    fast = nedyn.specialize(robot)
    for batch in ((), (20,)):
        q, qd, qdd = states(robot, 5, batch)
        close(nedyn.inverse_dynamics(fast, q, qd, qdd), nedyn.inverse_dynamics(robot, q, qd, qdd))
        f_ext = np.random.default_rng(1).normal(size=batch + (robot.n, 6))
        for axes in ("world", "local"):
            close(nedyn.inverse_dynamics(fast, q, qd, qdd, f_ext, f_ext_axes=axes),
                  nedyn.inverse_dynamics(robot, q, qd, qdd, f_ext, f_ext_axes=axes))
            close(nedyn.joint_loads(fast, q, qd, qdd, f_ext, axes=axes).wrench,
                  nedyn.joint_loads(robot, q, qd, qdd, f_ext, axes=axes).wrench)
        close(nedyn.forward_dynamics(fast, q, qd, qdd, f_ext), nedyn.forward_dynamics(robot, q, qd, qdd, f_ext))
    # the payload is in the model: the plain UR5's torques differ
    assert not np.allclose(nedyn.inverse_dynamics(fast, q, qd, qdd), nedyn.inverse_dynamics(ur5, q, qd, qdd))


def test_other_functions_run_the_generic_kernels_on_a_specialised_robot():
    generic, fast = suite_robot("ur5")
    q, qd, _ = states(generic, 3)
    close(nedyn.coriolis_matrix(fast, q, qd), nedyn.coriolis_matrix(generic, q, qd))
    close(nedyn.jacobian(fast, q), nedyn.jacobian(generic, q))
    close(nedyn.kinetic_energy(fast, q, qd), nedyn.kinetic_energy(generic, q, qd))


def _dh_arm(twist):
    links = [DHLink(a=0.3, alpha=twist, d=0.1, mass=2.0, com=(0.1, 0.02, 0.0), inertia=np.diag([0.02, 0.03, 0.04]))
             for _ in range(3)]
    return nedyn.from_dh(links, name="twisted")


def test_the_snap_tolerance_snaps_and_its_effect_is_bounded():
    # alpha = pi/2 gives rotation entries of 6e-17: snapped at the default tolerance, and the results stay
    exact = _dh_arm(np.pi / 2)
    q, qd, qdd = states(exact, 2)
    unsnapped, snapped = (tracing.inverse_dynamics(tracing.snapped(exact.compiled.array, s)) for s in (0.0, 1e-12))
    assert snapped.operations < 0.9 * unsnapped.operations
    close(nedyn.inverse_dynamics(nedyn.specialize(exact), q, qd, qdd), nedyn.inverse_dynamics(exact, q, qd, qdd))
    # twists 1e-9 off pi/2, snapped at 1e-8: each moved entry moves tau by about its size, at most
    # 10 n snap times the largest torque (the bound docs/architecture.md states)
    eps, snap = 1e-9, 1e-8
    skewed = _dh_arm(np.pi / 2 + eps)
    generic = nedyn.inverse_dynamics(skewed, q, qd, qdd)
    error = np.max(np.abs(nedyn.inverse_dynamics(nedyn.specialize(skewed, snap=snap), q, qd, qdd) - generic))
    scale = max(1.0, np.max(np.abs(generic)))
    assert 0.01 * eps * scale < error <= 10 * skewed.n * snap * scale
    close(nedyn.inverse_dynamics(nedyn.specialize(skewed, snap=0.0), q, qd, qdd), generic)


def test_a_nan_in_an_input_that_no_output_needs_is_still_caught():
    # the last body is symmetric about its joint's axis, centre of mass on it: no torque depends on q[1]
    arm = Robot((Body(name="a", joint="j0", parent=-1, mass=2.0, com=(0.3, 0, 0), inertia=np.diag([0.01, 0.02, 0.02])),
                 Body(name="b", joint="j1", parent=0, translation=(0.5, 0, 0), mass=1.0, com=(0, 0, 0.1),
                      inertia=np.diag([0.01, 0.01, 0.02]))), gravity=(0, -9.81, 0))
    fast = nedyn.specialize(arm)
    listing = tracing.inverse_dynamics(tracing.snapped(arm.compiled.array, 1e-12))
    assert len(listing.checks) == arm.n + 1            # the outputs, and the guard of q[1]
    for robot in (arm, fast):
        with pytest.raises(ValueError, match=r"^q contains NaN or infinite values$"):
            nedyn.gravity_torques(robot, [0.3, np.nan])
        with pytest.raises(ValueError, match=r"q contains NaN or infinite values \(first at batch index \(1,\)\)"):
            nedyn.inverse_dynamics(robot, [[0.3, 0.1], [0.3, np.inf]], [0, 0], [0, 0])


def test_a_singular_mass_matrix_is_reported_as_by_the_generic_kernels():
    arm = Robot((Body(name="a", joint="j0", parent=-1, mass=2.0, com=(0.3, 0, 0), inertia=np.diag([0.01, 0.02, 0.02])),
                 Body(name="b", joint="j1", parent=0, translation=(0.5, 0, 0))))       # massless, no armature
    fast = nedyn.specialize(arm)
    for robot in (arm, fast):
        for q in ([0.1, 0.2], [[0.1, 0.2]] * 20):
            with pytest.raises(nedyn.ModelError, match="the mass matrix is singular"):
                nedyn.forward_dynamics(robot, q, [0, 0], [1, 1])


def test_the_printed_program_reads_back_and_runs_as_python_and_under_numba():
    from numba import njit

    arm = nedyn.planar_2r(m1=2.0, m2=1.0, l1=1.0, l2=0.8)
    listing = tracing.inverse_dynamics(tracing.snapped(arm.compiled.array, 1e-12))
    text = python_function(listing)
    back = read_function(text)
    assert (back.statements, back.outputs, back.checks, back.inputs) == \
        (listing.statements, listing.outputs, listing.checks, listing.inputs)
    scope = {"cos": math.cos, "sin": math.sin, "sqrt": math.sqrt, "isfinite": math.isfinite, "sign": np.sign}
    exec(text, scope)
    q, qd, qdd = np.array([0.3, -0.7]), np.array([1.0, 2.0]), np.array([0.5, -1.5])
    expected = nedyn.inverse_dynamics(arm, q, qd, qdd)
    for function in (scope["inverse_dynamics"], njit(scope["inverse_dynamics"])):
        tau = np.zeros(2)
        assert function(q, qd, qdd, tau) == 0
        close(tau, expected)


def test_specialised_robots_pickle_and_their_copies_are_generic():
    generic, fast = suite_robot("ur5")
    again = pickle.loads(pickle.dumps(fast))
    assert again.generated.key == fast.generated.key and "specialised" in repr(again)
    q, qd, qdd = states(generic, 4)
    close(nedyn.inverse_dynamics(again, q, qd, qdd), nedyn.inverse_dynamics(generic, q, qd, qdd))
    assert fast.replace().generated is None
    assert fast.with_payload(1.0, [0, 0, 0.1], frame="tool0").generated is None
    assert fast.with_joint_params(viscous=0.1).generated is None


def test_bad_snap_tolerances_are_refused():
    arm = nedyn.planar_2r()
    rules = ((-1e-12, "a finite, non-negative number"), (math.nan, "a finite"), (0.5, "a tolerance below 0.1"))
    for bad, rule in rules:
        with pytest.raises(ValueError, match=f"^snap: expected {rule}"):
            nedyn.specialize(arm, snap=bad)


def test_a_robot_with_mimic_joints_or_no_robot_is_refused():
    tree = nedyn.planar_2r()
    constrained = tree.replace(mimic=(nedyn.Mimic(tree.joint_names[1], tree.joint_names[0], 2.0),))
    with pytest.raises(nedyn.ModelError, match=r"specialize: the mimic joints \(.*\) are not specialised"):
        nedyn.specialize(constrained)
    with pytest.raises(ValueError, match=r"^robot: expected a nedyn\.Robot, got str"):
        nedyn.specialize("2r")


def test_the_batch_kernel_is_vectorised():
    """The lanes kernel's arithmetic is packed SIMD (docs/architecture.md, "Generated kernels")."""
    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip(f"the check reads x86-64 assembly; this is {platform.machine()}")
    generic, fast = suite_robot("ur5")
    nedyn.inverse_dynamics(fast, *states(generic, 1, (20,)))
    block = fast.generated.module.tau_block
    asm = block.inspect_asm(block.signatures[0])
    arithmetic = r"\bv(?:add|sub|mul|div|sqrt|fn?m(?:add|sub)\d*)"
    packed, scalar = len(re.findall(arithmetic + r"pd\b", asm)), len(re.findall(arithmetic + r"sd\b", asm))
    if "ymm" not in asm and "zmm" not in asm:
        pytest.skip("numba compiled for a CPU without AVX: the lanes are SSE2 pairs")
    assert packed > 300 and scalar < 0.1 * packed, (packed, scalar)


CHILD = textwrap.dedent("""
    import sys
    import numpy as np
    import nedyn
    arm = nedyn.planar_2r(m1=2.0, m2=1.0, l1=1.0, l2=0.8)
    fast = nedyn.specialize(arm)
    q, qd, qdd = np.array([0.3, -0.7]), np.array([1.0, 2.0]), np.array([0.5, -1.5])
    error = np.max(np.abs(nedyn.inverse_dynamics(fast, q, qd, qdd) - nedyn.inverse_dynamics(arm, q, qd, qdd)))
    assert error < 1e-12, error
    print(sum(fast.generated.module.tau_single.stats.cache_hits.values()))
""")


def _children(tmp_path, count):
    env = dict(os.environ, NEDYN_CACHE_DIR=str(tmp_path / "generated"), NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    procs = [subprocess.Popen([sys.executable, "-c", CHILD], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(count)]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err
    return [int(out.split()[-1]) for out, _ in outs]


def test_two_processes_generating_at_once_and_a_third_loading(tmp_path):
    # both succeed; the first to finish compiles, the other compiles too or (started later) loads its result:
    # which of the two happens is the processes' timing, not something to assert
    hits = _children(tmp_path, 2)
    assert 0 in hits and set(hits) <= {0, 1}, hits
    files = sorted(os.listdir(tmp_path / "generated"))
    assert [f for f in files if f.endswith(".py")] == [f"g_{generated.content_key(_arm_array(), 1e-12)}.py"]
    assert not [f for f in files if f.endswith(".tmp")]
    source = (tmp_path / "generated" / files[files.index(next(f for f in files if f.endswith(".py")))]).read_text()
    compile(source, "g.py", "exec")                               # whole
    assert _children(tmp_path, 1) == [1]                          # loaded from numba's cache


def _arm_array():
    return nedyn.planar_2r(m1=2.0, m2=1.0, l1=1.0, l2=0.8).compiled.array


def test_the_envelope_and_identification_run_the_specialised_kernels():
    from nedyn.design import load_envelope

    generic, fast = suite_robot("ur5")
    limits = dict(samples=3000, qdd_max=5.0, refine=False, seed=3)
    mine, theirs = load_envelope(fast, **limits), load_envelope(generic, **limits)
    assert fast.generated.module.worst_block.signatures          # the generated reduction ran
    for field in ("peak_torque", "peak_axial", "peak_radial", "peak_tilting", "states"):
        close(getattr(mine, field), getattr(theirs, field))
    # identification: the model's torques (tau - inverse_dynamics) come from the robot it is given
    q, qd, qdd = states(generic, 9, (400,))
    t = np.arange(400) * 0.004
    payload = generic.with_payload(2.0, [0.0, 0.01, 0.05], np.diag([0.004, 0.005, 0.003]), frame="tool0")
    tau = nedyn.inverse_dynamics(payload, q, qd, qdd)
    found, expected = (nedyn.identify_payload(r, t, q, tau, qd, qdd, frame="tool0") for r in (fast, generic))
    close(found.mass, expected.mass)
    close(found.com, expected.com)
    assert abs(found.mass - 2.0) < 1e-6


def test_the_programs_grow_linearly_with_the_bodies():
    """Inverse dynamics and joint loads: the recursion unrolled, O(n) operations (not a symbolic expansion);
    the mass matrix has n^2 entries. A 32-joint humanoid traces (no compilation here)."""
    sizes = {}
    for n in (8, 16, 32):
        model = tracing.snapped(random_tree(5, n, tree=False).compiled.array, 1e-12)
        sizes[n] = tracing.inverse_dynamics(model).operations, tracing.joint_loads(model, True).operations
    for kind in range(2):
        assert 1.8 < sizes[16][kind] / sizes[8][kind] < 2.2 and 1.8 < sizes[32][kind] / sizes[16][kind] < 2.2, sizes
    talos = nedyn.from_urdf(os.path.join(os.path.dirname(urdf_path("talos_arm")), "talos_reduced.urdf"))
    assert talos.n == 32
    assert tracing.inverse_dynamics(tracing.snapped(talos.compiled.array, 1e-12)).operations < 200 * talos.n
