"""The quick mass check from static poses: mass within 0.5 % and centre of mass within 1 mm from 6 well-spread poses
with 0.5 % torque noise (against the payload put on the model, the torques from the model's gravity); its guards."""

import numpy as np
import payload_cases as cases
import pytest
from conftest import urdf_path

import nedyn
from nedyn.identification.static import still_poses

NOISE = 0.005               # of each joint's rms torque over the poses


@pytest.fixture(scope="module")
def ur5():
    return nedyn.from_urdf(urdf_path("ur5"))


def _noisy(tau, rng):
    return tau + NOISE * np.sqrt(np.mean(tau ** 2, axis=0)) * rng.normal(size=tau.shape)


@pytest.mark.parametrize("unloaded", [False, True])
def test_six_static_poses_give_mass_and_centre_of_mass(ur5, unloaded):
    poses = nedyn.static_poses(ur5, 6, frame="tool0")
    assert poses.shape == (6, 6) and np.all(poses >= ur5.lower) and np.all(poses <= ur5.upper)
    truth = ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA, frame="tool0")
    worst = [0.0, 0.0]
    for seed in range(10):                      # ten draws of the noise, every one within the targets
        rng = np.random.default_rng(seed)
        tau = _noisy(nedyn.gravity_torques(truth, poses), rng)
        tau0 = _noisy(nedyn.gravity_torques(ur5, poses), rng) if unloaded else None
        est = nedyn.identify_payload_static(ur5, poses, tau, tau_unloaded=tau0, frame="tool0")
        assert est.fit_ok and est.condition < 10 and est.frame == "tool0"
        worst = [max(worst[0], abs(est.mass - cases.MASS) / cases.MASS),
                 max(worst[1], np.abs(est.com - cases.COM).max())]
        # the reported standard deviations are of the errors' size
        assert abs(est.mass - cases.MASS) < 4 * est.mass_std
    assert worst[0] < 5e-3 and worst[1] < 1e-3, worst


def test_poses_that_do_not_turn_the_wrist_are_refused_or_flagged(ur5):
    truth = ur5.with_payload(cases.MASS, cases.COM, frame="tool0")
    same = np.tile([0.0, -1.0, 1.0, -1.5, -1.5, 0.0], (4, 1))
    with pytest.raises(ValueError, match="the poses do not determine the mass and the centre of mass"):
        nedyn.identify_payload_static(ur5, same, nedyn.gravity_torques(truth, same), frame="tool0")
    near = same + np.random.default_rng(0).normal(scale=0.005, size=same.shape)    # barely different
    with pytest.warns(UserWarning, match="the static poses are too alike"):
        est = nedyn.identify_payload_static(ur5, near, nedyn.gravity_torques(truth, near), frame="tool0")
    assert not est.fit_ok and est.condition > 100
    with pytest.raises(ValueError, match="2 poses are too few"):
        nedyn.identify_payload_static(ur5, same[:2], nedyn.gravity_torques(truth, same[:2]))


def test_still_segments_become_poses():
    t = np.arange(0, 6, 0.01)
    q = np.zeros((t.size, 2))
    q[t >= 2, 0], q[t >= 4, 1] = 0.5, 0.7           # three holds of 2 s, moves between them in one step
    q[(t > 1.95) & (t < 2.05), 0] = 0.25             # a short move: not a pose
    tau = q * 10.0
    poses, torques, spans = still_poses(t, q, tau)
    np.testing.assert_allclose(poses, [[0, 0], [0.5, 0], [0.5, 0.7]])
    np.testing.assert_allclose(torques, 10 * poses)
    assert len(spans) == 3 and spans[0][0] == 0.0


def test_the_static_check_on_the_command_line(ur5, tmp_path, capsys):
    """nedyn calibrate --static on a table of one row per pose (t = 0, 1, 2, ...): mass and centre of mass, no load
    data (the inertia is not estimated)."""
    import json

    from nedyn.cli import main

    poses = nedyn.static_poses(ur5, 6, frame="tool0")
    tau = _noisy(nedyn.gravity_torques(ur5.with_payload(cases.MASS, cases.COM, frame="tool0"), poses),
                 np.random.default_rng(1))
    log = tmp_path / "poses.csv"
    header = ["t"] + [f"q{j}" for j in range(1, 7)] + [f"tau{j}" for j in range(1, 7)]
    np.savetxt(log, np.column_stack([np.arange(6.0), poses, tau]), delimiter=",", header=",".join(header),
               comments="")
    path, out = urdf_path("ur5"), tmp_path / "static"
    assert main(["calibrate", path, "--log", str(log), "--static", "--frame", "tool0", "--out", str(out)]) == 0, \
        capsys.readouterr().err
    result = json.loads((out / "payload.json").read_text())
    assert result["poses"] == 6 and result["fit_ok"] and result["frame"] == "tool0"
    assert abs(result["values"]["mass"] - cases.MASS) < 5e-3 * cases.MASS
    assert max(abs(result["values"][k] - c) for k, c in zip(("com_x", "com_y", "com_z"), cases.COM, strict=True)) < 1e-3
    assert "# Static mass check on body" in (out / "report.md").read_text()
    assert main(["calibrate", path, "--log", str(log), "--static", "--vendor", "kuka", "--out",
                 str(tmp_path / "x")]) == 2
    assert "--vendor: the static check estimates no inertia" in capsys.readouterr().err
