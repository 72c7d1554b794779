"""nedyn calibrate with an unloaded run recorded apart: one sample shorter, first stamp 50 us later, the motion
7 ms later -- each aligned and calibrated to within 0.5 mm; a run of another motion is refused."""

import json

import numpy as np
import payload_cases as cases
import pytest
from conftest import urdf_path

import nedyn
from nedyn.cli import main

RATE = 250.0


@pytest.fixture(scope="module")
def setup():
    path = urdf_path("ur5")
    ur5 = nedyn.from_urdf(path)
    plant = ur5.with_joint_params(viscous=cases.VISCOUS, coulomb=cases.COULOMB)     # friction cancels in the pair
    return path, ur5, plant, cases.excitation(ur5, 0)


def _csv(path, t, q, tau):
    header = ["t"] + [f"q{j}" for j in range(1, 7)] + [f"tau{j}" for j in range(1, 7)]
    rows = np.column_stack([t, q, tau])
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(f"{v:.10g}" for v in r) for r in rows) + "\n")
    return str(path)


def _run(setup, tmp_path, stamps, motion_delay, seed, payload=True):
    """A run recorded at ``stamps`` (s, its own clock) of the motion started ``motion_delay`` s after its first stamp;
    the arm tracks exactly, torques with 1 % noise, positions with 1e-5 rad of encoder noise."""
    _, _, plant, traj = setup
    rng = np.random.default_rng(seed)
    q, qd, qdd = traj(stamps - stamps[0] - motion_delay)
    arm = plant.with_payload(cases.MASS, cases.COM, cases.INERTIA) if payload else plant
    tau = nedyn.inverse_dynamics(arm, q, qd, qdd)
    tau = tau + 0.01 * np.sqrt(np.mean(tau ** 2, axis=0)) * rng.normal(size=tau.shape)
    return _csv(tmp_path / f"run{seed}.csv", stamps, q + 1e-5 * rng.normal(size=q.shape), tau)


@pytest.mark.parametrize("case", ["one sample shorter", "first stamp 50 us later", "motion 7 ms later"])
def test_an_unloaded_run_recorded_apart_is_aligned(setup, tmp_path, capsys, case):
    path = setup[0]
    t = np.arange(round(cases.DURATION * RATE) + 1) / RATE
    rng = np.random.default_rng(4)
    jitter = rng.uniform(-4e-4, 4e-4, t.size)          # 10 % of the period: the reason for --resample
    loaded = _run(setup, tmp_path, 1000.0 + t + jitter, 0.0, 1)
    stamps, delay = {"one sample shorter": (t[:-1], 0.0), "first stamp 50 us later": (t + 50e-6, 0.0),
                     "motion 7 ms later": (t, 0.007)}[case]
    unloaded = _run(setup, tmp_path, 2000.0 + stamps + rng.uniform(-4e-4, 4e-4, stamps.size), delay, 2,
                    payload=False)
    out = tmp_path / "cal"
    assert main(["calibrate", path, "--log", loaded, "--unloaded", unloaded, "--resample", "250",
                 "--out", str(out)]) == 0, capsys.readouterr().err
    result = json.loads((out / "payload.json").read_text())
    com = np.array([result["values"][k] for k in ("com_x", "com_y", "com_z")])
    assert np.abs(com - cases.COM).max() < 5e-4 and result["fit_ok"]
    report = (out / "report.md").read_text()
    shift = float(report.split("the unloaded run shifted by ")[1].split(" ms")[0])
    assert shift == pytest.approx(1e3 * delay, abs=0.2)       # jittered stamps: the resampled grids differ a little


def test_an_unloaded_run_of_another_motion_is_refused(setup, tmp_path, capsys):
    path, ur5, plant, _ = setup
    t = np.arange(round(4.0 * RATE) + 1) / RATE
    loaded = _run(setup, tmp_path, t, 0.0, 1)
    other = nedyn.excitation_trajectory(ur5, 4.0, seed=9, iterations=1)
    q, qd, qdd = other(t)
    unloaded = _csv(tmp_path / "other.csv", t, q, nedyn.inverse_dynamics(plant, q, qd, qdd))
    out = tmp_path / "x"
    assert main(["calibrate", path, "--log", loaded, "--unloaded", unloaded, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error: tau_unloaded: the loaded and unloaded runs are not the same motion: joint ")
    assert err.count("\n") == 1 and not out.exists()
