"""Property tests over random, physically consistent robots (hypothesis): chains and trees of revolute and
prismatic joints, 1 to 12 of them, random axes, poses, masses, centres of mass, box inertias, friction and
armature.  Each property is an identity of rigid-body dynamics that needs no reference implementation.

``NEDYN_PROPERTY_EXAMPLES`` sets the number of examples per property (default 40; the README's counts come
from a run with more).
"""

import os

import numpy as np
import pytest
from newton_euler_reference import central

import nedyn
from nedyn import Body, Robot

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402  (after the importorskip that skips without hypothesis)
from hypothesis import strategies as st  # noqa: E402  (likewise)

EXAMPLES = int(os.environ.get("NEDYN_PROPERTY_EXAMPLES", "40"))
PROPERTY = settings(max_examples=EXAMPLES, deadline=None, derandomize=False)


def _rotation(rng):
    """A uniformly random rotation (QR of a Gaussian matrix, sign-fixed, det +1)."""
    a, r = np.linalg.qr(rng.normal(size=(3, 3)))
    a = a * np.sign(np.diag(r))
    return a if np.linalg.det(a) > 0 else -a


def _box_inertia(rng, mass):
    """A solid box of random sides (5 cm to 50 cm), turned by a random rotation: always a possible body."""
    x, y, z = rng.uniform(0.05, 0.5, 3)
    rot = _rotation(rng)
    return rot @ np.diag(mass / 12 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])) @ rot.T


@st.composite
def robots(draw, max_joints=12, armature=True):
    n = draw(st.integers(1, max_joints))
    tree = draw(st.booleans())
    parents = [draw(st.integers(-1, i - 1)) if tree else i - 1 for i in range(n)]
    kinds = draw(st.lists(st.sampled_from(["revolute", "prismatic"]), min_size=n, max_size=n))
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    bodies = []
    for i in range(n):
        mass = rng.uniform(0.2, 5.0)
        bodies.append(Body(
            name=f"b{i}", joint=f"j{i}", parent=parents[i], joint_type=kinds[i], axis=rng.normal(size=3),
            rotation=_rotation(rng), translation=rng.uniform(-0.5, 0.5, 3), mass=mass,
            com=rng.uniform(-0.2, 0.2, 3), inertia=_box_inertia(rng, mass), viscous=rng.uniform(0, 1),
            coulomb=rng.uniform(0, 0.5), armature=rng.uniform(0, 0.05) if armature else 0.0))
    return Robot(tuple(bodies), gravity=rng.normal(size=3) * 5, name=f"random_{'tree' if tree else 'chain'}_{n}")


@st.composite
def states(draw, robot):
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    n = robot.n
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n), rng.uniform(-10, 10, n)


@st.composite
def robot_and_state(draw, **kw):
    robot = draw(robots(**kw))
    return robot, draw(states(robot))


def _friction(robot, qd):
    return np.array([b.viscous * v + b.coulomb * np.sign(v) for b, v in zip(robot.bodies, qd, strict=True)])


@PROPERTY
@given(robot_and_state())
def test_forward_of_inverse_is_the_identity(case):
    robot, (q, qd, qdd) = case
    tau = nedyn.inverse_dynamics(robot, q, qd, qdd)
    back = nedyn.forward_dynamics(robot, q, qd, tau)
    cond = np.linalg.cond(nedyn.mass_matrix(robot, q))
    np.testing.assert_allclose(back, qdd, rtol=0, atol=1e-12 * cond * max(1.0, np.abs(qdd).max()))


@PROPERTY
@given(robot_and_state())
def test_mass_matrix_is_symmetric_positive_definite(case):
    robot, (q, _, _) = case
    m = nedyn.mass_matrix(robot, q)
    scale = np.abs(m).max()
    np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-13 * scale)
    eig = np.linalg.eigvalsh(0.5 * (m + m.T))
    assert eig[0] > 1e-10 * eig[-1] > 0
    # and it is the kinetic energy's Hessian: 1/2 qd^T M qd = T
    _, qd, _ = case[1]
    assert 0.5 * qd @ m @ qd == pytest.approx(float(nedyn.kinetic_energy(robot, q, qd)), rel=1e-10, abs=1e-12)


@PROPERTY
@given(robot_and_state())
def test_mdot_minus_2c_is_skew_symmetric_by_finite_differences(case):
    robot, (q, qd, _) = case
    h = 1e-6
    mdot = (nedyn.mass_matrix(robot, q + h * qd) - nedyn.mass_matrix(robot, q - h * qd)) / (2 * h)
    s = mdot - 2 * nedyn.coriolis_matrix(robot, q, qd)
    np.testing.assert_allclose(s + s.T, 0.0, atol=1e-6 * max(1.0, np.abs(mdot).max()))


def _scaled(actual, expected, tol):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * max(1.0, np.abs(expected).max()))


