"""A real cycle on the command line: moves and dwells, two payloads, a process wrench, the friction choice, and a
report that records its inputs; each number against a closed form, Pinocchio, or the files themselves."""

import csv
import hashlib
import re

import numpy as np
import pytest
from conftest import urdf_path

import nedyn
from nedyn.cli import main
from nedyn.logs.tables import read_csv

M1, M2, L1, L2, G = 2.0, 1.0, 1.0, 0.8, 9.81


def quintic_share(x):
    return x ** 3 * (10 - 15 * x + 6 * x ** 2)


def test_a_cycle_of_moves_and_dwells_and_the_same_from_a_cycle_file(tmp_path):
    out = tmp_path / "c.csv"
    assert main(["trajectory", "2r", "--via", "1,0.5@+0.5", "--to", "0,0@1.2", "--dwell", "0.2", "--rate", "200",
                 "--out", str(out)]) == 0
    header, data = read_csv(str(out))
    t, q1, qd1 = (data[:, header.index(c)] for c in ("t", "q1", "qd1"))
    assert t[-1] == pytest.approx(1.4)                        # 0.5 s out, 0.2 s stop, back by 1.2 s, 0.2 s stop
    at = np.searchsorted(t, 0.25)
    assert q1[at] == pytest.approx(quintic_share(0.5))         # half way out at half the move
    stop = (t > 0.5 + 1e-9) & (t < 0.7 - 1e-9)
    assert np.all(q1[stop] == 1.0) and np.all(qd1[stop] == 0.0)
    back = np.searchsorted(t, 0.7 + 0.25)
    assert q1[back] == pytest.approx(1 - quintic_share(0.5))   # the move back takes 1.2 - 0.7 = 0.5 s
    spec = tmp_path / "cycle.csv"
    spec.write_text("q1,q2,move,dwell\n0,0,0,0\n1,0.5,0.5,0.2\n0,0,0.5,0.2\n")
    again = tmp_path / "again.csv"
    assert main(["trajectory", "2r", "--cycle", str(spec), "--rate", "200", "--out", str(again)]) == 0
    np.testing.assert_array_equal(read_csv(str(again))[1], data)


def still_cycle(path, seconds=2.0, q=(0.0, 0.0)):
    t = np.arange(0.0, seconds + 1e-9, 0.01)
    rows = np.column_stack([t] + [np.full(t.size, v) for v in q] + [np.zeros((t.size, 4))])
    path.write_text("t,q1,q2,qd1,qd2,qdd1,qdd2\n" + "\n".join(",".join(f"{v:.12g}" for v in r) for r in rows) + "\n")
    return str(path)


def duty_row(path, joint):
    with open(path) as fh:
        return next(r for r in csv.DictReader(fh) if r["joint"] == joint)


def test_two_payloads_and_a_process_wrench_against_the_statics_of_the_arm(tmp_path, capsys):
    cycle = still_cycle(tmp_path / "c.csv")
    out = tmp_path / "o"
    argv = ["size", "2r", "--trajectory", cycle, "--payload", "m=2,frame=tool", "--payload",
            "m=0.5,com=0.1,0,0,inertia=0.01,0.02,0.03,rpy=0,0,1.5707963267948966,frame=tool",
            "--wrench", "force=0,-40,0,frame=tool,t=0.5:1.0", "--out", str(out)]
    assert main(argv) == 0
    # the arm held out along x: each weight and the downward push act at their distance from joint 1
    static = (M1 * L1 / 2 + M2 * (L1 + L2 / 2) + 2.0 * (L1 + L2) + 0.5 * (L1 + L2 + 0.1)) * G
    row = duty_row(out / "duty.csv", "joint1")
    assert float(row["peak_torque"]) == pytest.approx(static + 40 * (L1 + L2), rel=1e-9)
    assert 0.5 <= float(row["peak_torque_time"]) <= 1.0
    report = (out / "report.md").read_text()
    assert "| payload | m=0.5,com=0.1,0,0,inertia=0.01,0.02,0.03,rpy=0,0,1.5707963267948966,frame=tool |" in report
    assert "| process wrench | force=0,-40,0,frame=tool,t=0.5:1.0 |" in report
    assert "not moving (max |qd| = 0 <= 1e-06 rad/s" in report


