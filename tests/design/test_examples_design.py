"""The README's designer workflow: the UR5 cycle and ratings of examples/ through nedyn size."""

import csv
import hashlib
import os
import runpy

import numpy as np
import pytest
from conftest import urdf_path

from nedyn.cli import main
from nedyn.io import write_csv

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
PAYLOAD = "m=5,com=0,0,0.05,frame=tool0"


def test_the_readme_workflow(tmp_path, capsys):
    cycle = str(tmp_path / "ur5_cycle.csv")
    script = runpy.run_path(os.path.join(EXAMPLES, "ur5_cycle.py"))
    t, (q, qd, qdd) = script["cycle"]()
    header = ["t"] + [f"{p}{i}" for p in ("q", "qd", "qdd") for i in range(1, 7)]
    write_csv(cycle, header, np.column_stack([t, q, qd, qdd]))
    ratings = os.path.join(EXAMPLES, "ur5_ratings.toml")
    out = tmp_path / "sizing"
    argv = ["size", urdf_path("ur5"), "--trajectory", cycle, "--payload", PAYLOAD, "--ratings", ratings,
            "--out", str(out)]
    assert main(argv) == 1
    printed = capsys.readouterr().out
    # the 5 kg payload held out stays below the shoulder-lift gear's limit for average torque, but its life falls
    # short of the 20,000 h asked for: the one failing check
    assert "FAILED: shoulder_lift_joint gear.required_life_h at 1.14x" in printed and printed.count(" at ") == 1
    report = (out / "report.md").read_text()
    assert "FAILED" in report and "## wrist_3_joint" in report
    assert "| `gear.average_torque_limit` | average output torque T_av (cubic mean) against T_A | 85.4" in report
    bigger = tmp_path / "bigger.toml"
    text = open(ratings).read()
    head, _, rest = text.partition("[shoulder_lift_joint.gear]")
    rest = rest.replace("rated_torque = 67", "rated_torque = 137", 1).replace(            # a CSF-32 class gear
        "average_torque_limit = 108", "average_torque_limit = 216", 1).replace(
        "repeated_peak_torque = 157", "repeated_peak_torque = 333", 1).replace(
        "momentary_peak_torque = 284", "momentary_peak_torque = 647", 1)
    bigger.write_text(head + "[shoulder_lift_joint.gear]" + rest)
    assert main(argv[:-4] + ["--ratings", str(bigger), "--out", str(out), "--force"]) == 0
    assert "PASSED" in (out / "report.md").read_text()


HOME, PLACE = "0,-1.2,1.4,-1.77,-1.57,0", "1.6,-0.6,0.9,-1.87,-1.2,0.8"
# the README's designer workflow, word for word: a cycle with dwells, two payloads and a process wrench
README_TRAJECTORY = ["--from", HOME, "--via", PLACE + "@1.2", "--to", HOME + "@+1.2", "--dwell", "0.3", "--rate", "250"]
README_SIZE = ["--payload", PAYLOAD, "--payload", "m=0.3,com=0,0.04,0.02,frame=wrist_3_link",
               "--wrench", "force=0,0,-40,frame=tool0,t=1.2:1.5"]


def test_the_readme_cycle_with_dwells_two_payloads_and_a_wrench(tmp_path, capsys):
    """The README's verdict: the shoulder-lift gear's T_av above T_N = 67 N m but below T_A = 108 N m passes;
    its life L = L_n (n_N / n_in,av) (T_N / T_av)^3 falls short of 20,000 h; the next size passes."""
    cycle, out = str(tmp_path / "ur5_cycle.csv"), tmp_path / "sizing"
    assert main(["trajectory", urdf_path("ur5")] + README_TRAJECTORY + ["--out", cycle]) == 0
    ratings = os.path.join(EXAMPLES, "ur5_ratings.toml")
    argv = ["size", urdf_path("ur5"), "--trajectory", cycle] + README_SIZE + ["--ratings", ratings]
    assert main(argv + ["--out", str(out)]) == 1
    printed = capsys.readouterr().out
    assert "FAILED: shoulder_lift_joint gear.required_life_h at 1.24x" in printed and printed.count(" at ") == 1
    with open(out / "duty.csv") as fh:
        row = next(r for r in csv.DictReader(fh) if r["joint"] == "shoulder_lift_joint")
    t_av, speed = float(row["average_torque"]), float(row["average_speed"])
    assert speed == pytest.approx(2 * 0.6 / 3.0, rel=1e-6)        # 0.6 rad out and back in a 3 s cycle
    assert 67 < t_av < 108 and round(t_av, 1) == 87.8
    life = 7000 * (2000 / (101 * speed * 60 / (2 * np.pi))) * (67 / t_av) ** 3
    assert round(20000 / life, 2) == 1.24 and round(life, -1) == 16110
    report = (out / "report.md").read_text()
    assert f"gear life {life:.4g} h" in report
    model = hashlib.sha256(open(urdf_path("ur5"), "rb").read()).hexdigest()
    assert f"| model | ur5_robot.urdf (sha256 {model}) |" in report
    assert report.count("| payload | ") == 2 and "| process wrench | force=0,0,-40,frame=tool0,t=1.2:1.5 |" in report
    text = open(ratings).read()
    head, _, rest = text.partition("[shoulder_lift_joint.gear]")
    rest = rest.replace("rated_torque = 67", "rated_torque = 137", 1).replace(
        "average_torque_limit = 108", "average_torque_limit = 216", 1).replace(
        "repeated_peak_torque = 157", "repeated_peak_torque = 333", 1).replace(
        "momentary_peak_torque = 284", "momentary_peak_torque = 647", 1)
    bigger = tmp_path / "bigger.toml"
    bigger.write_text(head + "[shoulder_lift_joint.gear]" + rest)
    assert main(argv[:-2] + ["--ratings", str(bigger), "--out", str(tmp_path / "next")]) == 0
