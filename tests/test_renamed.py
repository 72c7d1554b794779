"""One vocabulary (issue 15): every old name -- keyword, attribute, CLI option, spec key, DH-file key -- is
refused with a message naming the new one, through nedyn.renamed, and the new name does the old one's work."""

import dataclasses
import os
import re

import numpy as np
import pytest

import nedyn
from nedyn import Frame, ModelError
from nedyn.cli import build_parser, main
from nedyn.identification import PayloadEstimate
from nedyn.model.specs import parse_payload
from nedyn.renamed import message, refuses, refuses_attributes


# --- the mechanism -------------------------------------------------------------------------------------------
def test_one_wording_for_every_refusal():
    @refuses(old="new")
    def f(x, new=None):
        return x, new

    assert f(1, new=2) == (1, 2) and f(1) == (1, None)
    with pytest.raises(TypeError, match=r"^f\(\): old= was renamed new=$"):
        f(1, old=2)
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'nwe'"):
        f(1, nwe=2)         # a misspelling is still Python's own error
    assert message("--link", "--frame", "nedyn calibrate") == (
        "nedyn calibrate: --link was renamed --frame (the body or frame that carries the payload)")


def test_an_old_attribute_names_the_new_one_and_others_stay_attribute_errors():
    @refuses_attributes(old="new")
    @dataclasses.dataclass(frozen=True)
    class Thing:
        new: int

    thing = Thing(3)
    assert thing.new == 3 and not hasattr(thing, "old")
    with pytest.raises(AttributeError, match=r"^Thing: old was renamed new$"):
        _ = thing.old
    with pytest.raises(AttributeError, match="'Thing' object has no attribute 'other'"):
        _ = thing.other


# --- library keywords ------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def arm():
    return nedyn.lecture_arm()