@PROPERTY
@given(robot_and_state())
def test_the_derivatives_equal_the_finite_differences(case):
    """dtau/d(q, qd, qdd) and dqdd/d(q, qd, tau) against central differences of inverse and forward dynamics
    (friction and armature included), C against the Christoffel symbols of M by differences of mass_matrix."""
    robot, (q, qd, qdd) = case
    n = robot.n
    ours = nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd)
    for which, got in enumerate((ours.dtau_dq, ours.dtau_dqd, ours.M)):
        _scaled(got, central(lambda a, b, c: nedyn.inverse_dynamics(robot, a, b, c), (q, qd, qdd), which, n), 1e-6)
    # forward dynamics: differences of qdd lose what cond(M) amplifies
    forward = nedyn.forward_dynamics_derivatives(robot, q, qd, ours.tau)
    tol = 1e-6 * max(1.0, 1e-3 * np.linalg.cond(ours.M))
    for which, got in enumerate((forward.dqdd_dq, forward.dqdd_dqd, forward.Minv)):
        _scaled(got, central(lambda a, b, c: nedyn.forward_dynamics(robot, a, b, c), (q, qd, ours.tau), which, n),
                tol)
    dm = central(lambda a, b, c: nedyn.mass_matrix(robot, a), (q, qd, qdd), 0, n)      # dm[i, j, k] = dM_ij/dq_k
    christoffel = 0.5 * (dm + np.transpose(dm, (0, 2, 1)) - np.transpose(dm, (2, 1, 0)))
    _scaled(nedyn.coriolis_matrix(robot, q, qd), christoffel @ qd, 1e-6)


@PROPERTY
@given(robot_and_state(armature=False))
def test_regressor_times_parameters_is_the_torque(case):
    robot, (q, qd, qdd) = case
    tau = nedyn.inverse_dynamics(robot, q, qd, qdd)
    y = nedyn.regressor(robot, q, qd, qdd, friction=True)
    np.testing.assert_allclose(y @ nedyn.inertial_parameters(robot, friction=True), tau, rtol=0,
                               atol=1e-11 * max(1.0, np.abs(tau).max()))


@PROPERTY
@given(robot_and_state())
def test_energy_rate_is_the_power_of_the_torques_less_friction(case):
    """d(T + V)/dt = qd . (tau - friction) along q(t) = q + qd t + qdd t^2 / 2 (armature in T and tau)."""
    robot, (q, qd, qdd) = case
    tau = nedyn.inverse_dynamics(robot, q, qd, qdd)

    def energy(t):
        qt, qdt = q + qd * t + 0.5 * qdd * t * t, qd + qdd * t
        return float(nedyn.kinetic_energy(robot, qt, qdt) + nedyn.potential_energy(robot, qt))

    h = 1e-5
    rate = (energy(h) - energy(-h)) / (2 * h)
    power = qd @ (tau - _friction(robot, qd))
    assert rate == pytest.approx(power, abs=1e-6 * (1.0 + np.abs(qd) @ np.abs(tau) + abs(energy(0.0))))


@st.composite
def symbolic_tables(draw):
    """DH chains of 1 to 3 joints with symbolic lengths, masses, centres of mass and principal inertias."""
    import sympy as sp

    n = draw(st.integers(1, 3))
    links = []
    for i in range(1, n + 1):
        kind = draw(st.sampled_from(["revolute", "prismatic"]))
        alpha = draw(st.sampled_from([0, sp.pi / 2, -sp.pi / 2]))
        a = sp.Symbol(f"a{i}", real=True) if draw(st.booleans()) else 0
        d = sp.Symbol(f"d{i}", real=True) if kind == "revolute" and draw(st.booleans()) else 0
        com = tuple(sp.Symbol(f"c{i}{x}", real=True) if draw(st.booleans()) else 0 for x in "xyz")
        inertia = sp.diag(*(sp.Symbol(f"I{i}{x}", positive=True) for x in "xyz"))
        links.append(nedyn.DHLink(a=a, alpha=alpha, d=d, kind=kind, mass=sp.Symbol(f"m{i}", positive=True),
                                  com=com, inertia=inertia))
    g = sp.Symbol("g", positive=True)
    gravity = draw(st.sampled_from([(0, 0, -g), (0, -g, 0)]))
    return nedyn.from_dh(links, gravity=gravity, name=f"symbolic_{n}")


@st.composite
def symbolic_trees(draw):
    """Trees (and chains) of 2 or 3 bodies built directly: axes and offsets along the frame axes,
    symbolic offsets, masses, centres of mass and principal inertias."""
    import sympy as sp

    n = draw(st.integers(2, 3))
    bodies = []
    for i in range(n):
        kind = draw(st.sampled_from(["revolute", "prismatic"]))
        axis = draw(st.sampled_from([(1, 0, 0), (0, 1, 0), (0, 0, 1)]))
        offset = draw(st.sampled_from([(1, 0, 0), (0, 1, 0), (0, 0, 1)]))
        length = sp.Symbol(f"l{i + 1}", positive=True)
        com = tuple(sp.Symbol(f"c{i + 1}{x}", real=True) if draw(st.booleans()) else 0 for x in "xyz")
        bodies.append(Body(name=f"b{i + 1}", joint=f"j{i + 1}", parent=draw(st.integers(-1, i - 1)),
                           joint_type=kind, axis=axis, translation=tuple(length * c for c in offset),
                           mass=sp.Symbol(f"m{i + 1}", positive=True), com=com,
                           inertia=sp.diag(*(sp.Symbol(f"I{i + 1}{x}", positive=True) for x in "xyz"))))
    return Robot(tuple(bodies), gravity=(0, 0, -sp.Symbol("g", positive=True)), name=f"symbolic_tree_{n}")


@settings(max_examples=max(4, EXAMPLES // 5), deadline=None)
@given(st.one_of(symbolic_tables(), symbolic_trees()))
def test_newton_euler_equals_lagrange_exactly(robot):
    from nedyn.symbolic import derive

    assert derive(robot, method="newton-euler").equals(derive(robot, method="lagrange"))
