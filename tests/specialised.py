"""Shared by the tests of the generated kernels: the suite's robots specialised once per session, random
robots (DH tables and property-test style chains and trees), and the comparison rule.

Generating and compiling a robot's kernels takes seconds, so each robot is specialised once
(``functools.lru_cache``) and every test that needs it shares the compiled kernels.
"""

import functools

import numpy as np
from conftest import urdf_path

import nedyn
from nedyn import Body, DHLink, Robot

TOLERANCE = 1e-12


def close(actual, expected, tol=TOLERANCE):
    """|actual - expected| <= tol * max(1, largest |expected|), entry by entry (the README's rule)."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape, (actual.shape, expected.shape)
    scale = max(1.0, float(np.max(np.abs(expected)))) if expected.size else 1.0
    error = float(np.max(np.abs(actual - expected))) if expected.size else 0.0
    assert error <= tol * scale, f"error {error:.3g} > {tol:g} x {scale:.3g}"


@functools.cache
def suite_robot(name):
    """(generic, specialised) robot of the suite's URDF ``name``."""
    robot = nedyn.from_urdf(urdf_path(name))
    return robot, nedyn.specialize(robot)


def _rotation(rng):
    a, r = np.linalg.qr(rng.normal(size=(3, 3)))
    a = a * np.sign(np.diag(r))
    return a if np.linalg.det(a) > 0 else -a


def random_tree(seed, n, tree=True):
    """A physically consistent random robot (as tests/dynamics/test_properties.py draws them): revolute and
    prismatic joints about random axes, random poses, box inertias, friction and armature; a tree or a chain."""
    rng = np.random.default_rng(seed)
    bodies = []
    for i in range(n):
        mass = rng.uniform(0.2, 5.0)
        x, y, z = rng.uniform(0.05, 0.5, 3)
        rot = _rotation(rng)
        inertia = rot @ np.diag(mass / 12 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])) @ rot.T
        parent = int(rng.integers(-1, i)) if tree and i else i - 1
        bodies.append(Body(name=f"b{i}", joint=f"j{i}", parent=parent,
                           joint_type="prismatic" if i % 3 == 1 else "revolute", axis=rng.normal(size=3),
                           rotation=_rotation(rng), translation=rng.uniform(-0.5, 0.5, 3), mass=mass,
                           com=rng.uniform(-0.2, 0.2, 3), inertia=inertia, viscous=rng.uniform(0, 1),
                           coulomb=rng.uniform(0, 0.5), armature=rng.uniform(0, 0.05)))
    return Robot(tuple(bodies), gravity=rng.normal(size=3) * 5, name=f"random_{'tree' if tree else 'chain'}_{n}")


def random_dh(seed, n, convention="standard"):
    """A random DH table of revolute and prismatic joints (twists of +-pi/2 among them, as real arms have)."""
    rng = np.random.default_rng(seed)
    links = []
    for i in range(n):
        mass = rng.uniform(0.5, 3.0)
        links.append(DHLink(a=rng.uniform(0, 0.5), alpha=rng.choice([0.0, np.pi / 2, -np.pi / 2, rng.uniform(-3, 3)]),
                            d=rng.uniform(0, 0.3), kind="prismatic" if i == 2 else "revolute", mass=mass,
                            com=rng.uniform(-0.1, 0.1, 3), inertia=np.diag(rng.uniform(0.01, 0.02, 3)),
                            viscous=0.1 * i, armature=0.01))
    return nedyn.from_dh(links, convention=convention, name=f"random_dh_{convention}_{n}")


@functools.cache
def random_robot(kind):
    """(generic, specialised) of one of the random robots: ``chain``, ``tree`` or ``dh``."""
    robot = {"chain": lambda: random_tree(11, 5, tree=False), "tree": lambda: random_tree(12, 7),
             "dh": lambda: random_dh(13, 4, "modified")}[kind]()
    return robot, nedyn.specialize(robot)


def states(robot, seed, batch=()):
    """q, qd, qdd (and tau, from the generic inverse dynamics of another state) of shape batch + (n,)."""
    rng = np.random.default_rng(seed)
    shape = tuple(batch) + (robot.n,)
    return rng.uniform(-np.pi, np.pi, shape), rng.uniform(-3, 3, shape), rng.uniform(-10, 10, shape)


def compare_everything(generic, fast, seed):
    """Every quantity the specialised robot runs generated code for, single and batched (37 samples: two
    full blocks of 16 and a short one), against the generic robot."""
    for batch in ((), (37,)):
        q, qd, qdd = states(generic, seed, batch)
        tau = nedyn.inverse_dynamics(generic, q, qd, qdd)
        close(nedyn.inverse_dynamics(fast, q, qd, qdd), tau)
        for axes in ("world", "local"):
            mine = nedyn.joint_loads(fast, q, qd, qdd, axes=axes)
            theirs = nedyn.joint_loads(generic, q, qd, qdd, axes=axes)
            close(mine.tau, theirs.tau)
            close(mine.wrench, theirs.wrench)
        close(nedyn.mass_matrix(fast, q), nedyn.mass_matrix(generic, q))
        close(nedyn.gravity_torques(fast, q), nedyn.gravity_torques(generic, q))
        close(nedyn.nonlinear_effects(fast, q, qd), nedyn.nonlinear_effects(generic, q, qd))
        # forward dynamics amplifies rounding by the condition number of M (1e5 for the Allegro hand's fingers):
        # 1e-12 of that, and the backward error -- the torques that give the accelerations -- to 1e-12 itself
        qdd_fast = nedyn.forward_dynamics(fast, q, qd, tau)
        cond = float(np.max(np.linalg.cond(nedyn.mass_matrix(generic, q))))
        close(qdd_fast, nedyn.forward_dynamics(generic, q, qd, tau), TOLERANCE * cond)
        close(nedyn.inverse_dynamics(generic, q, qd, qdd_fast), tau, TOLERANCE * 10)
