"""The README's designer workflow: the UR5 cycle and ratings of examples/ through nedyn size."""

import os
import runpy

import numpy as np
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
