"""One arm everywhere: 2r is the lecture arm, 2r:... changes its parameters, --payload and --degrees,
loads from positions only, and inputs that do not fit refused in one line."""

import csv

import numpy as np
import pytest

import nedyn
from nedyn.cli import main
from nedyn.logs.tables import read_csv


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def test_2r_is_the_lecture_arm_with_documented_values():
    arm = nedyn.load_robot("2r")
    b1, b2 = arm.bodies
    assert (b1.mass, b2.mass, b2.translation[0], arm.frame("tool").transform[0, 3]) == (2.0, 1.0, 1.0, 0.8)
    assert b1.com[0] == 0.5 and b2.com[0] == pytest.approx(0.4)
    assert b1.inertia[2, 2] == pytest.approx(2.0 / 12) and b2.inertia[2, 2] == pytest.approx(0.64 / 12)
    assert nedyn.planar_2r(preset="lecture").bodies[0].mass == 2.0
    # the lecture job, the CLI's 2r and lecture_arm() are one arm: same torques at a random state
    from nedyn.lecture import lecture_robots

    state = ([0.3, -0.7], [1.1, 0.4], [-0.6, 2.0])
    job, _ = lecture_robots()
    np.testing.assert_array_equal(nedyn.inverse_dynamics(job, *state), nedyn.inverse_dynamics(arm, *state))


def test_2r_spec_changes_parameters():
    arm = nedyn.load_robot("2r:m2=1.5, l2=0.9,I1=0.2,g=9.80665")
    b1, b2 = arm.bodies
    assert b2.mass == 1.5 and b1.mass == 2.0 and arm.frame("tool").transform[0, 3] == 0.9
    assert b2.com[0] == pytest.approx(0.45) and b1.inertia[2, 2] == 0.2
    assert b2.inertia[2, 2] == pytest.approx(1.5 * 0.81 / 12)
    np.testing.assert_allclose(arm.gravity, [0, -9.80665, 0])


