"""M, C, g, energies and the Jacobian against Pinocchio, the 2R closed form and finite differences."""

import numpy as np
import pytest
from conftest import URDFS, pin_config, urdf_path

import nedyn

pin = pytest.importorskip("pinocchio")

SAMPLES = 40
# all seven URDFs: serial arms, arms with prismatic fingers, trees (the README's claim)
ROBOTS = sorted(URDFS)


def _models(name):
    path = urdf_path(name)
    return nedyn.from_urdf(path).with_joint_params(viscous=0.0, coulomb=0.0), pin.buildModelFromUrdf(path)


def _states(rng, robot, count=SAMPLES):
    shape = (count, robot.n)
    return rng.uniform(-np.pi, np.pi, shape), rng.uniform(-3, 3, shape)


def _close(actual, expected, rtol=1e-9):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


@pytest.mark.parametrize("name", ROBOTS)
def test_mass_matrix_velocity_terms_gravity_match_pinocchio(name, rng):
    robot, model = _models(name)
    data = model.createData()
    q, qd = _states(rng, robot)
    big_m = nedyn.mass_matrix(robot, q)
    big_c = nedyn.coriolis_matrix(robot, q, qd)
    g = nedyn.gravity_torques(robot, q)
    h = nedyn.nonlinear_effects(robot, q, qd)
    for k in range(SAMPLES):
        pq = pin_config(model, q[k])
        expected_m = pin.crba(model, data, pq)
        expected_m = np.triu(expected_m) + np.triu(expected_m, 1).T
        _close(big_m[k], expected_m)
        expected_g = pin.computeGeneralizedGravity(model, data, pq)
        expected_h = pin.nonLinearEffects(model, data, pq, qd[k])
        _close(g[k], expected_g)
        _close(h[k], expected_h)
        _close(big_c[k] @ qd[k], expected_h - expected_g)


@pytest.mark.parametrize("name", ROBOTS)
def test_coriolis_matrix_equals_pinocchios_christoffel_matrix(name, rng):
    """Entry by entry (this was a strict xfail while C was another valid factorisation: entries differed by up
    to 1.2 on the UR5 and 12.4 on the Panda)."""
    robot, model = _models(name)
    data = model.createData()
    q, qd = _states(rng, robot, 10)
    big_c = nedyn.coriolis_matrix(robot, q, qd)
    for k in range(10):
        _close(big_c[k], pin.computeCoriolisMatrix(model, data, pin_config(model, q[k]), qd[k]))


@pytest.mark.parametrize("name", ROBOTS)
def test_energies_match_pinocchio(name, rng):
    robot, model = _models(name)
    data = model.createData()
    q, qd = _states(rng, robot, 10)
    kinetic = nedyn.kinetic_energy(robot, q, qd)
    potential = nedyn.potential_energy(robot, q)
    assert kinetic.shape == potential.shape == (10,)
    for k in range(10):
        pq = pin_config(model, q[k])
        _close(kinetic[k], pin.computeKineticEnergy(model, data, pq, qd[k]))
        _close(potential[k], pin.computePotentialEnergy(model, data, pq))
        # and 1/2 qd^T M qd, from the other algorithm
        _close(kinetic[k], 0.5 * qd[k] @ nedyn.mass_matrix(robot, q[k]) @ qd[k])


@pytest.mark.parametrize("name", ["ur5", "baxter", "panda"])
def test_mdot_minus_2c_is_skew_symmetric(name, rng):
    """dM/dt along qd, by central differences, against C: M' - 2C skew, so M' = C + C^T here."""
    robot, _ = _models(name)
    q, qd = _states(rng, robot, 10)
    step = 1e-6
    for k in range(10):
        ahead, behind = q[k] + step * qd[k], q[k] - step * qd[k]
        mdot = (nedyn.mass_matrix(robot, ahead) - nedyn.mass_matrix(robot, behind)) / (2 * step)
        c = nedyn.coriolis_matrix(robot, q[k], qd[k])
        s = mdot - 2 * c
        scale = max(1.0, np.abs(mdot).max())
        np.testing.assert_allclose(s + s.T, 0.0, atol=1e-6 * scale)


