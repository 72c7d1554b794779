"""``nedyn simulate`` and ``nedyn control``: files written, the peak error printed, bad input in one line (exit 2)."""

import numpy as np
import pytest

from nedyn.cli import main
from nedyn.logs.tables import read_csv
from nedyn.model.specs import parse_payload


def test_simulate_passive_writes_csv_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "2r", "--duration", "0.5", "--q0", "0.5,0", "--out", str(out), "--no-animation"]) == 0
    header, data = read_csv(str(out / "simulation.csv"))
    assert header[:3] == ["t", "q1", "q2"]
    np.testing.assert_allclose(data[0, 1:3], [0.5, 0.0])
    assert data[-1, 0] == pytest.approx(0.5)
    # a passive run has zero torques: it draws the energy instead
    assert (out / "motion.png").stat().st_size > 0 and (out / "energy.png").stat().st_size > 0
    assert not (out / "torques.png").exists()
    assert "passive under gravity" in capsys.readouterr().out
    # a second run refuses to overwrite, in one line, before computing anything
    assert main(["simulate", "2r", "--duration", "0.5", "--q0", "0.5", "0", "--out", str(out), "--no-animation"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error:") and "--force" in err and err.count("\n") == 1


def test_simulate_with_a_torque_file_holding_the_arm(tmp_path):
    import nedyn

    robot = nedyn.lecture_arm()            # the CLI's 2r
    q0 = np.array([0.3, 0.4])
    g = nedyn.gravity_torques(robot, q0)
    path = tmp_path / "tau.csv"
    path.write_text(f"t,tau1,tau2\n0,{g[0]:.17g},{g[1]:.17g}\n1,{g[0]:.17g},{g[1]:.17g}\n")
    out = tmp_path / "held"
    assert main(["simulate", "2r", "--duration", "1", "--q0", "0.3,0.4", "--torque", str(path), "--out", str(out),
                 "--no-animation"]) == 0
    _, data = read_csv(str(out / "simulation.csv"))
    np.testing.assert_allclose(data[:, 1:3], np.broadcast_to(q0, (len(data), 2)), atol=1e-9)   # held still


def test_a_run_longer_than_the_torque_file_says_it_holds_the_last_torques(tmp_path, capsys):
    path = tmp_path / "tau.csv"
    path.write_text("t,tau1,tau2\n0,1,0\n0.5,2,0\n")
    args = ["simulate", "2r", "--q0", "0,0", "--torque", str(path), "--no-animation"]
    assert main(args + ["--duration", "0.5", "--out", str(tmp_path / "a")]) == 0
    assert "warning" not in capsys.readouterr().err
    assert main(args + ["--duration", "1.5", "--out", str(tmp_path / "b")]) == 0
    err = capsys.readouterr().err
    assert err == (f"nedyn: warning: --torque {path}: holding its last torques from t=0.5 s to the end of the run "
                   "(1.5 s)\n"), err
    path.write_text("t,tau1,tau2\n0.2,1,0\n0.5,2,0\n")
    assert main(args + ["--duration", "0.5", "--out", str(tmp_path / "c")]) == 0
    assert "holding its first torques until t=0.2 s\n" in capsys.readouterr().err


def test_a_torque_file_whose_stamps_go_back_is_refused_naming_the_line(tmp_path, capsys):
    path = tmp_path / "tau.csv"
    path.write_text("t,tau1,tau2\n0,1,0\n0.5,2,0\n0.25,2,0\n")
    out = tmp_path / "a"
    assert main(["simulate", "2r", "--q0", "0,0", "--torque", str(path), "--duration", "0.5", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err == (f"nedyn: error: {path}:4:1: column 't': time stamp 0.25 does not follow 0.5 (stamps must "
                   "increase)\n") and not out.exists()


def test_control_prints_peak_error_and_payload_makes_it_worse(tmp_path, capsys):
    args = ["control", "2r", "--to", "0.8,-0.4", "--duration", "1", "--hold", "0.2", "--no-animation"]
    assert main(args + ["--out", str(tmp_path / "a")]) == 0
    exact = capsys.readouterr().out
    assert main(args + ["--payload", "m=2,com=1,0,0", "--out", str(tmp_path / "b")]) == 0
    loaded = capsys.readouterr().out
    assert main(args + ["--payload", "m=2,com=1,0,0", "--model-payload", "m=2,com=1,0,0",
                        "--out", str(tmp_path / "c")]) == 0
    known = capsys.readouterr().out

    def peak(text):
        line = next(s for s in text.splitlines() if "peak tracking error" in s)
        return float(line.rsplit("(max ", 1)[1].rstrip(")"))

    assert peak(exact) < 1e-3 and peak(known) < 1e-3
    assert peak(loaded) > 0.05
    header, _ = read_csv(str(tmp_path / "b" / "control.csv"))
    assert "q_ref1" in header
    assert (tmp_path / "b" / "tracking.png").exists()


def test_control_writes_a_gif(tmp_path):
    out = tmp_path / "gif"
    assert main(["control", "2r", "--to", "0.5,0.5", "--duration", "0.3", "--hold", "0", "--out", str(out)]) == 0
    data = (out / "animation.gif").read_bytes()
    assert data[:6] in (b"GIF87a", b"GIF89a")


@pytest.mark.parametrize("argv, message", [
    (["control", "2r", "--to", "1,2,3", "--duration", "1"], "--to: expected 2"),
    (["control", "2r", "--to", "1,x", "--duration", "1"], "--to: expected 2 numbers"),
    (["control", "2r", "--to", "1,2", "--duration", "-1"], "--duration"),
    (["control", "2r", "--to", "1,2", "--duration", "1", "--payload", "com=0,0,0"], "mass m=... is required"),
    (["control", "2r", "--to", "1,2", "--duration", "1", "--payload", "m=1,com=0,0"], "com needs 3"),
    (["control", "2r", "--to", "1,2", "--duration", "1", "--payload", "m=1,frame=nope"], "no body, joint or frame"),
    (["simulate", "2r", "--q0", "0,0", "--duration", "1", "--torque", "missing.csv"], "missing.csv"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, message):
    assert main(argv + ["--out", str(tmp_path / "x"), "--no-animation"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_parse_payload():
    spec = parse_payload("m=5,com=0,0,0.1,inertia=0.1,0.2,0.3,frame=link2")
    assert spec["mass"] == 5.0 and spec["frame"] == "link2"
    np.testing.assert_allclose(spec["com"], [0, 0, 0.1])
    np.testing.assert_allclose(spec["inertia"], np.diag([0.1, 0.2, 0.3]))


@pytest.mark.parametrize("extra, message", [
    (["--duration", "inf"], "--duration: expected a positive, finite number of seconds, got inf"),
    (["--duration", "1e12"], "--duration: 1e+12 s at 0.001 s (the 1 ms output step) is 1e+15 samples, more than"),
    (["--duration", "1", "--dt", "1e-300"], "--dt: 1 s at 1e-300 s is 1e+300 samples"),
    (["--duration", "1", "--dt", "nan"], "--dt: expected a positive, finite number of seconds (the sampling period)"),
])
def test_simulate_floats_are_checked_in_one_line(tmp_path, capsys, extra, message):
    assert main(["simulate", "2r", "--q0", "0.5,0", "--out", str(tmp_path / "x"), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("nedyn: error: " + message)
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("extra, message", [
    (["--hold", "inf"], "--hold: expected a finite, non-negative number of seconds, got inf"),
    (["--kp", "nan"], "--kp: expected a finite, non-negative number, got nan"),
    (["--kd", "-1"], "--kd: expected a finite, non-negative number, got -1"),
])
def test_control_floats_are_checked_in_one_line(tmp_path, capsys, extra, message):
    assert main(["control", "2r", "--to", "1,0", "--duration", "1", "--out", str(tmp_path / "x"), *extra]) == 2
    assert capsys.readouterr().err == f"nedyn: error: {message}\n"
