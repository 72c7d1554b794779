"""The command line reads any controller's load data: nedyn control --model-payload @FILE (KUKA, ABB, UR, URDF,
nedyn), and the same payload given as a spec controls the same way."""

import numpy as np
import pytest

from nedyn.cli import main
from nedyn.identification.load_data import load_data
from nedyn.logs.tables import read_csv

MASS, COM = 0.8, np.array([0.12, -0.04, 0.0])
INERTIA = np.diag([1e-3, 2e-3, 3e-3])


def _control(tmp_path, name, payload):
    out = tmp_path / name
    assert main(["control", "2r", "--to", "0.5,0.5", "--duration", "0.3", "--hold", "0", "--no-animation",
                 "--model-payload", payload, "--out", str(out)]) == 0
    header, data = read_csv(str(out / "control.csv"))
    return data[:, [header.index(c) for c in ("tau1", "tau2")]]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    spec = f"m={MASS},com={','.join(map(str, COM))},inertia=0.001,0.002,0.003,frame=tool"
    return _control(tmp_path_factory.mktemp("ref"), "ref", spec)


@pytest.mark.parametrize("vendor", ["kuka", "abb", "ur", "urdf", "nedyn"])
def test_model_payload_from_any_vendors_file(vendor, reference, tmp_path, capsys):
    path = tmp_path / f"load_data_{vendor}.txt"
    path.write_text(load_data(vendor, MASS, COM, INERTIA, frame="tool").text())
    tau = _control(tmp_path, vendor, "@" + str(path))       # the frame ('tool', 0.8 m out) in nedyn's comment
    np.testing.assert_allclose(tau, reference, rtol=0, atol=1e-6 * np.abs(reference).max())
    bare = tmp_path / f"bare_{vendor}.txt"                   # a controller's own text names no frame: say it
    bare.write_text("\n".join(line for line in path.read_text().splitlines()
                              if not line.lstrip().startswith(("#", ";", "!", "<!--"))) + "\n")
    tau = _control(tmp_path, vendor + "_bare", f"@{bare},frame=tool")
    np.testing.assert_allclose(tau, reference, rtol=0, atol=1e-6 * np.abs(reference).max())
    if vendor == "kuka":         # without it the load lands on the last body's origin, not the tool: other torques
        assert np.abs(_control(tmp_path, "elsewhere", f"@{bare}") - reference).max() > 0.1


def test_model_payload_text_that_does_not_parse_exits_2(tmp_path, capsys):
    path = tmp_path / "kuka.txt"
    path.write_text("; tool 3\nLOAD_DATA[3]={M 2.5,CM {X 0,Y 0,Z 80,A 0,B 0},J {X 0.01,Y 0.01,Z 0.01}}\n")
    assert main(["control", "2r", "--to", "0.5,0.5", "--duration", "0.3", "--no-animation",
                 "--model-payload", "@" + str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err == (f"nedyn: error: {path}:2: KUKA LOAD_DATA: field CM.C missing (M, CM {{X,Y,Z,A,B,C}} and "
                   "J {X,Y,Z} are needed)\n")
    assert not (tmp_path / "o").exists()
