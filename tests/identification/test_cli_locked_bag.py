"""A Panda bag with the arm joints only (the fingers on another topic) calibrates with the fingers locked; without
the lock it is refused naming --lock."""

import json

import numpy as np
import payload_cases as cases
import pytest
from bags import write_joint_states
from conftest import urdf_path

import nedyn
from nedyn.cli import main

RATE = 250.0
FINGERS = {"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.03}
LOCK = "panda_finger_joint1=0.03,panda_finger_joint2=0.03"


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """A loaded and an unloaded run of the full Panda (fingers held at 3 cm, friction, 1 % torque noise), written as
    bags of the seven arm joints only, shuffled per message."""
    folder = tmp_path_factory.mktemp("panda")
    full = nedyn.from_urdf(urdf_path("panda"))
    arm = full.locked(FINGERS)
    traj = nedyn.excitation_trajectory(arm, cases.DURATION, seed=1, frame="panda_link8", iterations=10)
    t = np.arange(round(cases.DURATION * RATE) + 1) / RATE
    q, qd, qdd = traj(t)
    fingers = np.tile(list(FINGERS.values()), (t.size, 1))
    zeros = np.zeros_like(fingers)
    qf, qdf, qddf = (np.column_stack(x) for x in ((q, fingers), (qd, zeros), (qdd, zeros)))
    plant = full.with_joint_params(viscous=0.4, coulomb=0.6)
    rng = np.random.default_rng(11)
    names = list(full.joint_names[:7])
    paths = {}
    for label, model in (("loaded", plant.with_payload(cases.MASS, cases.COM, cases.INERTIA, frame="panda_link8")),
                         ("unloaded", plant)):
        tau = nedyn.inverse_dynamics(model, qf, qdf, qddf)[:, :7]
        tau = tau + 0.01 * np.sqrt(np.mean(tau ** 2, axis=0)) * rng.normal(size=tau.shape)
        order = [rng.permutation(7) for _ in t]
        stamps = (1_700_000_000 + t) * 1e9
        paths[label] = str(write_joint_states(
            folder / label, stamps.astype(np.int64), [[names[j] for j in o] for o in order],
            [q[k, o] for k, o in enumerate(order)], effort=[tau[k, o] for k, o in enumerate(order)]))
    return urdf_path("panda"), paths


def test_the_arm_only_bag_calibrates_with_the_fingers_locked(bags, tmp_path, capsys):
    path, logs = bags
    out = tmp_path / "cal"
    assert main(["calibrate", path, "--log", logs["loaded"], "--unloaded", logs["unloaded"], "--lock", LOCK,
                 "--frame", "panda_link8", "--out", str(out)]) == 0, capsys.readouterr().err
    result = json.loads((out / "payload.json").read_text())
    com = np.array([result["values"][k] for k in ("com_x", "com_y", "com_z")])
    assert result["fit_ok"] and abs(result["values"]["mass"] - cases.MASS) < 0.01 * cases.MASS
    assert np.abs(com - cases.COM).max() < 1e-3


def test_without_the_lock_the_missing_fingers_name_the_option(bags, tmp_path, capsys):
    path, logs = bags
    out = tmp_path / "cal"
    assert main(["calibrate", path, "--log", logs["loaded"], "--frame", "panda_link8", "--out", str(out)]) == 2
    lines = capsys.readouterr().err.splitlines()
    # the Panda's mimic finger gets its warning line as it loads; then the one error line
    assert all(line.startswith("nedyn: warning: ") and "mimic" in line for line in lines[:-1]), lines
    err = lines[-1]
    assert err.startswith("nedyn: error: ")
    assert "panda_finger_joint1" in err and "--lock" in err and not out.exists()
