"""The torque a log really holds: UR's default RTDE recording (its real header) has only the controller's model
torque and is refused; with actual_current_as_torque it gives the payload; motor currents with torque constants;
a log in N mm is refused naming the unit."""

import json
import re

import numpy as np
import payload_cases as cases
import pytest
from conftest import urdf_path
from rtde_files import write_rtde

import nedyn
from nedyn.cli import main

RATE = 125.0                                   # record.py's default frequency
K = np.array([10.2, 10.2, 9.8, 7.9, 7.9, 8.1])  # N m per A at the joint (torque constant x gear ratio)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A loaded and an unloaded run of the UR5 as the default recipe records them: target_moment is the controller's
    model torque (no payload configured), actual_current the motor currents of the real torque (friction in it)."""
    folder = tmp_path_factory.mktemp("rtde")
    ur5 = nedyn.from_urdf(urdf_path("ur5"))
    plant = ur5.with_joint_params(viscous=cases.VISCOUS, coulomb=cases.COULOMB)
    traj = cases.excitation(ur5, 0)
    t = np.arange(round(cases.DURATION * RATE) + 1) / RATE
    q, qd, qdd = traj(t)
    rng = np.random.default_rng(8)
    files = {}
    for name, arm in (("loaded", plant.with_payload(cases.MASS, cases.COM, cases.INERTIA)), ("unloaded", plant)):
        tau = nedyn.inverse_dynamics(arm, q, qd, qdd)
        tau = tau + 0.01 * np.sqrt(np.mean(tau ** 2, axis=0)) * rng.normal(size=tau.shape)
        q_meas = q + 1e-5 * rng.normal(size=q.shape)
        model = nedyn.inverse_dynamics(ur5, q, qd, qdd)           # the controller's model, configured with nothing
        fields = dict(timestamp=4711.2 + t, target_q=q, target_qd=qd, target_qdd=qdd, target_moment=model,
                      target_current=model / K, actual_q=q_meas, actual_qd=qd, actual_current=tau / K)
        files[name] = write_rtde(folder / f"{name}_default.csv", fields)
        files[name + "_torque"] = write_rtde(folder / f"{name}_torque.csv", {**fields,
                                             "actual_current_as_torque": tau}, extra=("actual_current_as_torque",))
    (folder / "k.toml").write_text("".join(f"[{j}]\ntorque_constant = {k / 101:.10g}\ngear_ratio = 101\n"
                                           for j, k in zip(ur5.joint_names, K, strict=True)))
    files["constants"] = str(folder / "k.toml")
    return urdf_path("ur5"), files


def test_the_default_recording_is_refused_for_its_model_torque(runs, tmp_path, capsys):
    path, files = runs
    with open(files["loaded"], newline="") as fh:
        head = fh.readline()
    assert head.endswith("\r\n") and len(head.split()) == 118         # the recorder's own header
    with pytest.raises(nedyn.DataFileError) as info:
        nedyn.read_log(files["loaded"], robot=nedyn.from_urdf(path))
    message = str(info.value)
    assert "target_moment_* is the controller's model torque, computed with the payload configured on the " \
           "controller: a fit to it echoes that configured payload" in message
    assert "actual_current_* are motor currents in A: give each joint's torque constant" in message
    out = tmp_path / "x"
    assert main(["calibrate", path, "--log", files["loaded"], "--unloaded", files["unloaded"], "--vendor", "ur",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error: ") and err.count("\n") == 1 and "--torque-source model" in err
    assert not out.exists()


def test_the_model_torque_knowingly_is_flagged(runs, tmp_path, capsys):
    path, files = runs
    out = tmp_path / "model"
    # the two runs' model torques are the same (computed from the same targets, the same configuration): refused
    assert main(["calibrate", path, "--log", files["loaded"], "--unloaded", files["unloaded"], "--torque-source",
                 "model", "--out", str(out)]) == 2
    assert "tau_unloaded: equals tau on every joint carrying the load" in capsys.readouterr().err
    # alone it says the payload is what the controller was configured with (nothing): flagged in the report
    status = main(["calibrate", path, "--log", files["loaded"], "--torque-source", "model", "--accept-poor-fit",
                   "--out", str(out)])
    assert status == 0
    report = (out / "report.md").read_text()
    assert "**MODEL torque**" in report and "configured on the controller" in report
    assert abs(json.loads((out / "payload.json").read_text())["values"]["mass"]) < 0.05       # no load: the echo


def test_actual_current_as_torque_gives_the_payload(runs, tmp_path, capsys):
    path, files = runs
    out = tmp_path / "ok"
    assert main(["calibrate", path, "--log", files["loaded_torque"], "--unloaded", files["unloaded_torque"],
                 "--vendor", "ur", "--out", str(out)]) == 0, capsys.readouterr().err
    result = json.loads((out / "payload.json").read_text())
    assert result["fit_ok"] and abs(result["values"]["mass"] - cases.MASS) / cases.MASS < 5e-3
    com = np.array([result["values"][k] for k in ("com_x", "com_y", "com_z")])
    assert np.abs(com - cases.COM).max() < 1e-3
    assert "actual_current_as_torque_*" in (out / "report.md").read_text()


def test_motor_currents_with_torque_constants(runs, tmp_path, capsys):
    path, files = runs
    ur5 = nedyn.from_urdf(path)
    log = nedyn.read_log(files["loaded"], robot=ur5, torque_constant=files["constants"])
    assert log.torque_source == "current" and "motor currents, A" in log.notes[-1]
    out = tmp_path / "cur"
    assert main(["calibrate", path, "--log", files["loaded"], "--unloaded", files["unloaded"], "--torque-constant",
                 files["constants"], "--out", str(out)]) == 0, capsys.readouterr().err
    result = json.loads((out / "payload.json").read_text())
    assert result["fit_ok"] and abs(result["values"]["mass"] - cases.MASS) / cases.MASS < 5e-3
    # one constant per joint on the command line, the same
    out = tmp_path / "cur2"
    assert main(["calibrate", path, "--log", files["loaded"], "--unloaded", files["unloaded"], "--torque-constant",
                 ",".join(map(str, K)), "--out", str(out)]) == 0
    assert json.loads((out / "payload.json").read_text())["values"]["mass"] == pytest.approx(result["values"]["mass"],
                                                                                           rel=1e-6)


@pytest.mark.parametrize("spec, message", [
    ({"shoulder_pan_joint": 10.0}, "no torque constant for joint 'shoulder_lift_joint'"),
    ([10.0, 10.0], "expected one value or one per joint (6), got 2"),
    ({**{j: 10.0 for j in ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                           "wrist_2_joint")}, "wrist_3_joint": {"gear": 101}}, "expected torque_constant = N m/A"),
    (-3.0, "expected a positive number, got -3.0"),
])
def test_bad_torque_constants_name_the_joint(runs, spec, message):
    path, files = runs
    with pytest.raises(ValueError) as info:
        nedyn.read_log(files["loaded"], robot=nedyn.from_urdf(path), torque_constant=spec)
    assert message in str(info.value)


def test_torques_in_n_mm_are_refused_naming_the_unit(runs, tmp_path, capsys):
    path, files = runs
    ur5 = nedyn.from_urdf(path)
    paths = []
    for name in ("loaded_torque", "unloaded_torque"):
        log = nedyn.read_log(files[name], robot=ur5)
        target = tmp_path / f"{name}_nmm.csv"
        header = ["t"] + [f"q{j}" for j in range(1, 7)] + [f"tau{j}" for j in range(1, 7)]
        np.savetxt(target, np.column_stack([log.t, log.q, 1000.0 * log.tau]), delimiter=",", header=",".join(header),
                   comments="")
        paths.append(str(target))
    assert main(["calibrate", path, "--log", paths[0], "--unloaded", paths[1], "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error: tau: joint ") and "x its effort limit of" in err
    assert "likely in N mm (1000 x N m), not N m" in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()


def test_the_sign_off_report(runs, tmp_path, capsys):
    """report.md beside the configured load data and the rated payload, validation on a second run, files hashed."""
    import hashlib

    path, files = runs
    configured = tmp_path / "controller.txt"            # what the controller holds now: 2.5 kg, no inertia
    configured.write_text("set_target_payload(2.5, [0.0, 0.0, 0.05], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])\n")
    out = tmp_path / "signoff"
    assert main(["calibrate", path, "--log", files["loaded_torque"], "--unloaded", files["unloaded_torque"],
                 "--configured", f"@{configured}", "--validate", files["loaded_torque"], "--validate-unloaded",
                 files["unloaded_torque"], "--rated-payload", "5", "--vendor", "ur", "--out", str(out)]) == 0, \
        capsys.readouterr().err
    report = (out / "report.md").read_text()
    assert "| configured |" in report and re.search(r"\| mass \| [\d.]+ \| [\d.e-]+ \| 2\.5 \|", report)
    assert "- rated payload 5 kg (given); estimated mass" in report
    assert "## Validation on a second run" in report and "with the configured load data" in report
    assert "## Alignment of the loaded and unloaded runs" in report and "measured" in report
    for name in ("loaded_torque", "unloaded_torque"):
        digest = hashlib.sha256(open(files[name], "rb").read()).hexdigest()
        assert f"| {files[name]} | {digest} |" in report
    assert f"| {configured} | {hashlib.sha256(configured.read_bytes()).hexdigest()} |" in report
    assert f"nedyn {nedyn.__version__}." in report


def test_configured_load_data_in_another_frame_are_compared_in_the_estimates(runs, tmp_path, capsys):
    """The true payload configured in wrist_3_link's frame, the estimate in tool0's: compared after the change of
    frame, every difference within a few standard deviations (tool0 is 82 mm and a quarter turn away)."""
    path, files = runs
    configured = tmp_path / "true.txt"
    i = cases.INERTIA
    configured.write_text(f"m={cases.MASS},com={','.join(map(str, cases.COM))},inertia={i[0, 0]},{i[1, 1]},{i[2, 2]},"
                          f"{i[0, 1]},{i[0, 2]},{i[1, 2]},frame=wrist_3_link\n")
    out = tmp_path / "frames"
    assert main(["calibrate", path, "--log", files["loaded_torque"], "--unloaded", files["unloaded_torque"],
                 "--frame", "tool0", "--configured", f"@{configured}", "--out", str(out)]) == 0, \
        capsys.readouterr().err
    report = (out / "report.md").read_text()
    assert "configured load data written in frame 'wrist_3_link', compared here in frame 'tool0'" in report
    rows = re.findall(r"^\| (mass|com_[xyz]) \| \S+ \| \S+ \| \S+ \| (\S+) \|", report, re.M)
    assert len(rows) == 4 and all(abs(float(z)) < 5 for _, z in rows), rows
