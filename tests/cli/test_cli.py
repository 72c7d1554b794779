"""The command line: nedyn lecture, nedyn loads, and the Unix habits (exit 2, one line, no overwrite)."""

import csv
import os
import subprocess
import sys

import pytest

import nedyn
from nedyn.cli import main


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "nedyn", *args], capture_output=True, text=True)


def test_help_lists_commands():
    result = run_cli("--help")
    assert result.returncode == 0
    for command in ("lecture", "loads"):
        assert command in result.stdout


def test_lecture_writes_files_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["lecture", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "f01" in text and "tau1" in text
    for name in ("lecture_loads.csv", "torques.png", "reaction_forces.png", "arm.png"):
        assert (out / name).stat().st_size > 0
    before = (out / "lecture_loads.csv").read_bytes()
    assert main(["lecture", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("nedyn: error:") and "--force" in err and "\n" not in err
    assert (out / "lecture_loads.csv").read_bytes() == before
    assert main(["lecture", "--out", str(out), "--force"]) == 0


def test_lecture_csv_agrees_with_the_library(tmp_path):
    out = tmp_path / "o"
    assert main(["lecture", "--out", str(out)]) == 0
    with open(out / "lecture_loads.csv") as fh:
        rows = list(csv.DictReader(fh))
    row = rows[37]
    q = [float(row["q1"]), float(row["q2"])]
    qd = [float(row["qd1"]), float(row["qd2"])]
    qdd = [float(row["qdd1"]), float(row["qdd2"])]
    from nedyn.lecture import lecture_params

    p = lecture_params()
    robot = nedyn.planar_2r(**{k: p[k] for k in ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "g")})
    loads = nedyn.joint_loads(robot, q, qd, qdd)
    assert float(row["tau1"]) == pytest.approx(loads.tau[0], rel=1e-8)
    assert float(row["f1_y"]) == pytest.approx(loads.force[0, 1], rel=1e-8)


def _write(path, text):
    path.write_text(text)
    return str(path)


def test_loads_from_csv(tmp_path):
    traj = _write(tmp_path / "t.csv", "t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n0.1,0.3,-0.2,1,2,0.5,-1\n")
    out = tmp_path / "loads.csv"
    assert main(["loads", "2r", "--trajectory", traj, "--out", str(out)]) == 0
    with open(out) as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 and rows[0]["t"] == "0"
    expected = nedyn.joint_loads(nedyn.lecture_arm(), [0.3, -0.2], [1, 2], [0.5, -1])
    assert float(rows[1]["tau2"]) == pytest.approx(expected.tau[1], rel=1e-9)
    assert float(rows[1]["f2_x"]) == pytest.approx(expected.force[1, 0], rel=1e-9)
    assert float(rows[0]["f1_y"]) == pytest.approx((2 + 1) * 9.81, rel=1e-9)     # (m1 + m2) g of the lecture arm
    assert float(rows[1]["q2"]) == -0.2 and float(rows[1]["qdd1"]) == 0.5


def test_loads_accepts_joint_named_columns(tmp_path):
    traj = _write(tmp_path / "t.csv", "q_joint1,q_joint2,qd_joint1,qd_joint2,qdd_joint1,qdd_joint2\n0,0,0,0,0,0\n")
    out = tmp_path / "loads.csv"
    assert main(["loads", "2r", "--trajectory", traj, "--out", str(out)]) == 0


@pytest.mark.parametrize("content, message", [
    ("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n0.1,0.3,abc,1,2,0.5,-1\n",
     r"t.csv:3:3: column 'q2': 'abc' is not a number"),
    ("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0\n", r"t.csv:2:7: expected 7 columns, got 6"),
    ("t,q1,q2,qd1,qd2,qdd1\n0,0,0,0,0,0\n", r"t.csv:1: missing column 'qdd2'"),
    ("t,q1,q2,qd1,qd2,qdd1,qdd2\n", r"t.csv:2:1: the table has a header but no data rows"),
    ("t,q1,q1,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n", r"t.csv:1:3: column 'q1' appears twice"),
    ("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,nan,0,0,0,0\n", r"t.csv:2:3: column 'q2': value is not finite"),
    # stamps that go back, with the rates given (nothing to estimate, so nothing else would look at t)
    ("t,q1,q2,qd1,qd2,qdd1,qdd2\n" + "".join(f"{t},0,0,0,0,0,0\n" for t in (0, 0.1, 0.2, 0.3, 0.4, 0.1, 0.6)),
     r"t.csv:7:1: column 't': time stamp 0.1 does not follow 0.4 \(stamps must increase\)$"),
    ("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n",
     r"t.csv:3:1: column 't': time stamp 0 does not follow 0 \(stamps must increase\)$"),
])
def test_bad_trajectory_files_exit_2_with_one_line(tmp_path, capsys, content, message):
    traj = _write(tmp_path / "t.csv", content)
    out = tmp_path / "loads.csv"
    assert main(["loads", "2r", "--trajectory", traj, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    import re

    assert re.search(message, err), err
    assert not out.exists()


def test_loads_refuses_to_overwrite(tmp_path, capsys):
    traj = _write(tmp_path / "t.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0\n")
    out = tmp_path / "loads.csv"
    out.write_text("keep me")
    assert main(["loads", "2r", "--trajectory", traj, "--out", str(out)]) == 2
    assert out.read_text() == "keep me"
    assert "exists" in capsys.readouterr().err
    assert main(["loads", "2r", "--trajectory", traj, "--out", str(out), "--force"]) == 0
    assert out.read_text().startswith("q1,q2,qd1")


def test_loads_with_urdf_and_dh_file(tmp_path):
    from conftest import urdf_path

    robot = nedyn.from_urdf(urdf_path("ur5"))
    header = ",".join(f"{p}{i}" for p in ("q", "qd", "qdd") for i in range(1, 7))
    traj = _write(tmp_path / "t.csv", header + "\n" + ",".join(["0.1"] * 18) + "\n")
    out = tmp_path / "l.csv"
    assert main(["loads", urdf_path("ur5"), "--trajectory", traj, "--out", str(out), "--axes", "local"]) == 0
    with open(out) as fh:
        row = next(csv.DictReader(fh))
    expected = nedyn.joint_loads(robot, [0.1] * 6, [0.1] * 6, [0.1] * 6, axes="local")
    assert float(row["n3_y"]) == pytest.approx(expected.moment[2, 1], rel=1e-8)


def test_unknown_robot_and_bad_urdf(tmp_path, capsys):
    traj = _write(tmp_path / "t.csv", "q1\n0\n")
    assert main(["loads", "robot.step", "--trajectory", traj, "--out", str(tmp_path / "o.csv")]) == 2
    assert "unknown robot" in capsys.readouterr().err
    bad = _write(tmp_path / "bad.urdf", "<robot name='x'>\n<link name='a'>\n</robot>")
    assert main(["loads", bad, "--trajectory", traj, "--out", str(tmp_path / "o.csv")]) == 2
    assert "bad.urdf:3:" in capsys.readouterr().err


def test_console_script_is_installed():
    path = os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"]
    result = subprocess.run(["nedyn", "--version"], capture_output=True, text=True, env={**os.environ, "PATH": path})
    assert result.returncode == 0 and result.stdout.startswith("nedyn ")


def test_written_files_get_the_usual_permissions(tmp_path):
    from nedyn.io import atomic_write

    path = tmp_path / "x.csv"
    old = os.umask(0o022)
    try:
        atomic_write(str(path), "a,b\n")
    finally:
        os.umask(old)
    assert (path.stat().st_mode & 0o777) == 0o644
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".nedyn-")]


def test_the_published_puma560_loads_with_one_warning_line_per_body(capsys):
    import os

    path = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "puma560_published.toml")
    assert main(["eom", "--robot", path]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and all(line.startswith("nedyn: warning: body 'link") for line in err)
    assert "triangle inequality" in err[0] and "loaded as given (inertia_check='warn')" in err[1]
