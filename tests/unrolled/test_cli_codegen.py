"""``nedyn codegen``: the files it writes compile and equal nedyn; bad input exits 2 with one line and writes
nothing; existing files are replaced only with --force."""

import os

import numpy as np
import pytest
from specialised import close, states
from test_c import CC, compiled_files, run_driver

import nedyn
from nedyn.cli import main
from nedyn.model.specs import load_robot


def _error(capsys):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("nedyn: error: "), err
    return err


def test_the_written_files_compile_and_equal_nedyn(tmp_path, capsys):
    out = tmp_path / "gen"
    assert main(["codegen", "2r:m2=1.5", "--lang", "c", "--out", str(out), "--prefix", "arm"]) == 0
    assert sorted(os.listdir(out)) == ["arm.c", "arm.h"]
    assert "arm.h, arm.c" in capsys.readouterr().out
    header = (out / "arm.h").read_text()
    assert "#define arm_DOF 2" in header and "void arm_joint_loads(const double *q, const double *qd, const " \
        "double *qdd, double *tau, double *force, double *moment);" in header
    if CC is None:
        pytest.skip("no C compiler (cc or gcc, or $CC) is installed")
    robot = load_robot("2r:m2=1.5")
    q, qd, qdd = states(robot, 6, (3,))
    got = run_driver(compiled_files(out, "arm"), robot, q, qd, qdd, np.zeros_like(q))
    close(got["tau"], nedyn.inverse_dynamics(robot, q, qd, qdd))
    close(got["M"], nedyn.mass_matrix(robot, q).reshape(3, 4))


def test_some_functions_and_the_default_prefix(tmp_path):
    assert main(["codegen", "2r", "--out", str(tmp_path), "--functions", "mass_matrix,gravity_torques"]) == 0
    prefix = load_robot("2r").name
    header = (tmp_path / f"{prefix}.h").read_text()
    assert f"void {prefix}_mass_matrix(" in header and f"void {prefix}_gravity_torques(" in header
    assert "inverse_dynamics(" not in header


def test_existing_files_are_kept_without_force(tmp_path, capsys):
    (tmp_path / "arm.h").write_text("mine")
    assert main(["codegen", "2r", "--out", str(tmp_path), "--prefix", "arm"]) == 2
    assert "use --force" in _error(capsys)
    assert sorted(os.listdir(tmp_path)) == ["arm.h"] and (tmp_path / "arm.h").read_text() == "mine"
    assert main(["codegen", "2r", "--out", str(tmp_path), "--prefix", "arm", "--force"]) == 0
    assert "arm_DOF" in (tmp_path / "arm.h").read_text()


@pytest.mark.parametrize("args, message", [
    (["--prefix", "1arm"], "--prefix: expected a C identifier"),
    (["--prefix", "double"], "--prefix: expected a C identifier"),
    (["--functions", "mass_matrix,jacobian"], "--functions: unknown 'jacobian'; expected some of inverse_dynamics"),
    (["--snap", "0.5"], "--snap: expected a tolerance below 0.1"),
    (["--snap", "nan"], "--snap: expected a finite, non-negative number"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "gen"
    assert main(["codegen", "2r", "--out", str(out), *args]) == 2
    assert message in _error(capsys)
    assert not out.exists()


def test_the_library_refuses_bad_arguments():
    arm = nedyn.planar_2r()
    with pytest.raises(ValueError, match=r"^language: expected one of c, got 'fortran'"):
        nedyn.codegen(arm, "fortran")
    with pytest.raises(ValueError, match=r"^functions: unknown 'jacobian'"):
        nedyn.codegen(arm, "c", functions=["jacobian"])
    with pytest.raises(ValueError, match=r"^functions: expected at least one of"):
        nedyn.codegen(arm, "c", functions=[])
    with pytest.raises(ValueError, match=r"^prefix: expected a C identifier"):
        nedyn.codegen(arm, "c", prefix="my-arm")
