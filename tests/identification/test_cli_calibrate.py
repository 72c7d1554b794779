"""``nedyn calibrate``: from logs (with and without an unloaded run), simulated, and bad input in one line."""

import json

import numpy as np
import pytest

import nedyn
from nedyn.cli import main
from nedyn.identification import experiment
from nedyn.io import write_csv

MASS, COM = 0.8, np.array([0.12, -0.04, 0.0])


def _log(path, t, q, tau, qd=None, qdd=None):
    n = q.shape[1]
    cols = [t[:, None], q] + ([qd, qdd] if qd is not None else []) + [tau]
    header = ["t"] + [f"q{i}" for i in range(1, n + 1)]
    if qd is not None:
        header += [f"qd{i}" for i in range(1, n + 1)] + [f"qdd{i}" for i in range(1, n + 1)]
    header += [f"tau{i}" for i in range(1, n + 1)]
    write_csv(str(path), header, np.hstack(cols))


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("logs")
    robot = nedyn.lecture_arm()            # the CLI's 2r
    traj = nedyn.excitation_trajectory(robot, 4.0, seed=0, iterations=5)
    t, q, qd, qdd, tau = experiment.measure(robot.with_payload(MASS, COM), traj, 200)
    _, _, _, _, tau_u = experiment.measure(robot, traj, 200)
    _log(folder / "loaded.csv", t, q, tau, qd, qdd)
    _log(folder / "positions.csv", t, q, tau)
    _log(folder / "unloaded.csv", t, q, tau_u)
    _log(folder / "short.csv", t[:30], q[:30], tau[:30])
    write_csv(str(folder / "no_tau.csv"), ["t", "q1", "q2"], np.column_stack([t, q]))
    return folder


