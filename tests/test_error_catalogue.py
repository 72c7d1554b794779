"""docs/errors.md, the catalogue of bad inputs, is checked row by row: each row's case below must end in the
error type and message the row documents, and every case here has its row (and the other way round)."""

import dataclasses
import os
import re
import warnings

import numpy as np
import pytest

import nedyn
from nedyn import Body, DHLink, ModelError, ModelWarning, Robot
from nedyn.cli import main
from nedyn.expressions import parse_expression
from nedyn.identification import IdentificationWarning, experiment
from nedyn.model.dh_files import from_dh_file

DOC = os.path.join(os.path.dirname(__file__), "..", "docs", "errors.md")
CASES = {}


def case(name):
    def register(fn):
        CASES[name] = fn
        return fn
    return register


def _body(**kw):
    base = dict(name="b", joint="j", parent=-1, mass=1.0, inertia=np.eye(3) * 0.1)
    base.update(kw)
    return Body(**base)


def _file(tmp, name, text):
    path = tmp / name
    path.write_text(text)
    return str(path)


def _dh(tmp, link="", top="", ext="toml"):
    return from_dh_file(_file(tmp, f"t.{ext}", f'name = "t"\n{top}\n[[links]]\na = 0.5\n{link}\n'))


ARM = ('<robot name="r">\n<link name="a"><inertial><mass value="1"/>'
       '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>\n'
       '<link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>'
       '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>\n'
       '<joint name="j" type="continuous"><parent link="a"/><child link="b"/>'
       '<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>\n{extra}</robot>')

# --- models ----------------------------------------------------------------------------------------------
case("body-nan-limit")(lambda tmp: _body(lower=np.nan))
case("body-crossed-limits")(lambda tmp: _body(lower=1.0, upper=-1.0))
case("body-negative-velocity-limit")(lambda tmp: _body(velocity_limit=-2.0))
case("body-nan-effort-limit")(lambda tmp: _body(effort_limit=np.nan))
case("body-string-mass")(lambda tmp: _body(mass="2"))
case("body-boolean-com")(lambda tmp: _body(com=(True, 0, 0)))
case("body-complex-inertia")(lambda tmp: _body(inertia=np.eye(3) * (0.1 + 1j)))
case("body-negative-mass")(lambda tmp: _body(mass=-1.0))
case("body-triangle-inequality")(lambda tmp: _body(inertia=np.diag([0.1, 0.1, 1.0])))
case("body-triangle-inequality-warn")(lambda tmp: _body(inertia=np.diag([0.1, 0.1, 1.0]), inertia_check="warn"))
case("body-zero-axis")(lambda tmp: _body(axis=(0, 0, 0)))
case("robot-nan-gravity")(lambda tmp: Robot((_body(),), gravity=(0, np.nan, -9.81)))
case("robot-duplicate-joint")(lambda tmp: Robot((_body(name="a"), _body(name="c", parent=0))))
case("dh-boolean-length")(lambda tmp: nedyn.from_dh([DHLink(a=True)]))
case("dh-qlim-three-values")(lambda tmp: nedyn.from_dh([DHLink(qlim=(1, 2, 3))]))

# --- DH table files ----------------------------------------------------------------------------------------
case("dhfile-nan-gravity")(lambda tmp: _dh(tmp, top="gravity = [nan, 0, 0]"))
case("dhfile-true-as-length")(lambda tmp: _dh(tmp, link="d = true"))
case("dhfile-string-mass")(lambda tmp: _dh(tmp, link='mass = "2"'))
case("dhfile-scalar-com")(lambda tmp: _dh(tmp, link="com = 0.5"))
case("dhfile-com-of-length-2")(lambda tmp: _dh(tmp, link="com = [0.1, 0.2]"))
case("dhfile-scalar-qlim")(lambda tmp: _dh(tmp, link="qlim = 1.0"))
case("dhfile-qlim-three-values")(lambda tmp: _dh(tmp, link="qlim = [1, 2, 3]"))
case("dhfile-unknown-key")(lambda tmp: _dh(tmp, link="lenght = 0.3"))
case("dhfile-yaml-alias-bomb")(lambda tmp: from_dh_file(_file(tmp, "bomb.yaml", "a: &a [x, x, x, x, x, x, x, x]\n"
                                                            "b: &b [*a, *a, *a, *a, *a, *a, *a, *a]\nlinks: [*b]\n")))
