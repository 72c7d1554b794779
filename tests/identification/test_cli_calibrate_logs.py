"""``nedyn calibrate`` from logs as robots write them to load data a controller takes, and its guards:
a log in degrees exits 2, an unexplained fit exits 3 (--friction clears it), --accept-poor-fit."""

import json

import numpy as np
import payload_cases as cases
import pytest
from bags import write_joint_states
from conftest import urdf_path

import nedyn
from nedyn.cli import main
from nedyn.identification import experiment
from nedyn.model.specs import parse_payload


def _csv(path, t, q, tau, names=None):
    n = q.shape[1]
    qn = [f"q_{j}" for j in names] if names else [f"q{i}" for i in range(1, n + 1)]
    tn = [f"tau_{j}" for j in names] if names else [f"tau{i}" for i in range(1, n + 1)]
    rows = np.column_stack([t, q, tau])
    body = "\n".join(",".join(repr(float(v)) for v in r) for r in rows)
    path.write_text(",".join(["t"] + qn + tn) + "\n" + body + "\n")
    return str(path)


@pytest.fixture(scope="module")
def ur5_path():
    return urdf_path("ur5")


@pytest.fixture(scope="module")
def friction_log(tmp_path_factory, ur5_path):
    data = cases.unmodelled_friction(nedyn.from_urdf(ur5_path))
    return _csv(tmp_path_factory.mktemp("f") / "loaded.csv", data["t"], data["q"], data["tau"])


def test_unmodelled_friction_exits_3_and_friction_clears_it(friction_log, ur5_path, tmp_path, capsys):
    out = tmp_path / "a"
    argv = ["calibrate", ur5_path, "--log", friction_log, "--vendor", "kuka", "--frame", "tool0", "--out", str(out)]
    assert main(argv) == 3
    err = capsys.readouterr().err
    assert "poor fit" in err and "--friction" in err and "--unloaded" in err and "--accept-poor-fit" in err
    assert (out / "report.md").exists() and "FAILED" in (out / "report.md").read_text()
    assert json.loads((out / "payload.json").read_text())["fit_ok"] is False
    assert not (out / "load_data_kuka.txt").exists()             # no confident wrong number to paste
    assert main(argv + ["--force", "--accept-poor-fit"]) == 0
    assert (out / "load_data_kuka.txt").exists()
    capsys.readouterr()
    out = tmp_path / "b"
    assert main(["calibrate", ur5_path, "--log", friction_log, "--friction", "--vendor", "kuka", "--frame", "tool0",
                 "--out", str(out)]) == 0
    result = json.loads((out / "payload.json").read_text())
    assert result["fit_ok"] is True and result["frame"] == "tool0"
    assert result["values"]["mass"] == pytest.approx(cases.MASS, rel=5e-3)
    assert (out / "load_data_kuka.txt").read_text().splitlines()[-1].startswith("LOAD_DATA[1]={M 3.0")