def test_log_with_rates(logs, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["calibrate", "2r", "--log", str(logs / "loaded.csv"), "--out", str(out)]) == 0
    result = json.loads((out / "payload.json").read_text())
    assert result["identifiable"] == ["mass", "com_x", "com_y", "izz"]
    assert result["values"]["mass"] == pytest.approx(MASS, abs=1e-6)
    assert result["values"]["com_z"] is None
    assert (out / "report.md").exists() and (out / "torques.png").stat().st_size > 0
    assert "not identifiable from this motion: com_z" in capsys.readouterr().out
    # nothing is overwritten without --force
    assert main(["calibrate", "2r", "--log", str(logs / "loaded.csv"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error:") and "--force" in err and err.count("\n") == 1
    assert main(["calibrate", "2r", "--log", str(logs / "loaded.csv"), "--out", str(out), "--force"]) == 0


def test_positions_only_with_unloaded_run_and_validation(logs, tmp_path):
    out = tmp_path / "out"
    assert main(["calibrate", "2r", "--log", str(logs / "positions.csv"), "--unloaded", str(logs / "unloaded.csv"),
                 "--validate", str(logs / "loaded.csv"), "--out", str(out)]) == 0
    result = json.loads((out / "payload.json").read_text())
    assert result["values"]["mass"] == pytest.approx(MASS, rel=1e-4)
    assert (out / "validation.png").exists()
    assert "Savitzky-Golay" in (out / "report.md").read_text()


@pytest.mark.parametrize("log, message", [("no_tau.csv", "missing column 'tau1'"), ("short.csv", "too few")])
def test_bad_logs_in_one_line(logs, tmp_path, capsys, log, message):
    assert main(["calibrate", "2r", "--log", str(logs / log), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()


def test_nan_in_log_is_located(logs, tmp_path, capsys):
    text = (logs / "loaded.csv").read_text().splitlines()
    cells = text[5].split(",")
    cells[3] = "nan"
    text[5] = ",".join(cells)
    bad = tmp_path / "nan.csv"
    bad.write_text("\n".join(text) + "\n")
    assert main(["calibrate", "2r", "--log", str(bad), "--out", str(tmp_path / "x")]) == 2
    assert "nan.csv:6:4" in capsys.readouterr().err


def test_simulated_experiment(tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["calibrate", "2r", "--simulate", "m=0.8,com=0.12,-0.04,0,inertia=0.001,0.002,0.003",
                 "--noise", "0.01", "--duration", "4", "--rate", "200", "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    assert "Controller tracking" in report and "after calibration" in report
    assert (out / "tracking.png").exists() and (out / "excitation.csv").exists()
    result = json.loads((out / "payload.json").read_text())
    assert result["values"]["mass"] == pytest.approx(0.8, rel=0.02)
    assert main(["calibrate", "2r", "--simulate", "m=0.8,bogus=1", "--out", str(tmp_path / "y")]) == 2
    assert "bogus" in capsys.readouterr().err


def _uneven(source, target):
    text = source.read_text().splitlines()
    cells = text[40].split(",")
    cells[0] = repr(float(cells[0]) + 0.002)
    target.write_text("\n".join(text[:40] + [",".join(cells)] + text[41:]) + "\n")
    return target


def test_uneven_stamps_and_an_unloaded_run_on_other_stamps(logs, tmp_path, capsys):
    uneven = _uneven(logs / "positions.csv", tmp_path / "uneven.csv")
    assert main(["calibrate", "2r", "--log", str(uneven), "--out", str(tmp_path / "x")]) == 2
    assert "uneven time stamps" in capsys.readouterr().err
    # the unloaded run on other stamps is interpolated onto the loaded run's (aligned): no refusal
    unloaded = _uneven(logs / "unloaded.csv", tmp_path / "uneven_unloaded.csv")
    out = tmp_path / "aligned"
    assert main(["calibrate", "2r", "--log", str(logs / "positions.csv"), "--unloaded", str(unloaded),
                 "--fill", "--vendor", "nedyn", "--out", str(out)]) == 0
    assert json.loads((out / "payload.json").read_text())["values"]["mass"] == pytest.approx(MASS, rel=2e-3)
    assert "runs aligned" in (out / "report.md").read_text()
    assert main(["calibrate", "2r", "--log", str(logs / "loaded.csv"), "--frame", "link9",
                 "--out", str(tmp_path / "x")]) == 2
    assert "link9" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("extra, message", [
    (["--smoothing", "inf"], "--smoothing: expected a positive, finite number of seconds, got inf"),
    (["--smoothing", "-0.1"], "--smoothing: expected a positive, finite number of seconds, got -0.1"),
    (["--simulate", "m=1", "--rate", "inf"], "--rate: expected a positive, finite number of Hz, got inf"),
    (["--simulate", "m=1", "--duration", "nan"], "--duration: expected a positive, finite number of seconds, got nan"),
    (["--simulate", "m=1", "--noise", "inf"], "--noise: expected a finite, non-negative number, got inf"),
    (["--simulate", "m=1", "--position-noise", "-1"],
     "--position-noise: expected a finite, non-negative number of rad"),
    (["--simulate", "m=1", "--rate", "1e9"],
     "--duration, --rate: 10 s at 1e+09 Hz is 1e+10 samples, more than 2,000,000"),
    (["--simulate", "m=1", "--seed", "-3"], "--seed: expected a non-negative integer, got -3"),
])
def test_float_options_are_checked_before_anything_runs(logs, tmp_path, capsys, extra, message):
    source = [] if "--simulate" in extra else ["--log", str(logs / "loaded.csv")]
    assert main(["calibrate", "2r", *source, *extra, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error: " + message) and err.count("\n") == 1
    assert not (tmp_path / "x").exists()


def test_log_in_degrees_and_a_known_payload(logs, tmp_path):
    from nedyn.logs.tables import read_csv

    header, data = read_csv(str(logs / "loaded.csv"))
    angles = [k for k, name in enumerate(header) if name[:1] == "q"]      # q, qd, qdd of revolute joints
    degrees = data.copy()
    degrees[:, angles] = np.degrees(data[:, angles])
    write_csv(str(tmp_path / "deg.csv"), header, degrees)
    out = tmp_path / "deg"
    assert main(["calibrate", "2r", "--log", str(tmp_path / "deg.csv"), "--degrees", "--out", str(out)]) == 0
    assert json.loads((out / "payload.json").read_text())["values"]["mass"] == pytest.approx(MASS, abs=1e-5)
    # a known 0.3 kg of the same load in the model: what is identified is the rest
    out = tmp_path / "known"
    assert main(["calibrate", "2r", "--log", str(logs / "loaded.csv"), "--payload", "m=0.3,com=0.12,-0.04,0",
                 "--out", str(out)]) == 0
    result = json.loads((out / "payload.json").read_text())["values"]
    assert result["mass"] == pytest.approx(MASS - 0.3, abs=1e-5)
    assert result["com_x"] == pytest.approx(COM[0], abs=1e-5)