case("dhfile-angles-key")(lambda tmp: _dh(tmp, top='angles = "deg"'))
case("dhfile-degrees-not-boolean")(lambda tmp: _dh(tmp, top='degrees = "deg"'))
case("dhfile-puma560-as-published")(lambda tmp: from_dh_file(os.path.join(os.path.dirname(__file__), "..",
                                                                          "examples", "puma560_published.toml"),
                                                             inertia_check="error"))

# --- URDF --------------------------------------------------------------------------------------------------
case("urdf-entity-bomb")(lambda tmp: nedyn.from_urdf(
    '<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;&a;">]>\n<robot name="&b;"/>'))
case("urdf-external-dtd")(lambda tmp: nedyn.from_urdf(
    '<?xml version="1.0"?>\n<!DOCTYPE robot SYSTEM "http://example.invalid/robot.dtd">\n<robot name="r"/>'))
case("urdf-xinclude")(lambda tmp: nedyn.from_urdf(ARM.format(
    extra='<xi:include xmlns:xi="http://www.w3.org/2001/XInclude" href="/etc/hostname"/>\n')))
case("urdf-deep-nesting")(lambda tmp: nedyn.from_urdf(ARM.format(extra="<x>" * 40 + "</x>" * 40 + "\n")))
case("urdf-very-deep-nesting")(lambda tmp: nedyn.from_urdf(ARM.format(extra="<x>" * 300 + "</x>" * 300 + "\n")))
case("urdf-duplicate-link")(lambda tmp: nedyn.from_urdf(ARM.format(extra='<link name="b"/>\n')))
case("urdf-not-numbers")(lambda tmp: nedyn.from_urdf(ARM.format(extra="").replace('xyz="0 0 0.1"', 'xyz="a b c"')))
case("urdf-nan")(lambda tmp: nedyn.from_urdf(ARM.format(extra="").replace('<mass value="1"/>', '<mass value="nan"/>',
                                                                             1)))