def test_a_log_in_degrees_exits_2_naming_the_joint(ur5_path, tmp_path, capsys):
    ur5 = nedyn.from_urdf(ur5_path)
    traj = nedyn.excitation_trajectory(ur5, 3.0, seed=0, iterations=1)
    t, q, _, _, tau = experiment.measure(ur5.with_payload(2.0, [0, 0, 0.05]), traj, 200, 0.01)
    path = _csv(tmp_path / "deg.csv", t, np.degrees(q), tau)
    assert main(["calibrate", ur5_path, "--log", path, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error: q: joint ") and "outside its limits" in err and "--degrees" in err
    assert err.count("\n") == 1 and not (tmp_path / "x").exists()
    assert main(["calibrate", ur5_path, "--log", path, "--degrees", "--out", str(tmp_path / "y")]) == 0
    assert json.loads((tmp_path / "y" / "payload.json").read_text())["values"]["mass"] == pytest.approx(2.0, rel=0.02)


def _rtde(path, t, q, qd, tau):
    header = ["timestamp"] + [f"{v}_{j}" for v in ("actual_q", "actual_qd", "actual_current_as_torque")
                              for j in range(6)]
    rows = np.column_stack([t, q, qd, tau])
    path.write_text(" ".join(header) + "\n" + "\n".join(" ".join(repr(float(v)) for v in r) for r in rows) + "\n")
    return str(path)


def test_rtde_recording_to_ur_load_data_in_tool0(ur5_path, tmp_path, capsys):
    ur5 = nedyn.from_urdf(ur5_path)
    traj = nedyn.excitation_trajectory(ur5, 4.0, seed=3, iterations=2, frame="tool0")
    loaded = ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA, frame="tool0")
    t, q, qd, _, tau = experiment.measure(loaded, traj, 500, 0.005, 1e-5, np.random.default_rng(0))
    path = _rtde(tmp_path / "robot_data.csv", 3000.0 + t, q, qd, tau)      # RTDE stamps count from power-on
    out = tmp_path / "ur"
    assert main(["calibrate", ur5_path, "--log", path, "--frame", "tool0", "--vendor", "ur", "--out", str(out)]) == 0
    text = (out / "load_data_ur.txt").read_text()
    assert "set_target_payload(" in text and "in frame 'tool0'" in text
    ld = nedyn.LoadData("ur", dict(zip(("mass", "cog", "inertia"), json.loads(
        "[" + text.split("set_target_payload(")[1].split(")")[0] + "]"), strict=True)))
    mass, com, inertia = nedyn.load_data_inertia(ld)
    assert mass == pytest.approx(cases.MASS, rel=2e-3)
    np.testing.assert_allclose(com, cases.COM, atol=1e-3)
    np.testing.assert_allclose(inertia, cases.INERTIA, atol=0.1 * cases.PRINCIPAL.max())


def test_ros2_bag_with_jitter_via_resample_and_the_nedyn_spec_back_into_control(tmp_path, capsys):
    arm = nedyn.lecture_arm()                   # the CLI's '2r'
    traj = nedyn.excitation_trajectory(arm, 4.0, seed=0, iterations=5)
    rng = np.random.default_rng(5)
    t = np.arange(801) / 200 + rng.uniform(-1e-3, 1e-3, 801)              # jitter of 20 % of the period
    q, qd, qdd = traj(t)
    tau = nedyn.inverse_dynamics(arm.with_payload(0.8, [0.12, -0.04, 0.0], np.diag([1e-3, 2e-3, 3e-3])), q, qd, qdd)
    names = list(arm.joint_names)
    stamps = (10 ** 9 * (1000 + t)).astype(np.int64)
    bag = write_joint_states(tmp_path / "bag", stamps, [names[::-1]] * t.size, q[:, ::-1], qd[:, ::-1], tau[:, ::-1])
    out = tmp_path / "o"
    assert main(["calibrate", "2r", "--log", str(bag), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "uneven time stamps" in err and "--resample RATE" in err
    argv = ["calibrate", "2r", "--log", str(bag), "--resample", "200", "--vendor", "nedyn", "--out", str(out)]
    assert main(argv) == 2        # a planar motion does not determine com_z and four inertia entries ...
    assert "does not determine com_z, ixx, ixy, iyy, ixz, iyz (in frame 'link2')" in capsys.readouterr().err
    assert not out.exists()
    assert main(argv + ["--fill"]) == 0         # ... which do not act on the planar arm: complete them
    assert "stamps moved by up to" in (out / "report.md").read_text()
    spec = parse_payload("@" + str(out / "load_data_nedyn.txt"))
    assert spec["mass"] == pytest.approx(0.8, rel=1e-3) and spec["frame"] == arm.bodies[-1].name
    np.testing.assert_allclose(spec["com"][:2], [0.12, -0.04], atol=1e-3)
    capsys.readouterr()
    assert main(["control", "2r", "--to", "0.5,0.5", "--duration", "0.2", "--hold", "0", "--no-animation",
                 "--model-payload", "@" + str(out / "load_data_nedyn.txt"), "--out", str(tmp_path / "c")]) == 0


@pytest.mark.parametrize("argv, message", [
    (["--columns", "q=pos"], "the q pattern 'pos' needs one '*'"),
    (["--columns", "speed=v_*"], "expected KEY=PATTERN pairs"),
    (["--load-data-frame", "tool0"], "--load-data-frame: applies to --vendor's load data"),
    (["--fill"], "--fill: applies to --vendor's load data"),
    (["--topic", "/js"], "topic: applies to ROS 2 bags"),
    (["--resample", "1e9"], "resample: 1e+09 Hz over the log's 4 s is 4e+09 samples, more than the 2,000,000"),
])
def test_bad_log_options_in_one_line(tmp_path, capsys, argv, message):
    path = tmp_path / "l.csv"
    path.write_text("t,q1,q2,tau1,tau2\n" + "".join(f"{t},0,0,0,0\n" for t in range(5)))
    assert main(["calibrate", "2r", "--log", str(path), "--out", str(tmp_path / "x")] + argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_exit_status_3_is_documented(capsys):
    with pytest.raises(SystemExit):
        main(["calibrate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "exit status: 0 done; 2 bad input" in text and "3 the fit failed its check" in text
    assert "--accept-poor-fit" in text and "--vendor" in text and "--resample" in text


def test_parse_payload_from_a_file(tmp_path):
    path = tmp_path / "p.txt"
    path.write_text("# calibrated load\nm=2.5,com=0,0,0.1,\ninertia=0.1,0.2,0.3,0.01,0.02,0.03,frame=tool0\n")
    spec = parse_payload("@" + str(path))
    assert spec["mass"] == 2.5 and spec["frame"] == "tool0"
    np.testing.assert_array_equal(spec["inertia"], [[0.1, 0.01, 0.02], [0.01, 0.2, 0.03], [0.02, 0.03, 0.3]])
    with pytest.raises(nedyn.ModelError, match=r"missing\.txt: cannot read"):
        parse_payload("@" + str(tmp_path / "missing.txt"))


def test_a_payload_file_that_is_no_spec_is_refused_in_a_short_line(tmp_path):
    import os

    if os.path.exists("/dev/zero"):      # read with a cap, not until the memory runs out
        with pytest.raises(nedyn.ModelError, match=r"^--payload: /dev/zero: more than 64 KiB; a payload spec file"):
            parse_payload("@/dev/zero")
    passwd = tmp_path / "passwd"            # a text file that is no spec: quoted in part, not whole
    passwd.write_text("root:x:0:0:root:/root:/bin/bash\n" * 1000)
    with pytest.raises(nedyn.ModelError) as info:
        parse_payload("@" + str(passwd))
    assert str(info.value).startswith("--payload: expected key=value pairs such as m=5,com=0,0,0.1, got "
                                      "'root:x:0:0:root:/root:/bin/bash,root:x:0:0:root:/root:/bin/b'... "
                                      "(31,999 characters)"), str(info.value)
    assert len(str(info.value)) < 200
    with pytest.raises(nedyn.ModelError, match=r"^--payload: values must be numbers, got 'm=aaaaaaa.*\.\.\. \(10,002 "):
        parse_payload("m=" + "a" * 10_000)
