"""``nedyn trajectory``: a file the other commands accept, quintic and spline, degrees, payload, bad input."""

import numpy as np
import pytest

import nedyn
from nedyn.cli import main
from nedyn.logs.tables import read_csv


def _column(header, data, name):
    return data[:, header.index(name)]


def test_quintic_file_is_read_by_loads_and_simulate(tmp_path, capsys):
    traj = tmp_path / "traj.csv"
    assert main(["trajectory", "2r", "--to", "60", "-30", "--from", "-90,0", "--degrees", "--duration", "1",
                 "--out", str(traj)]) == 0
    header, data = read_csv(str(traj))
    assert header[:3] == ["t", "q1", "q2"] and header[-2:] == ["tau1", "tau2"] and len(data) == 101
    # the textbook quintic: at half time half way, at rest at both ends
    q1 = _column(header, data, "q1")
    assert q1[0] == pytest.approx(np.radians(-90)) and q1[-1] == pytest.approx(np.radians(60))
    assert q1[50] == pytest.approx(np.radians(-15), abs=1e-9)
    assert _column(header, data, "qd1")[[0, -1]] == pytest.approx([0, 0], abs=1e-12)
    robot = nedyn.lecture_arm()
    state = [data[:, [header.index(f"{p}{i}") for i in (1, 2)]] for p in ("q", "qd", "qdd")]
    np.testing.assert_allclose(data[:, -2:], nedyn.inverse_dynamics(robot, *state), rtol=1e-8, atol=1e-8)
    assert "peak |tau|" in capsys.readouterr().out
    # nedyn loads takes it as it is
    out = tmp_path / "loads.csv"
    assert main(["loads", "2r", "--trajectory", str(traj), "--out", str(out)]) == 0
    lh, ld = read_csv(str(out))
    np.testing.assert_allclose(_column(lh, ld, "tau1"), _column(header, data, "tau1"), rtol=1e-8, atol=1e-8)
    # nedyn simulate replays its torques open loop and follows the motion
    sim = tmp_path / "sim"
    assert main(["simulate", "2r", "--q0", "-90", "0", "--degrees", "--duration", "1", "--torque", str(traj),
                 "--out", str(sim), "--no-animation"]) == 0
    _, sd = read_csv(str(sim / "simulation.csv"))
    assert abs(sd[-1, 1] - np.radians(60)) < 2e-3 and abs(sd[-1, 2] - np.radians(-30)) < 2e-3


def test_spline_through_via_points_with_a_payload(tmp_path):
    traj = tmp_path / "s.csv"
    assert main(["trajectory", "2r", "--to", "1,0", "--via", "0.5,0.5", "--kind", "spline", "--duration", "2",
                 "--rate", "50", "--payload", "m=2,frame=tool", "--out", str(traj)]) == 0
    header, data = read_csv(str(traj))
    assert len(data) == 101
    np.testing.assert_allclose(data[50, 1:3], [0.5, 0.5], atol=1e-9)           # through the way point at t = 1 s
    loaded = nedyn.lecture_arm().with_payload(2.0, [0, 0, 0], frame="tool")
    state = [data[:, [header.index(f"{p}{i}") for i in (1, 2)]] for p in ("q", "qd", "qdd")]
    np.testing.assert_allclose(data[:, -2:], nedyn.inverse_dynamics(loaded, *state), rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("extra, message", [
    (["--to", "1"], "--to: expected 2"),
    (["--to", "1,0", "--via", "0,0", "--kind", "spline", "--dwell", "0.5"], "--dwell: a spline does not stop"),
    (["--to", "1,0@0.5", "--via", "0,1@1.0"], "way point 2: arrival at 0.5 s is not after the move starts (1 s"),
    (["--to", "1,0@x"], "--to 1,0@x: after @ a time in s"),
    (["--to", "1,0", "--duration", "0"], "--duration"),
    (["--to", "1,0", "--rate", "-5"], "--rate"),
])
def test_bad_input(tmp_path, capsys, extra, message):
    argv = ["trajectory", "2r", "--duration", "1", "--out", str(tmp_path / "t.csv")] + extra
    if "--duration" in extra:
        argv = ["trajectory", "2r", "--out", str(tmp_path / "t.csv")] + extra
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "t.csv").exists()


def test_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "t.csv"
    out.write_text("keep")
    assert main(["trajectory", "2r", "--to", "1,0", "--duration", "1", "--out", str(out)]) == 2
    assert out.read_text() == "keep" and "--force" in capsys.readouterr().err