def _dh_file(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text("[[links]]\na = 0.5\nmass = 1.0\n")
    return str(path)


def _log(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("t,q1,q2,tau1,tau2\n0,0,0,1,1\n0.1,0.1,0.1,1,1\n0.2,0.2,0.2,1,1\n")
    return str(path)


KEYWORDS = {       # what is called, old keyword, new keyword
    "Robot.with_payload": (lambda arm, tmp, **kw: arm.with_payload(1.0, (0, 0, 0), **kw), "link", "frame", "tool"),
    "Robot.attachment": (lambda arm, tmp, **kw: arm.attachment(**kw), "link", "frame", "tool"),
    "external_wrench": (lambda arm, tmp, **kw: nedyn.external_wrench(arm, (1.0, 0, 0), **kw), "link", "frame", 0),
    "excitation_trajectory": (lambda arm, tmp, **kw: nedyn.excitation_trajectory(arm, 2.0, iterations=1, **kw),
                              "link", "frame", "tool"),
    "identify_payload": (lambda arm, tmp, **kw: nedyn.identify_payload(arm, np.zeros(3), **kw), "link", "frame",
                         None),
    "read_log": (lambda arm, tmp, **kw: nedyn.read_log(_log(tmp), robot=arm, **kw), "angles", "degrees", True),
    "from_dh_file": (lambda arm, tmp, **kw: nedyn.from_dh_file(_dh_file(tmp), **kw), "angles", "degrees", True),
}


@pytest.mark.parametrize("name", KEYWORDS)
def test_old_keywords_are_refused_naming_the_new_ones(name, arm, tmp_path):
    call, old, new, value = KEYWORDS[name]
    with pytest.raises(TypeError, match=rf"^{re.escape(name)}\(\): {old}= was renamed {new}= \("):
        call(arm, tmp_path, **{old: value})
    if value is not None:           # identify_payload's new keyword works in tests/identification
        call(arm, tmp_path, **{new: value})


def test_payload_frame_carries_the_load_as_the_body_index_and_name_do(arm):
    on_tool = arm.with_payload(2.0, (0.1, 0, 0), frame="tool")
    by_hand = arm.with_payload(2.0, (0.1 + arm.frame("tool").transform[0, 3], 0, 0), frame=1)
    for a, b in zip(on_tool.bodies, by_hand.bodies, strict=True):
        np.testing.assert_allclose([a.mass, *a.com], [b.mass, *b.com], rtol=1e-14)
    assert arm.attachment("link2")[0] == arm.attachment(1)[0] == arm.attachment("joint2")[0] == 1


def test_a_body_is_a_frame_by_name_joint_name_or_index(arm, rng):
    q = rng.uniform(-2, 2, (3, 2))
    for kind in ("link2", "joint2", 1, -1):
        np.testing.assert_array_equal(nedyn.jacobian(arm, q, frame=kind), nedyn.jacobian(arm, q, frame="link2"))
        np.testing.assert_array_equal(nedyn.frame_pose(arm, q, frame=kind), nedyn.body_poses(arm, q)[:, 1])
    with pytest.raises(ModelError, match="no frame named 'link9'"):
        nedyn.jacobian(arm, q, frame="link9")
    with pytest.raises(ModelError, match="body index 2 out of range"):
        nedyn.frame_pose(arm, q, frame=2)


def test_external_wrench_on_a_kept_frame(arm):
    flange = arm.replace(frames=(*arm.frames, Frame("flange", 1, np.eye(4))))
    f = nedyn.external_wrench(flange, (0, -3.0, 0), (0, 0, 1.0), frame="flange")
    assert np.array_equal(f, nedyn.external_wrench(flange, (0, -3.0, 0), (0, 0, 1.0), frame="link2"))
    assert np.array_equal(f[1], [0, -3.0, 0, 0, 0, 1.0]) and not f[0].any()
    # the tip frame sits 0.8 m out: f_ext is about the body origin, so the point must be given
    with pytest.raises(ValueError, match=r"frame: 'tool' is offset or turned from the origin of body 'link2'.*point="):
        nedyn.external_wrench(arm, (0, -3.0, 0), frame="tool")


# --- result attributes -----------------------------------------------------------------------------------------
def test_payload_estimate_names_the_carrying_body_body():
    est = PayloadEstimate(**{f.name: None for f in dataclasses.fields(PayloadEstimate) if f.init} | {"body": 1,
                                                                                                    "body_name": "b"})
    assert (est.body, est.body_name) == (1, "b")
    with pytest.raises(AttributeError, match=r"PayloadEstimate: link was renamed body \(the index of the body"):
        _ = est.link
    with pytest.raises(AttributeError, match="PayloadEstimate: link_name was renamed body_name"):
        _ = est.link_name


# --- text specs --------------------------------------------------------------------------------------------------
def test_payload_spec_takes_frame_and_refuses_link(arm, tmp_path):
    assert parse_payload("m=5,com=0,0,0.1,frame=tool")["frame"] == "tool"
    assert parse_payload("m=5,frame=1")["frame"] == 1          # a body index, as --frame takes it
    with pytest.raises(ModelError, match=r"^--payload: link was renamed frame \(a body or any frame"):
        parse_payload("m=5,com=0,0,0.1,link=tool")
    with pytest.raises(ModelError, match="expected m, com, inertia, rpy, frame"):
        parse_payload("m=5,lnk=tool")
    spec = tmp_path / "load.txt"
    spec.write_text("# an old file\nm=1,com=0,0,0,link=tool\n")
    with pytest.raises(ModelError, match="link was renamed frame"):
        parse_payload(f"@{spec}")


# --- the command line ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("old, new", [(["--link", "tool"], "--frame"), (["--angles", "deg"], "--degrees"),
                                      (["--angles=deg"], "--degrees"), (["--angles"], "--degrees")])