@pytest.mark.parametrize("spec, message", [
    ("2r:m3=1", "unknown parameter 'm3'"),
    ("2r:l1=-1", "l1=-1 is negative"),
    ("2r:m1=nan", "is not a plain finite number"),
    ("2r:m1=inf", "is not a plain finite number"),
    ("2r:m1=True", "is not a plain finite number"),
    ("2r:m1=2*3", "is not a plain finite number"),
    ("2r:m1", "expected name=value"),
    ("2r:m1=1,m1=2", "given twice"),
    ("2r:", "nothing after ':'"),
])
def test_bad_2r_specs_exit_2_in_one_line(tmp_path, capsys, spec, message):
    assert main(["simulate", spec, "--q0", "0,0", "--duration", "0.1", "--out", str(tmp_path / "o"),
                 "--no-animation"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error:") and message in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_simulate_takes_degrees_and_a_payload(tmp_path, capsys):
    out = tmp_path / "deg"
    assert main(["simulate", "2r:g=0", "--q0", "30", "-45", "--qd0", "0,0", "--degrees", "--duration", "0.2",
                 "--payload", "m=2,com=0.8,0,0", "--out", str(out), "--no-animation"]) == 0
    _, data = read_csv(str(out / "simulation.csv"))
    np.testing.assert_allclose(data[0, 1:3], np.radians([30, -45]), rtol=1e-9)     # files stay in rad (10 digits)
    np.testing.assert_allclose(data[:, 1:3], np.broadcast_to(np.radians([30, -45]), (len(data), 2)), atol=1e-9)
    text = capsys.readouterr().out
    assert "final q = [30 deg, -45 deg]" in text and "payload m=2" in text


def test_simulate_payload_is_carried(tmp_path):
    out = tmp_path / "p"
    assert main(["simulate", "2r", "--q0", "0,0", "--duration", "0.3", "--payload", "m=3,frame=tool", "--out", str(out),
                 "--no-animation"]) == 0
    final = read_csv(str(out / "simulation.csv"))[1][-1, 1:3]
    loaded = nedyn.lecture_arm().with_payload(3.0, [0, 0, 0], frame="tool")
    np.testing.assert_allclose(final, nedyn.simulate(loaded, [0, 0], None, 0.3).q[-1], atol=1e-9)
    assert abs(final - nedyn.simulate(nedyn.lecture_arm(), [0, 0], None, 0.3).q[-1]).max() > 0.01


def test_control_duration_is_the_motion_and_hold_is_explicit(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["control", "2r", "--to", "40", "-20", "--degrees", "--duration", "0.5", "--out", str(out),
                 "--no-animation"]) == 0
    header, data = read_csv(str(out / "control.csv"))
    assert data[-1, 0] == pytest.approx(0.5)
    np.testing.assert_allclose(data[-1, [header.index("q_ref1"), header.index("q_ref2")]], np.radians([40, -20]))
    text = capsys.readouterr().out
    assert "in 0.5 s, then 0 s held" in text and "deg" in text
    assert main(["control", "2r", "--to", "0.1,0", "--duration", "0.3", "--hold", "0.2", "--out", str(tmp_path / "h"),
                 "--no-animation"]) == 0
    assert read_csv(str(tmp_path / "h" / "control.csv"))[1][-1, 0] == pytest.approx(0.5)


def test_loads_estimates_rates_from_positions_and_writes_q(tmp_path, capsys):
    robot = nedyn.lecture_arm()
    t = np.linspace(0, 2, 401)
    traj = nedyn.quintic([0.0, 0.0], [1.0, -0.5], 2.0)
    q, qd, qdd = traj(t)
    path = tmp_path / "q.csv"
    lines = ["t,q1,q2"] + [f"{a:.17g},{b:.17g},{c:.17g}" for a, b, c in zip(t, q[:, 0], q[:, 1], strict=True)]
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "loads.csv"
    assert main(["loads", "2r", "--trajectory", str(path), "--out", str(out), "--plot", str(tmp_path / "s.png")]) == 0
    header, data = read_csv(str(out))
    assert header[:7] == ["t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2"]
    np.testing.assert_allclose(data[:, 1:3], q, atol=1e-12)
    tau = nedyn.inverse_dynamics(robot, q, qd, qdd)
    got = data[:, [header.index("tau1"), header.index("tau2")]]
    inner = slice(20, -20)          # the filter's end windows are less exact
    np.testing.assert_allclose(got[inner], tau[inner], atol=1e-3 * np.abs(tau).max())
    assert (tmp_path / "s.png").stat().st_size > 0
    # degrees: the same motion in columns named in degrees gives the same torques (no option needed: issue 16, 41)
    deg = tmp_path / "deg.csv"
    deg.write_text("\n".join(["t,q1_deg,q2_deg"] + [f"{a:.17g},{b:.17g},{c:.17g}" for a, b, c in
                                                    zip(t, np.degrees(q[:, 0]), np.degrees(q[:, 1]), strict=True)])
                   + "\n")
    assert main(["loads", "2r", "--trajectory", str(deg), "--out", str(tmp_path / "d.csv")]) == 0
    np.testing.assert_allclose(read_csv(str(tmp_path / "d.csv"))[1], data, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("content, message", [
    ("t,q1,q2,q3\n0,0,0,0\n", "column 'q3': robot 'planar_2r' has 2 joints"),
    ("q1,q2\n0,0\n", "no qd columns and no 't' column"),
    ("t,q1,q2,qd1\n0,0,0,0\n", "missing column 'qd2'"),
])
def test_loads_refuses_files_that_do_not_fit(tmp_path, capsys, content, message):
    path = tmp_path / "t.csv"
    path.write_text(content)
    assert main(["loads", "2r", "--trajectory", str(path), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.mark.parametrize("command", [["lecture"], ["simulate", "2r", "--q0", "0,0", "--duration", "0.1",
                                                   "--no-animation"]])
def test_a_file_where_the_folder_belongs(tmp_path, capsys, command):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for out in (blocker, blocker / "sub"):
        assert main(command + ["--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("nedyn: error: --out:") and "is not a folder" in err and err.count("\n") == 1
        assert "Errno" not in err


def test_lecture_for_the_students_arm_and_payload(tmp_path, capsys):
    out = tmp_path / "mine"
    assert main(["lecture", "--param", "m2=1.5", "--param", "l2=0.9,lc2=0.5", "--payload", "m=3,frame=tool",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "m2 = 1.5" in text and "l2 = 0.9" in text and "Payload: 3 kg" in text
    # the files are the student's arm carrying the payload: torques from the library agree
    arm = nedyn.lecture_arm(m2=1.5, l2=0.9, lc2=0.5).with_payload(3.0, [0, 0, 0], frame="tool")
    header, data = read_csv(str(out / "lecture_loads.csv"))
    k = 37
    state = [data[k, [header.index(f"{p}{i}") for i in (1, 2)]] for p in ("q", "qd", "qdd")]
    np.testing.assert_allclose(data[k, [header.index("tau1"), header.index("tau2")]],
                               nedyn.inverse_dynamics(arm, *state), rtol=1e-8)
    # at rest, horizontal: joint 1 carries everything, (m1 + m2 + payload) g
    assert "W = (m1 + m2 + payload) g = 63.765 N" in text
    # the closed form still holds: the payload on link 2's axis only changes m2, lc2 and I2
    line = next(s for s in text.splitlines() if s.startswith("Recursion vs the closed form"))
    assert float(line.split("largest difference ")[1].split()[0]) < 1e-9
    assert "unknown 3 kg payload" in text
    assert main(["lecture", "--param", "m9=1", "--out", str(tmp_path / "x")]) == 2
    assert "unknown parameter 'm9'" in capsys.readouterr().err


def test_a_file_output_where_a_folder_is(tmp_path, capsys):
    traj = tmp_path / "t.csv"
    traj.write_text("q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0\n")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for argv in (["loads", "2r", "--trajectory", str(traj), "--out", str(tmp_path)],
                 ["loads", "2r", "--trajectory", str(traj), "--out", str(blocker / "o.csv")],
                 ["trajectory", "2r", "--to", "1,0", "--duration", "1", "--out", str(blocker / "o.csv"), "--force"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("nedyn: error: --out:") and "Errno" not in err and err.count("\n") == 1