def test_the_payload_orientation_turns_its_inertia():
    turned = nedyn.parse_payload("m=1,inertia=1,2,3,rpy=0,0,1.5707963267948966")["inertia"]
    np.testing.assert_allclose(turned, np.diag([2.0, 1.0, 3.0]), atol=1e-15)     # a quarter turn about z swaps x, y
    roll = 0.3
    rx = np.array([[1, 0, 0], [0, np.cos(roll), -np.sin(roll)], [0, np.sin(roll), np.cos(roll)]])
    np.testing.assert_allclose(nedyn.parse_payload(f"m=1,inertia=1,2,3,rpy={roll},0,0")["inertia"],
                               rx @ np.diag([1.0, 2.0, 3.0]) @ rx.T, atol=1e-15)


def sha_in(report, name):
    return re.search(re.escape(name) + r" \(sha256 ([0-9a-f]{64})\)", report).group(1)


def test_the_report_records_the_files_by_their_hashes_and_the_version(tmp_path):
    cycle = still_cycle(tmp_path / "c.csv", q=(0.3, -0.2))
    ratings = tmp_path / "r.toml"
    ratings.write_text("[joint1.gear]\nratio = 100\nrepeated_peak_torque = 100\n")
    out = tmp_path / "o"
    assert main(["size", "2r", "--trajectory", cycle, "--ratings", str(ratings), "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    for path in (cycle, str(ratings)):
        assert sha_in(report, path.split("/")[-1]) == hashlib.sha256(open(path, "rb").read()).hexdigest()
    assert f"| nedyn | {nedyn.__version__} |" in report and "| model | 2r (built in) |" in report
    assert report.startswith("# Ratings check of planar_2r (duty cycle): PASSED\n")
    assert report.index("| joint | most used | utilisation | margin | verdict |") < report.index("## Inputs")
    assert "joint dynamics | on: the model's joint friction and armature (the model has none)" in report


def test_joint_dynamics_off_gives_pinocchios_frictionless_torques(tmp_path):
    pin = pytest.importorskip("pinocchio")
    path = urdf_path("xarm7")
    robot = nedyn.from_urdf(path)
    rng = np.random.default_rng(4)
    q, qd, qdd = (rng.uniform(-1, 1, (40, robot.n)) for _ in range(3))
    traj = tmp_path / "t.csv"
    names = [f"{p}{i}" for p in ("q", "qd", "qdd") for i in range(1, robot.n + 1)]
    traj.write_text(",".join(names) + "\n" + "\n".join(",".join(f"{v:.17g}" for v in row)
                                                      for row in np.hstack([q, qd, qdd])) + "\n")
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    expected = np.array([pin.rnea(model, data, *state) for state in zip(q, qd, qdd, strict=True)])
    outputs = {}
    for choice in ("off", "on"):
        out = tmp_path / f"{choice}.csv"
        assert main(["loads", path, "--trajectory", str(traj), "--joint-dynamics", choice, "--out", str(out)]) == 0
        header, table = read_csv(str(out))
        outputs[choice] = table[:, [header.index(f"tau{i}") for i in range(1, robot.n + 1)]]
    np.testing.assert_allclose(outputs["off"], expected, rtol=1e-9, atol=1e-9)     # CSV: 10 significant digits
    viscous = np.array([b.viscous for b in robot.bodies])
    coulomb = np.array([b.coulomb for b in robot.bodies])
    np.testing.assert_allclose(outputs["on"] - expected, viscous * qd + coulomb * np.sign(qd), atol=1e-8 * np.abs(
        outputs["on"]).max())
    duty = nedyn.duty_cycle(robot, np.arange(40) * 0.01, q, qd, qdd, joint_dynamics=False)
    np.testing.assert_allclose(duty.tau, expected, rtol=1e-9, atol=1e-9)


def test_envelope_against_ratings_fails_by_the_momentary_peak_and_says_so(tmp_path, capsys):
    ratings = tmp_path / "r.toml"
    ratings.write_text("[joint1.gear]\nmomentary_peak_torque = 30\nestop_deceleration = 3\n"
                       "[joint1.bearing]\nstatic_rating = 5000\npitch_diameter = 0.05\n")
    out = tmp_path / "e"
    argv = ["envelope", "2r", "--samples", "2e3", "--qdd-max", "3", "5", "--qd-max", "0", "--ratings", str(ratings),
            "--out", str(out)]
    assert main(argv) == 1                                # the worst torque of joint 1 is 34.65 N m > 30 N m
    printed = capsys.readouterr().out
    assert "FAILED: joint1 gear.momentary_peak_torque at 1.16x" in printed
    assert "joint1: torque 34.65 N m, axial 0 N, radial 38.63 N, tilting 0 N m, drive torque 34.65 N m" in printed
    text = (out / "envelope.md").read_text()
    assert text.startswith("# Ratings check of planar_2r (envelope): FAILED")
    assert "converged: the two streams agree within" in text


def test_a_process_moment_in_the_frames_axes_adds_to_every_joint_about_the_same_axis(tmp_path):
    """The environment's moment of -2.5 N m about z on the 2r's tool (z: the joints' axis): each joint answers
    with +2.5 N m on top of its static torque, wherever along the arm the moment acts."""
    cycle = still_cycle(tmp_path / "c.csv")
    out = tmp_path / "o"
    assert main(["size", "2r", "--trajectory", cycle, "--wrench", "moment=0,0,-2.5,frame=tool,t=0.5:1.0",
                 "--out", str(out)]) == 0
    static = {"joint1": (M1 * L1 / 2 + M2 * (L1 + L2 / 2)) * G, "joint2": M2 * L2 / 2 * G}
    for joint, torque in static.items():
        row = duty_row(out / "duty.csv", joint)
        assert float(row["peak_torque"]) == pytest.approx(torque + 2.5, rel=1e-9), joint
        assert 0.5 <= float(row["peak_torque_time"]) <= 1.0


def test_one_bearing_centre_per_joint_for_the_duty_table_and_the_check(tmp_path, capsys):
    """The ratings' bearing.offset d of joint 1: at rest its moment lies along the axis, so the tilting moment
    about the bearing centre is exactly d F_r, F_r = (m1 + m2) g, in duty.csv and in the check alike."""
    cycle = still_cycle(tmp_path / "c.csv", q=(0.0, 0.7))
    ratings = tmp_path / "r.toml"
    ratings.write_text("[joint1.bearing]\noffset = 0.1\nallowable_tilting_moment = 2.5\n")
    out = tmp_path / "o"
    assert main(["size", "2r", "--trajectory", cycle, "--ratings", str(ratings), "--out", str(out)]) == 1
    tilting = 0.1 * (M1 + M2) * G                                  # 2.943 N m > 2.5 N m
    assert float(duty_row(out / "duty.csv", "joint1")["peak_tilting"]) == pytest.approx(tilting, rel=1e-12)
    assert f"FAILED: joint1 bearing.allowable_tilting_moment at {tilting / 2.5:.3g}x" in capsys.readouterr().out
    assert "| bearing centres (m) | joint1 0.1, joint2 0 |" in (out / "report.md").read_text()
    again = ["size", "2r", "--trajectory", cycle, "--ratings", str(ratings), "--offset", "0.05", "0",
             "--out", str(tmp_path / "p")]
    assert main(again) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bearing.offset 0.1 m of the ratings differs from the offset given (0.05 m)" in err[0]
    assert not (tmp_path / "p").exists()