def test_old_calibrate_options_exit_2_naming_the_new_ones(old, new, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["calibrate", "2r", "--simulate", "m=1", *old, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"nedyn: error: nedyn calibrate: {old[0].split('=')[0]} was renamed {new} (")
    assert err.count("\n") == 1 and not out.exists()


def test_old_payload_key_on_the_command_line_exits_2(tmp_path, capsys):
    assert main(["simulate", "2r", "--q0", "0,0", "--duration", "0.1", "--payload", "m=1,link=tool",
                 "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == ("nedyn: error: --payload: link was renamed frame (a body or any frame the "
                                       "model keeps (a URDF link such as tool0), by name or index)\n")


def _help_texts():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    yield "nedyn", parser.format_help()
    for name, command in sub.choices.items():
        yield name, command.format_help()


HELP = list(_help_texts())


@pytest.mark.parametrize("command, text", HELP, ids=[name for name, _ in HELP])
def test_help_speaks_only_the_new_names(command, text):
    for old in ("--link", "--angles", "link=", "angles="):
        assert old not in text, f"{command} --help mentions {old}"
    if command == "calibrate":
        assert "--frame NAME" in text and "--load-data-frame NAME" in text and "--degrees" in text


# --- inertia_check=None everywhere ---------------------------------------------------------------------------
BAD = np.diag([0.1, 0.1, 1.0])          # breaks the triangle inequality


def test_inertia_check_none_is_error_without_a_file_key(tmp_path):
    for make in (lambda **kw: nedyn.Body(name="b", joint="j", parent=-1, mass=1.0, inertia=BAD, **kw),
                 lambda **kw: nedyn.from_dh([nedyn.DHLink(a=0.5, mass=1.0, inertia=BAD)], **kw)):
        with pytest.raises(ModelError, match="triangle inequality"):
            make()  # the default
        with pytest.raises(ModelError, match="triangle inequality"):
            make(inertia_check=None)
        with pytest.warns(nedyn.ModelWarning):
            make(inertia_check="warn")
    assert nedyn.Body(name="b", joint="j", parent=-1, inertia_check=None).inertia_check == "error"


def test_inertia_check_none_is_the_files_own_key(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text('inertia_check = "warn"\n[[links]]\na = 0.5\nmass = 1.0\ninertia = [0.1, 0.1, 1.0, 0, 0, 0]\n')
    for load in (nedyn.from_dh_file, nedyn.load_robot):
        with pytest.warns(nedyn.ModelWarning):
            load(str(path))
        with pytest.warns(nedyn.ModelWarning):
            load(str(path), inertia_check=None)
        with pytest.raises(ModelError, match="triangle inequality"):
            load(str(path), inertia_check="error")
    os.remove(path)


# --- every result a frozen dataclass -------------------------------------------------------------------------
def _result_classes():
    from nedyn.identification.load_data import LoadData
    from nedyn.simulation import LimitEvent
    from nedyn.symbolic import EquationsOfMotion, TermCheck
    from nedyn.symbolic.balances import Elimination, LinkBalance, LinkEquations

    return [nedyn.JointLoads, nedyn.LinkKinematics, nedyn.TorqueTerms, nedyn.BearingLoads, nedyn.DutyCycle,
            nedyn.RatingCheck, nedyn.LoadEnvelope, nedyn.PayloadEstimate, LoadData, nedyn.BaseParameters,
            nedyn.FourierTrajectory, nedyn.SimulationResult, LimitEvent, nedyn.Log, TermCheck, EquationsOfMotion,
            LinkBalance, Elimination, LinkEquations]


@pytest.mark.parametrize("cls", _result_classes(), ids=lambda c: c.__name__)
def test_every_result_is_a_frozen_dataclass(cls):
    assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen


def test_joint_loads_are_a_record_not_a_tuple():
    arm = nedyn.lecture_arm()
    loads = nedyn.joint_loads(arm, [0.1, 0.2], [0, 0], [0, 0])
    with pytest.raises(TypeError):
        _tau, _wrench, _axes, _robot, _q = loads     # tuple unpacking goes with the NamedTuple
    with pytest.raises(dataclasses.FrozenInstanceError):
        loads.tau = None
    same = nedyn.JointLoads(loads.tau, loads.wrench, loads.axes, arm, loads.q)   # the public constructor
    assert [f.name for f in dataclasses.fields(same)] == ["tau", "wrench", "axes", "robot", "q"]
    assert all(getattr(same, f) is getattr(loads, f) for f in ("tau", "wrench", "axes", "robot", "q"))


def test_symbolic_results_cannot_be_changed():
    from nedyn.symbolic import derive

    eom = derive(nedyn.planar_2r(symbolic=True))
    check = eom.check("H22", "I2 + m2*lc2**2")
    assert check.ok and bool(check)
    for obj, name in ((eom, "method"), (eom, "q"), (check, "ok")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, name, None)
    assert eom.link_equations is eom.link_equations         # built once, then kept