def test_planar_2r_closed_form():
    """The lecture's H(theta) and gravity vector (Asada ch. 7: the slide's misprints corrected)."""
    m1, m2, l1, l2, g = 1.5, 0.8, 0.7, 0.5, 9.81
    lc1, lc2, i1, i2 = 0.3, 0.2, 0.05, 0.02
    robot = nedyn.planar_2r(m1=m1, m2=m2, l1=l1, l2=l2, lc1=lc1, lc2=lc2, I1=i1, I2=i2, g=g)
    for t1, t2 in [(0.3, -1.1), (2.0, 0.4), (-0.7, 2.9)]:
        c2 = np.cos(t2)
        h11 = m1 * lc1 ** 2 + i1 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2) + i2
        h12 = m2 * (lc2 ** 2 + l1 * lc2 * c2) + i2
        h22 = m2 * lc2 ** 2 + i2
        np.testing.assert_allclose(nedyn.mass_matrix(robot, [t1, t2]), [[h11, h12], [h12, h22]], rtol=1e-12)
        g1 = m1 * g * lc1 * np.cos(t1) + m2 * g * (l1 * np.cos(t1) + lc2 * np.cos(t1 + t2))
        g2 = m2 * g * lc2 * np.cos(t1 + t2)
        np.testing.assert_allclose(nedyn.gravity_torques(robot, [t1, t2]), [g1, g2], rtol=1e-12)
        # velocity terms: h = m2 l1 lc2 s2; tau_v = (-h qd2^2 - 2 h qd1 qd2, h qd1^2)
        qd1, qd2 = 0.9, -1.7
        hh = m2 * l1 * lc2 * np.sin(t2)
        np.testing.assert_allclose(nedyn.coriolis_matrix(robot, [t1, t2], [qd1, qd2]) @ [qd1, qd2],
                                   [-hh * qd2 ** 2 - 2 * hh * qd1 * qd2, hh * qd1 ** 2], rtol=1e-12, atol=1e-12)


def test_armature_on_the_diagonal(rng):
    robot, _ = _models("ur5")
    arm = np.linspace(0.1, 0.6, robot.n)
    q = rng.uniform(-1, 1, robot.n)
    np.testing.assert_allclose(nedyn.mass_matrix(robot.with_joint_params(armature=arm), q),
                               nedyn.mass_matrix(robot, q) + np.diag(arm), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_jacobian_matches_pinocchio(name, rng):
    robot, model = _models(name)
    data = model.createData()
    frame = robot.body_names[-1]
    fid = model.getFrameId(frame)
    q, _ = _states(rng, robot, 5)
    jac = nedyn.jacobian(robot, q, frame)
    assert jac.shape == (5, 6, robot.n)
    for k in range(5):
        pq = pin_config(model, q[k])
        expected = pin.computeFrameJacobian(model, data, pq, fid, pin.LOCAL_WORLD_ALIGNED)
        _close(jac[k], expected)


def test_jacobian_by_finite_differences_of_the_pose():
    robot = nedyn.planar_2r(l1=0.7, l2=0.4)
    q = np.array([0.4, 1.1])
    jac = nedyn.jacobian(robot, q)
    step = 1e-6
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = step
        dp = (nedyn.frame_pose(robot, q + dq)[:3, 3] - nedyn.frame_pose(robot, q - dq)[:3, 3]) / (2 * step)
        np.testing.assert_allclose(jac[:3, j], dp, atol=1e-8)
    np.testing.assert_allclose(jac[3:], [[0, 0], [0, 0], [1, 1]])


def test_batch_shapes_and_broadcasting(rng):
    robot, _ = _models("ur5")
    q = rng.uniform(-1, 1, (3, 4, robot.n))
    qd = rng.uniform(-1, 1, robot.n)
    assert nedyn.mass_matrix(robot, q).shape == (3, 4, 6, 6)
    assert nedyn.coriolis_matrix(robot, q, qd).shape == (3, 4, 6, 6)
    assert nedyn.kinetic_energy(robot, q, qd).shape == (3, 4)
    assert nedyn.potential_energy(robot, q).shape == (3, 4)
    np.testing.assert_allclose(nedyn.mass_matrix(robot, q)[2, 1], nedyn.mass_matrix(robot, q[2, 1]),
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(nedyn.coriolis_matrix(robot, q, qd)[0, 3],
                               nedyn.coriolis_matrix(robot, q[0, 3], qd), rtol=1e-12, atol=1e-12)
    assert nedyn.mass_matrix(robot, q[0, :0]).shape == (0, 6, 6)
    assert nedyn.mass_matrix(robot, list(q[0, 0])).shape == (6, 6)


def test_bad_input_names_the_argument():
    robot = nedyn.planar_2r()
    with pytest.raises(ValueError, match="q: expected shape"):
        nedyn.mass_matrix(robot, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="qd contains NaN"):
        nedyn.coriolis_matrix(robot, [0.0, 0.0], [np.nan, 0.0])
    with pytest.raises(ValueError, match=r"q contains NaN.*batch index \(1,\)"):
        nedyn.mass_matrix(robot, [[0.0, 0.0], [np.inf, 0.0]])
    with pytest.raises(ValueError, match="q contains NaN"):
        nedyn.kinetic_energy(robot, np.array([np.nan, 0.0]), np.zeros(2))
