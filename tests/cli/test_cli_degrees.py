"""One rule for degrees in files (issue 16, item 41): files are SI, a column in degrees says so in its name.

``nedyn trajectory 2r --from -90 0 --to 0 90 --degrees ... --out t.csv && nedyn loads 2r --trajectory t.csv
--degrees`` read the radians as degrees and gave a peak tau1 of 30.7 instead of 24.5 N m.  The oracle here
is the torque column trajectory writes beside the motion (the inverse dynamics of the motion in rad) and
the lecture arm's inverse dynamics of the quintic evaluated in the test.
"""

import numpy as np
import pytest

import nedyn
from nedyn.cli import main
from nedyn.logs.tables import read_csv


def _tau(path):
    header, data = read_csv(str(path))
    return data[:, [header.index("tau1"), header.index("tau2")]]


@pytest.fixture
def trajectory(tmp_path):
    path = tmp_path / "t.csv"
    assert main(["trajectory", "2r", "--from", "-90", "0", "--to", "0", "90", "--degrees", "--duration", "2",
                 "--out", str(path)]) == 0
    return path


def test_a_trajectory_in_degrees_reads_back_the_same_with_any_flags(trajectory, tmp_path, capsys):
    written = _tau(trajectory)
    t = read_csv(str(trajectory))[1][:, 0]
    q, qd, qdd = nedyn.quintic(np.radians([-90, 0]), np.radians([0, 90]), 2.0)(t)
    np.testing.assert_allclose(written, nedyn.inverse_dynamics(nedyn.lecture_arm(), q, qd, qdd), atol=1e-9)
    for flags in ([], ["--degrees"]):
        out = tmp_path / f"loads{len(flags)}.csv"
        assert main(["loads", "2r", "--trajectory", str(trajectory), "--out", str(out), *flags]) == 0
        np.testing.assert_allclose(_tau(out), written, rtol=1e-8, atol=1e-8)       # rad read as degrees: far off
    assert "--degrees does not change how" in capsys.readouterr().err


def test_columns_named_in_degrees_are_read_as_degrees(trajectory, tmp_path):
    header, data = read_csv(str(trajectory))
    rename = {f"{p}{i}": f"{p}{i}{s}" for p, s in (("q", "_deg"), ("qd", "_deg_s"), ("qdd", "_deg_s2")) for i in (1, 2)}
    converted = data.copy()
    for c, name in enumerate(header):
        if name in rename:
            converted[:, c] = np.degrees(data[:, c])
    deg = tmp_path / "deg.csv"
    deg.write_text(",".join(rename.get(h, h) for h in header) + "\n"
                   + "\n".join(",".join(f"{x:.17g}" for x in row) for row in converted) + "\n")
    out = tmp_path / "loads.csv"
    assert main(["loads", "2r", "--trajectory", str(deg), "--out", str(out)]) == 0
    np.testing.assert_allclose(_tau(out), _tau(trajectory), rtol=1e-8, atol=1e-8)
    # and by read_log (calibrate's reader): the same motion in rad
    log = nedyn.read_log(deg, robot=nedyn.lecture_arm())
    np.testing.assert_allclose(log.q, data[:, 1:3], atol=1e-12)
    with pytest.raises(ValueError, match="named in degrees already \\('q1_deg'\\)"):
        nedyn.read_log(deg, robot=nedyn.lecture_arm(), degrees=True)          # converted twice otherwise


@pytest.mark.parametrize("header, message", [
    ("t,q1,q2,qd1_deg,qd2_deg", "column 'qd1_deg': a qd column in degrees is named 'qd1_deg_s' (deg/s)"),
    ("t,q1_deg,q2_deg_s2", "column 'q2_deg_s2': a q column in degrees is named 'q2_deg' (deg)"),
    ("t,q1,q1_deg,q2", "columns 'q1' and 'q1_deg' both give joint 1"),
])
def test_degree_columns_misnamed_are_refused(tmp_path, capsys, header, message):
    path = tmp_path / "bad.csv"
    width = header.count(",") + 1
    path.write_text(header + "\n" + "\n".join(",".join([f"{k * 0.01:g}"] + ["0"] * (width - 1)) for k in range(30)))
    assert main(["loads", "2r", "--trajectory", str(path), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nedyn: error: ") and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "o.csv").exists()


def test_a_prismatic_joint_has_no_column_in_degrees(tmp_path):
    scara = nedyn.from_dh([nedyn.DHLink(a=0.4, mass=1, com=(0.2, 0, 0), inertia=np.diag([0.01, 0.01, 0.01])),
                           nedyn.DHLink(kind="prismatic", mass=1, inertia=np.diag([0.01, 0.01, 0.01]))])
    path = tmp_path / "s.csv"
    path.write_text("t,q1_deg,q2_deg,tau1,tau2\n0,0,0,0,0\n0.1,1,1,0,0\n")
    with pytest.raises(nedyn.DataFileError, match=r"column 'q2_deg': joint 2 .* is prismatic"):
        nedyn.read_log(path, robot=scara)
