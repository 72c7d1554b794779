"""LoadData.std, the standard deviations in the controller's units, agree with a Monte Carlo of the estimate:
the same experiment identified again and again under fresh torque noise, the spread of each written field."""

import numpy as np
import payload_cases as cases
import pytest
from conftest import urdf_path
from scipy.spatial.transform import Rotation
from threadpoolctl import threadpool_limits

import nedyn
from nedyn.identification import experiment
from nedyn.identification.load_data import load_data, quaternion_matrix

RUNS, RATE, NOISE = 100, 25.0, 0.01
REPORTED = 10               # runs whose reported std is averaged (each one's is nearly the same)
VENDORS = ("kuka", "abb", "ur")


@pytest.fixture(scope="module")
def ur5():
    return nedyn.from_urdf(urdf_path("ur5"))


@pytest.fixture(scope="module")
def monte_carlo(ur5):
    """RUNS identifications of one experiment (UR5, 10 s at 25 Hz, qd and qdd given) under fresh 1 % torque noise:
    each run's written fields, and the std the first runs report."""
    traj = cases.excitation(ur5, 0)
    plant = ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA)
    rng = np.random.default_rng(17)
    fields, reported = {v: [] for v in VENDORS}, {v: [] for v in VENDORS}
    with threadpool_limits(1):          # small least-squares problems: BLAS threads only contend
        for run in range(RUNS):
            t, q, qd, qdd, tau = experiment.measure(plant, traj, RATE, NOISE, 0.0, rng)
            est = nedyn.identify_payload(ur5, t, q, tau, qd=qd, qdd=qdd, frame="tool0")
            _, mass, com, inertia, _ = est.in_frame(None)
            for v in VENDORS:
                fields[v].append(load_data(v, mass, com, inertia).fields)
                if run < REPORTED:
                    reported[v].append(est.to_load_data(v).std)
    return fields, reported


def _spread(values, key):
    """Per component: the standard deviation of a field over the runs (angles unwrapped; aom as turns, degrees)."""
    if key == "aom":
        mean = quaternion_matrix(values[0])
        turns = [np.degrees(Rotation.from_matrix(quaternion_matrix(v) @ mean.T).as_rotvec()) for v in values]
        return np.std(turns, axis=0, ddof=1)
    x = np.array(values, dtype=float)
    if key in ("A", "B", "C"):
        x = (x - x[0] + 180.0) % 360.0 - 180.0
    return np.atleast_1d(np.std(x, axis=0, ddof=1))


@pytest.mark.parametrize("vendor", VENDORS)
def test_std_in_the_controllers_units_matches_a_monte_carlo(monte_carlo, vendor):
    fields, reported = monte_carlo[0][vendor], monte_carlo[1][vendor]
    for key in fields[0]:
        empirical = _spread([f[key] for f in fields], key)
        mean = np.mean([np.atleast_1d(std[key]) for std in reported], axis=0)
        ratio = mean / empirical
        assert np.all((ratio > 0.8) & (ratio < 1.2)), f"{vendor} {key}: reported {mean}, Monte Carlo {empirical}"


def test_units_of_the_std(ur5):
    """KUKA's X is in mm and UR's cog in m: the same spread, a thousand times apart; UR's mass is KUKA's M."""
    plant = ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA)
    t, q, qd, qdd, tau = experiment.measure(plant, cases.excitation(ur5, 0), RATE, NOISE, 0.0,
                                            np.random.default_rng(3))
    est = nedyn.identify_payload(ur5, t, q, tau, qd=qd, qdd=qdd, frame="tool0")
    kuka, ur = est.to_load_data("kuka"), est.to_load_data("ur")
    assert kuka.std["X"] == pytest.approx(1e3 * ur.std["cog"][0], rel=1e-6)
    assert kuka.std["M"] == pytest.approx(ur.std["mass"], rel=1e-9) == pytest.approx(est.mass_std, rel=1e-6)
    assert load_data("kuka", 1.0, (0, 0, 0), np.eye(3) * 0.01).std is None   # no estimate, no std
