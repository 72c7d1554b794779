"""One vocabulary: the names of 0.1.0 and nothing else.  An unknown keyword is Python's own TypeError, an
unknown attribute Python's AttributeError, an unknown CLI option argparse's error, and an unknown key of a
file or text spec the reader's "unknown key" error naming the nearest known key (nedyn.checks.did_you_mean)."""

import dataclasses
import os
import re

import numpy as np
import pytest

import nedyn
from nedyn import Frame, ModelError
from nedyn.checks import did_you_mean, nearest
from nedyn.cli import build_parser, main
from nedyn.design.ratings import parse_ratings
from nedyn.identification import PayloadEstimate
from nedyn.model.specs import load_robot, parse_payload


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


KEYWORDS = {       # what is called, a keyword it does not take, the one it takes, a value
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
def test_a_keyword_never_released_is_pythons_own_error_and_the_keyword_works(name, arm, tmp_path):
    call, old, new, value = KEYWORDS[name]
    with pytest.raises(TypeError, match=rf"unexpected keyword argument '{old}'"):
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
    for other in ("link", "link_name"):
        with pytest.raises(AttributeError, match=f"'PayloadEstimate' object has no attribute '{other}'"):
            getattr(est, other)


# --- text specs --------------------------------------------------------------------------------------------------
def test_payload_spec_takes_frame_and_no_other_key(arm, tmp_path):
    assert parse_payload("m=5,com=0,0,0.1,frame=tool")["frame"] == "tool"
    assert parse_payload("m=5,frame=1")["frame"] == 1          # a body index, as --frame takes it
    with pytest.raises(ModelError, match=r"^--payload: unknown key 'link' \(expected m, com, inertia, rpy, frame\)$"):
        parse_payload("m=5,com=0,0,0.1,link=tool")
    with pytest.raises(ModelError, match="expected m, com, inertia, rpy, frame"):
        parse_payload("m=5,lnk=tool")


# --- the command line ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("other", [["--link", "tool"], ["--angles", "deg"], ["--angles=deg"], ["--angles"]])
def test_an_option_never_released_is_argparses_error(other, tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exit_:
        main(["calibrate", "2r", "--simulate", "m=1", *other, "--out", str(out)])
    assert exit_.value.code == 2
    assert f"error: unrecognized arguments: {' '.join(other)}" in capsys.readouterr().err and not out.exists()


def test_an_unknown_payload_key_on_the_command_line_exits_2(tmp_path, capsys):
    assert main(["simulate", "2r", "--q0", "0,0", "--duration", "0.1", "--payload", "m=1,frmae=tool",
                 "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == ("nedyn: error: --payload: unknown key 'frmae' (did you mean frame? "
                                       "expected m, com, inertia, rpy, frame)\n")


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


# --- unknown keys of files and text specs: the reader's error, naming the nearest known key --------------------
def test_the_nearest_key_by_words_in_common_or_by_spelling():
    ratings = ("average_torque_limit", "rated_torque", "ratio")
    assert nearest("limit_for_average_torque", ratings) == "average_torque_limit"     # 2 of 4 words shared
    assert nearest("rated_torq", ratings) == "rated_torque"                          # spelling
    assert nearest("i1", ("m1", "I1")) == "I1"                                       # case aside
    assert nearest("clutch", ratings) is None and nearest("x", ()) is None
    assert did_you_mean("alfa", ("a", "alpha"), prefix="links.") == "did you mean links.alpha? "
    assert did_you_mean("zzz", ("a", "alpha")) == ""


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


DH = {"toml": 'name = "t"\n{top}\n[[links]]\na = 0.5\n{link}\n',
      "yaml": "name: t\n{top}\nlinks:\n  - a: 0.5\n    {link}\n"}


def _dh(tmp, ext, top="", link=""):
    return nedyn.from_dh_file(_write(tmp, f"t.{ext}", DH[ext].format(top=top, link=link)))


def _ratings(source):
    return parse_ratings(nedyn.planar_2r(), source)


READERS = {         # reader: (a call given a key, a misspelt key, what it names, a key near nothing, what it names)
    "ratings": (lambda tmp, key: _ratings({"joint1": {"gear": {key: 5}}}),
                "rated_torq", r"^ratings: joint 'joint1': unknown key gear\.rated_torq \(did you mean "
                r"gear\.rated_torque\? known: ", "zzz", r"^ratings: joint 'joint1': unknown key gear\.zzz \(known: "),
    "ratings file": (lambda tmp, key: _ratings(_write(tmp, "r.toml", f"[joint1.gear]\n{key} = 5\n")),
                     "rated_torq", r"r\.toml: joint 'joint1': unknown key gear\.rated_torq \(did you mean "
                     r"gear\.rated_torque\? ", "zzz", r"r\.toml: joint 'joint1': unknown key gear\.zzz \(known: "),
    "ratings table": (lambda tmp, key: _ratings({"joint1": {key: {"ratio": 100}}}),
                      "gaer", r"^ratings: joint 'joint1': unknown table 'gaer' \(did you mean gear\? expected ",
                      "clutch", r"^ratings: joint 'joint1': unknown table 'clutch' \(expected "),
    "DH TOML link": (lambda tmp, key: _dh(tmp, "toml", link=f"{key} = 1"),
                     "alfa", r"t\.toml: links\[0\]: unknown key 'alfa' \(did you mean alpha\? known: a, alpha, ",
                     "lenght", r"t\.toml: links\[0\]: unknown key 'lenght' \(known: a, alpha, "),
    "DH TOML top": (lambda tmp, key: _dh(tmp, "toml", top=f"{key} = true"),
                    "degree", r"t\.toml: unknown key 'degree' at the top level \(did you mean degrees\? known: ",
                    "angles", r"t\.toml: unknown key 'angles' at the top level \(known: "),
    "DH YAML link": (lambda tmp, key: _dh(tmp, "yaml", link=f"{key}: 1"),
                     "ofset", r"t\.yaml: links\[0\]: unknown key 'ofset' \(did you mean offset\? known: ",
                     "lenght", r"t\.yaml: links\[0\]: unknown key 'lenght' \(known: "),
    "DH YAML top": (lambda tmp, key: _dh(tmp, "yaml", top=f"{key}: true", link="d: 0"),
                    "graviti", r"t\.yaml: unknown key 'graviti' at the top level \(did you mean gravity\? known: ",
                    "xyz", r"t\.yaml: unknown key 'xyz' at the top level \(known: "),
    "payload spec": (lambda tmp, key: parse_payload(f"m=5,{key}=0,0,0"),
                     "ryp", r"^--payload: unknown key 'ryp' \(did you mean rpy\? expected m, com, inertia, rpy, "
                     r"frame\)$", "link", r"^--payload: unknown key 'link' \(expected m, com, inertia, rpy, frame\)$"),
    "payload spec file": (lambda tmp, key: parse_payload("@" + _write(tmp, "load.txt", f"# a load\nm=1,{key}=1,1,1\n"),
                                                         what="--configured"),
                          "intertia", r"^--configured: unknown key 'intertia' \(did you mean inertia\? ",
                          "zzz", r"^--configured: unknown key 'zzz' \(expected "),
    "robot spec": (lambda tmp, key: load_robot(f"2r:{key}=0.1"),
                   "i1", r"^2r:i1=0\.1: unknown parameter 'i1' of the 2r arm \(did you mean I1\? known: m1 m2 ",
                   "zzz", r"^2r:zzz=0\.1: unknown parameter 'zzz' of the 2r arm \(known: m1 m2 "),
}


@pytest.mark.parametrize("reader", READERS)
def test_an_unknown_key_names_the_file_or_spec_and_the_nearest_known_key(reader, tmp_path):
    call, near, named, far, unnamed = READERS[reader]
    with pytest.raises(ModelError, match=named):
        call(tmp_path, near)
    with pytest.raises(ModelError, match=unnamed) as info:
        call(tmp_path, far)
    assert "did you mean" not in str(info.value)


def _still_csv(tmp_path):
    return _write(tmp_path, "still.csv", "t,q1,q2\n" + "".join(f"{k / 100},0,0\n" for k in range(100)))


@pytest.mark.parametrize("key, hint", [("forse", "did you mean force? "), ("zzz", "")])
def test_an_unknown_key_of_the_wrench_spec_names_the_nearest(key, hint, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["size", "2r", "--trajectory", _still_csv(tmp_path), "--wrench", f"{key}=0,0,-40",
                 "--out", str(out)]) == 2
    assert capsys.readouterr().err == (f"nedyn: error: --wrench {key}=0,0,-40: unknown key '{key}' "
                                       f"({hint}expected force, moment, frame, t)\n") and not out.exists()


@pytest.mark.parametrize("key, hint", [("tua", "did you mean tau? "), ("zzz", "")])
def test_an_unknown_key_of_the_columns_map_names_the_nearest(key, hint, tmp_path):
    log = _write(tmp_path, "log.csv", "t,q1,q2,eff1,eff2\n0,0,0,1,1\n0.1,0.1,0.1,1,1\n0.2,0.2,0.2,1,1\n")
    message = f"columns: unknown key '{key}' ({hint}expected t, q, qd, qdd, tau)"
    with pytest.raises(ValueError, match=re.escape(message)):
        nedyn.read_log(log, robot=nedyn.lecture_arm(), columns={key: "eff*"})


@pytest.mark.parametrize("table, message", [
    ({"joint1": 2.0, "jiont2": 2.0},
     "k.toml: no joint 'jiont2' in the log (did you mean joint2? joints: joint1, joint2)"),
    ({"joint1": 2.0, "elbow": 2.0}, "k.toml: no joint 'elbow' in the log (joints: joint1, joint2)"),
    ({"joint1": 2.0, "joint2": {"torque_constant": 0.1, "gear_ration": 50}},
     "k.toml: joint2: did you mean gear_ratio? expected torque_constant = N m/A (and gear_ratio = ...), got "),
    ({"joint1": 2.0, "joint2": {"torque_constant": 0.1, "zzz": 50}},
     "k.toml: joint2: expected torque_constant = N m/A (and gear_ratio = ...), got torque_constant, zzz"),
])
def test_an_unknown_key_of_a_torque_constant_file_names_the_nearest(table, message, tmp_path):
    from nedyn.logs.torques import torque_constants

    lines = [f"{k} = {v}" for k, v in table.items() if not isinstance(v, dict)]
    lines += [f"[{k}]\n" + "".join(f"{a} = {b}\n" for a, b in v.items())
              for k, v in table.items() if isinstance(v, dict)]
    with pytest.raises(nedyn.DataFileError, match=re.escape(message)):
        torque_constants(_write(tmp_path, "k.toml", "\n".join(lines) + "\n"), ["joint1", "joint2"])


# --- CHANGELOG.md's 0.1.0 section: the vocabulary as the code has it --------------------------------------------
def _release_section():
    path = os.path.join(os.path.dirname(__file__), "..", "CHANGELOG.md")
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    section = text[text.index("## [0.1.0]"):]
    return " ".join(section.split())            # wrapped lines joined: a signature may span two


def _parameters(obj):
    """``a, b, *, c`` as the section writes a signature (self and the like left out)."""
    import inspect

    words, starred = [], False
    for p in inspect.signature(obj).parameters.values():
        if p.kind is p.VAR_POSITIONAL:
            words.append(f"*{p.name}")
            starred = True
        elif p.kind is p.VAR_KEYWORD:
            words.append(f"**{p.name}")
        else:
            if p.kind is p.KEYWORD_ONLY and not starred:
                words.append("*")
                starred = True
            words.append(p.name)
    return ", ".join(words)


def test_the_release_section_names_every_public_name_with_its_arguments():
    section = _release_section()
    for name in nedyn.__all__:
        obj = getattr(nedyn, name)
        assert f"`{name}" in section, f"CHANGELOG.md's 0.1.0 section does not name nedyn.{name}"
        if not isinstance(obj, type) or f"`{name}(" in section:     # a record may be named without arguments
            assert f"`{name}({_parameters(obj)})`" in section, f"nedyn.{name}({_parameters(obj)}) differs"
    for method in ("with_payload", "attachment", "frame", "locked", "with_joint_params", "replace"):
        assert f"`{method}({_parameters(getattr(nedyn.Robot, method)).removeprefix('self, ')})`" in section


def test_the_release_section_lists_every_command_with_its_options():
    import argparse

    section = _release_section()
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name, command in sub.choices.items():
        entry = re.search(rf"- `nedyn {name}( [A-Z]+)?`: (.*?)(?= - `nedyn |### )", section)
        assert entry, f"CHANGELOG.md's 0.1.0 section has no entry for nedyn {name}"
        listed = re.findall(r"`(--[a-z0-9-]+)`", entry.group(2))
        options = [a.option_strings[-1] for a in command._actions
                   if a.option_strings and a.help is not argparse.SUPPRESS and a.dest != "help"]
        assert listed == options, f"nedyn {name}"


def test_the_release_section_lists_the_keys_every_reader_takes():
    from nedyn.design.ratings import KEYS
    from nedyn.model.builders import PARAMS_2R
    from nedyn.model.dh_files import _LINK_KEYS, _TOP_KEYS
    from nedyn.model.specs import PAYLOAD_KEYS

    section = _release_section()

    def entry(start):
        return re.search(rf"- {re.escape(start)}(.*?)(?= - |### |$)", section).group(1)

    dh = entry("DH table, top level:")
    top, links = dh.split("each of `links`:")
    assert set(re.findall(r"`(\w+)`", top)) == _TOP_KEYS and set(re.findall(r"`(\w+)`", links)) == _LINK_KEYS
    assert re.findall(r"`(\w+)`", entry("payload spec").split("):")[1]) == list(PAYLOAD_KEYS)
    assert " ".join(PARAMS_2R) in entry("ROBOT:")
    ratings = entry("ratings")
    for group, keys in KEYS.items():
        listed = ratings.split(f"`[JOINT.{group}]`")[1].split("`[JOINT.")[0]
        assert re.findall(r"`(\w+)`", listed) == list(keys), group