case("urdf-empty-inertia")(lambda tmp: nedyn.from_urdf(ARM.format(extra="").replace(
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>', "<inertia/>", 1)))
case("urdf-not-well-formed")(lambda tmp: nedyn.from_urdf("<robot name='r'><link name='a'></robot>"))
case("urdf-unsupported-joint")(lambda tmp: nedyn.from_urdf(ARM.format(extra="").replace("continuous", "planar")))
case("urdf-two-parents")(lambda tmp: nedyn.from_urdf(ARM.format(
    extra='<joint name="k" type="fixed"><parent link="a"/><child link="b"/></joint>\n')))

# --- expressions (check, to_function) ----------------------------------------------------------------------
case("expression-code")(lambda tmp: parse_expression("__import__('os').system('x')", {}))
case("expression-huge-power")(lambda tmp: parse_expression("9**9**9**9", {}))
case("expression-attribute")(lambda tmp: parse_expression("(1).real", {}))


# --- identification ----------------------------------------------------------------------------------------
def _planar_log():
    arm = nedyn.planar_2r()
    traj = nedyn.excitation_trajectory(arm, 2.0, seed=0, iterations=1)
    t, q, qd, qdd, tau = experiment.measure(arm.with_payload(1.0, (0.1, 0.0, 0.0)), traj, 100)
    return arm, t, q, qd, qdd, tau


def _identify(**change):
    arm, t, q, qd, qdd, tau = _planar_log()
    args = dict(robot=arm, t=t, q=q, tau=tau, qd=qd, qdd=qdd)
    args.update(change)
    return nedyn.identify_payload(**args)


case("identify-zero-torques")(lambda tmp: _identify(tau=np.zeros((201, 2))))
case("identify-no-motion")(lambda tmp: _identify(q=np.full((201, 2), 0.3), qd=np.zeros((201, 2)),
                                                 qdd=np.zeros((201, 2))))
case("identify-negative-smoothing")(lambda tmp: _identify(smoothing=-0.1, qd=None, qdd=None))
case("identify-infinite-smoothing")(lambda tmp: _identify(smoothing=np.inf, qd=None, qdd=None))
case("identify-same-run-twice")(lambda tmp: _identify(tau_unloaded=_planar_log()[5]))
case("identify-body-without-a-view")(lambda tmp: _identify(frame=0))
case("base-parameters-no-samples")(lambda tmp: nedyn.base_parameters(nedyn.planar_2r(), samples=0))
case("excitation-fractional-harmonics")(lambda tmp: nedyn.excitation_trajectory(nedyn.planar_2r(), 4.0, harmonics=2.5))
case("excitation-zero-period")(lambda tmp: nedyn.excitation_trajectory(nedyn.planar_2r(), 4.0, period=0))
case("excitation-nan-acceleration-limit")(lambda tmp: nedyn.excitation_trajectory(
    nedyn.planar_2r(), 4.0, acceleration_limit=np.nan))


# --- simulation --------------------------------------------------------------------------------------------
def _simulate(**kw):
    args = dict(robot=nedyn.planar_2r(), q0=[0.0, 0.0], qd0=None, duration=1.0)
    args.update(kw)
    return nedyn.simulate(**args)


case("simulate-nan-torque-at-start")(lambda tmp: _simulate(torque=lambda t: [np.nan, 0.0]))
case("simulate-controller-nan-at-start")(lambda tmp: _simulate(controller=lambda t, q, qd, r: np.full(2, np.nan)))
case("simulate-controller-nan-later")(lambda tmp: _simulate(
    controller=lambda t, q, qd, r: np.full(2, np.nan if t > 0.5 else 0.0)))
case("simulate-rtol-zero")(lambda tmp: _simulate(rtol=0))
case("simulate-absurd-output-grid")(lambda tmp: _simulate(output_dt=1e-13))
case("simulate-absurd-duration")(lambda tmp: _simulate(duration=1e12))
case("simulate-absurd-step")(lambda tmp: _simulate(dt=1e-300))
case("simulate-nan-max-speed")(lambda tmp: _simulate(max_speed=np.nan))

# --- dynamics arrays (the batch runner's checks) ---------------------------------------------------------
case("dynamics-nan-q")(lambda tmp: nedyn.inverse_dynamics(nedyn.planar_2r(), [np.nan, 0], [0, 0], [0, 0]))
case("dynamics-wrong-shape")(lambda tmp: nedyn.mass_matrix(nedyn.planar_2r(), [0.0, 0.0, 0.0]))
case("forward-singular-mass-matrix")(lambda tmp: nedyn.forward_dynamics(nedyn.planar_2r(m2=0.0, I2=0.0),
                                                                        [0, 0], [0, 0], [0, 0]))
case("forward-nan-q")(lambda tmp: nedyn.forward_dynamics(nedyn.planar_2r(), [np.nan, 0], [0, 0], [0, 0]))
case("dynamics-complex-q")(lambda tmp: nedyn.inverse_dynamics(nedyn.planar_2r(), np.array([1j, 0]), [0, 0], [0, 0]))
case("dynamics-masked-q")(lambda tmp: nedyn.inverse_dynamics(nedyn.planar_2r(), np.ma.masked_array([0.1, 0.2],
                                                                                                 mask=[0, 1]),
                                                             [0, 0], [0, 0]))
case("dynamics-object-q")(lambda tmp: nedyn.mass_matrix(nedyn.planar_2r(), [[0.1, 0.2], [0.3]]))
case("dynamics-huge-broadcast")(lambda tmp: nedyn.inverse_dynamics(nedyn.planar_2r(), np.zeros((100_000, 1, 2)),
                                                                   np.zeros((1, 100_000, 2)), [0, 0]))

# --- generated code (specialize, codegen) ----------------------------------------------------------------
case("specialize-large-snap")(lambda tmp: nedyn.specialize(nedyn.planar_2r(), snap=0.5))
case("codegen-unknown-language")(lambda tmp: nedyn.codegen(nedyn.planar_2r(), "fortran"))
case("codegen-unknown-function")(lambda tmp: nedyn.codegen(nedyn.planar_2r(), "c", functions=["jacobian"]))
case("codegen-bad-prefix")(lambda tmp: nedyn.codegen(nedyn.planar_2r(), "c", prefix="my-arm"))

# --- renamed keywords, attributes and keys (nedyn.renamed) --------------------------------------------------
case("renamed-keyword")(lambda tmp: nedyn.planar_2r().with_payload(1.0, (0, 0, 0), link="tool"))
case("renamed-attribute")(lambda tmp: nedyn.PayloadEstimate(
    **{f.name: None for f in dataclasses.fields(nedyn.PayloadEstimate) if f.init}).link)
case("renamed-payload-key")(lambda tmp: nedyn.parse_payload("m=5,link=tool0"))
case("external-wrench-offset-frame")(lambda tmp: nedyn.external_wrench(nedyn.planar_2r(), (0, -1.0, 0), frame="tool"))

# --- command line ------------------------------------------------------------------------------------------
case("cli-calibrate-infinite-smoothing")(lambda tmp: main(["calibrate", "2r", "--simulate", "m=1", "--smoothing",
                                                           "inf", "--out", str(tmp / "o")]))
case("cli-calibrate-infinite-rate")(lambda tmp: main(["calibrate", "2r", "--simulate", "m=1", "--rate", "inf",
                                                      "--out", str(tmp / "o")]))
case("cli-simulate-absurd-duration")(lambda tmp: main(["simulate", "2r", "--q0", "0,0", "--duration", "1e12",
                                                       "--out", str(tmp / "o")]))
case("cli-existing-output")(lambda tmp: (tmp / "o").mkdir() or ((tmp / "o" / "simulation.csv").write_text("x") and
                            main(["simulate", "2r", "--q0", "0,0", "--duration", "0.1", "--out", str(tmp / "o")])))
case("cli-calibrate-link-option")(lambda tmp: main(["calibrate", "2r", "--simulate", "m=1", "--link", "tool",
                                                    "--out", str(tmp / "o")]))
case("cli-calibrate-angles-option")(lambda tmp: main(["calibrate", "2r", "--simulate", "m=1", "--angles", "deg",
                                                      "--out", str(tmp / "o")]))
case("cli-check-code")(lambda tmp: main(["check", "--term", "M[0,0]", "--expr", "__import__('os').getcwd()"]))
case("cli-codegen-bad-prefix")(lambda tmp: main(["codegen", "2r", "--out", str(tmp / "o"), "--prefix", "1arm"]))


# --- the table in docs/errors.md --------------------------------------------------------------------------
ROW = re.compile(r"^\| `(?P<id>[a-z0-9-]+)` \| (?P<input>.+?) \| (?P<error>.+?) \| `(?P<message>.+)` \|$")
TYPES = {"ModelError": ModelError, "ValueError": ValueError, "ExpressionError": ValueError, "TypeError": TypeError,
         "AttributeError": AttributeError,
         "ModelWarning": ModelWarning, "IdentificationWarning": IdentificationWarning}


def _rows():
    with open(DOC, encoding="utf-8") as fh:
        return [m.groupdict() for m in map(ROW.match, fh.read().splitlines()) if m]


ROWS = _rows()


def test_the_catalogue_has_a_row_for_every_case_and_a_case_for_every_row():
    ids = [r["id"] for r in ROWS]
    assert len(ids) == len(set(ids)) >= 40
    assert set(ids) == set(CASES)


@pytest.mark.parametrize("row", ROWS, ids=[r["id"] for r in ROWS])
def test_each_bad_input_ends_as_documented(row, tmp_path, capsys):
    run, error, message = CASES[row["id"]], row["error"].strip("`"), row["message"]
    if error.startswith("exit 2"):
        assert run(tmp_path) == 2
        err = capsys.readouterr().err
        assert err.startswith("nedyn: error: ") and err.count("\n") == 1 and message in err, err
    elif error == "flagged result":
        result = run(tmp_path)
        assert isinstance(result, nedyn.SimulationResult) and not result.success and message in result.message
    elif error.endswith("Warning"):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            run(tmp_path)
        texts = [str(w.message) for w in caught if issubclass(w.category, TYPES[error])]
        assert any(message in t for t in texts), texts
    else:
        with pytest.raises(TYPES[error]) as info:
            run(tmp_path)
        assert message in str(info.value)
        if error == "ExpressionError":
            assert type(info.value).__name__ == "ExpressionError"
