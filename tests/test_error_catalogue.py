"""docs/errors.md, the catalogue of bad inputs, is checked row by row: each row's case below must end in the
error type and message the row documents, and every case here has its row (and the other way round)."""

import os
import re
import sys
import warnings

import numpy as np
import pytest
import sympy
from conftest import urdf_path
from rtde_files import write_rtde

import nedyn
from nedyn import Body, DHLink, ModelError, ModelWarning, Robot
from nedyn.cli import main
from nedyn.expressions import parse_expression
from nedyn.identification import IdentificationWarning, experiment
from nedyn.io import atomic_write
from nedyn.logs.signals import derivatives
from nedyn.logs.tables import read_csv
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
case("dh-tool-not-rigid")(lambda tmp: nedyn.from_dh([DHLink(a=0.5)], tool=np.diag([1.0, 1, -1, 1])))
case("robot-boolean-frame")(lambda tmp: nedyn.planar_2r().with_payload(1.0, (0, 0, 0), frame=True))
case("body-infinite-axis")(lambda tmp: _body(axis=(np.inf, 0, 0)))
case("mimic-leader-unknown")(lambda tmp: Robot((_body(),)).replace(mimic=(nedyn.Mimic("j", "x"),)))
case("mimic-chain")(lambda tmp: Robot((_body(), _body(name="c", joint="k", parent=0),
                                       _body(name="d", joint="l", parent=1)),
                                      mimic=(nedyn.Mimic("k", "j"), nedyn.Mimic("l", "k"))))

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
case("dhfile-misspelt-key")(lambda tmp: _dh(tmp, link="alfa = 0.1"))
case("dhfile-unknown-top-key")(lambda tmp: _dh(tmp, top="degree = true"))
case("dhfile-degrees-not-boolean")(lambda tmp: _dh(tmp, top='degrees = "deg"'))
case("dhfile-infinite-d")(lambda tmp: _dh(tmp, link="d = inf"))
case("dhfile-yaml11-base60")(lambda tmp: from_dh_file(_file(tmp, "t.yaml", "name: t\nlinks:\n  - a: 0.5\n"
                                                                            "    mass: 1.0\n    d: 1:30\n")))
case("dhfile-yaml11-octal")(lambda tmp: from_dh_file(_file(tmp, "t.yaml", "name: t\nlinks:\n  - a: 0.5\n"
                                                                           "    mass: 1.0\n    d: 010\n")))
case("dhfile-yaml-duplicate-key")(lambda tmp: from_dh_file(_file(tmp, "t.yaml", "name: t\nlinks:\n  - a: 0.5\n"
                                                                                 "    mass: 1.0\n    a: 0.7\n")))
case("dhfile-yaml-complex-key")(lambda tmp: from_dh_file(_file(tmp, "t.yaml", "name: t\nlinks:\n  - {a: 0.5}\n"
                                                                               "? [a, b]\n: 1\n")))
case("dhfile-symbolic-infinite")(lambda tmp: from_dh_file(_file(tmp, "t.yaml", "name: t\nlinks:\n  - {a: l1, mass: 1, "
                                                                                "inertia: [1e999, 1, 1, 0, 0, 0]}\n")))
case("dhfile-tool-not-rigid")(lambda tmp: _dh(tmp, top="tool = [[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0.1], "
                                                       "[5, 5, 5, 5]]"))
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
LIMIT = '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
MIMIC = ('<link name="c"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" '
         'izz="0.01"/></inertial></link>\n'
         f'<joint name="k" type="revolute"><parent link="b"/><child link="c"/>{LIMIT}{{mimic}}</joint>\n')
case("urdf-loop-beside-the-tree")(lambda tmp: nedyn.from_urdf(ARM.format(
    extra='<link name="c"/><link name="d"/>\n'
          f'<joint name="k1" type="revolute"><parent link="c"/><child link="d"/>{LIMIT}</joint>\n'
          f'<joint name="k2" type="revolute"><parent link="d"/><child link="c"/>{LIMIT}</joint>\n')))
case("urdf-mimic-default")(lambda tmp: nedyn.from_urdf(ARM.format(
    extra=MIMIC.format(mimic='<mimic joint="j" multiplier="2" offset="0.1"/>'))))
case("urdf-mimic-not-moving")(lambda tmp: nedyn.from_urdf(ARM.format(
    extra=MIMIC.format(mimic='<mimic joint="ghost"/>')), mimic="constrain"))
case("urdf-mimic-without-joint")(lambda tmp: nedyn.from_urdf(ARM.format(
    extra=MIMIC.format(mimic='<mimic multiplier="2"/>'))))
case("urdf-mimic-mode")(lambda tmp: nedyn.from_urdf(ARM.format(extra=""), mimic="yes"))
case("urdf-massless-link-inertia")(lambda tmp: nedyn.from_urdf(ARM.format(extra="").replace(
    '<mass value="1"/>', '<mass value="0"/>', 2)))
case("urdf-merged-link-inertia")(lambda tmp: nedyn.from_urdf(ARM.format(
    extra='<link name="e"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>'
          '</inertial></link>\n<joint name="f" type="fixed"><parent link="b"/><child link="e"/></joint>\n').replace(
    'iyy="0.1" iyz="0" izz="0.1"/></inertial></link>\n<joint name="j"',
    'iyy="0.01" iyz="0" izz="0.05"/></inertial></link>\n<joint name="j"').replace(
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.01"', '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01"')))

# --- expressions (check, to_function) ----------------------------------------------------------------------
case("expression-code")(lambda tmp: parse_expression("__import__('os').system('x')", {}))
case("expression-huge-power")(lambda tmp: parse_expression("9**9**9**9", {}))
case("expression-attribute")(lambda tmp: parse_expression("(1).real", {}))
_LECTURE = {name: sympy.Symbol(name) for name in "m1 m2 l1 l2 lc1 lc2 I1 I2 g theta1 theta2".split()}
case("expression-too-many-terms")(lambda tmp: parse_expression("(m1+m2+l1+l2+lc1+lc2+I1+I2+g)**64", _LECTURE))
case("expression-combined-exponent")(lambda tmp: parse_expression("(((theta2+1)**64)**64)**64", _LECTURE))
case("expression-nested-functions")(lambda tmp: parse_expression("exp(exp(exp(exp(exp(exp(1))))))", {}))
case("expression-huge-number")(lambda tmp: parse_expression("exp(exp(exp(exp(1))))", {}))
case("expression-common-denominator")(lambda tmp: parse_expression("tan(theta1 + theta2 + theta1*theta2)**2", _LECTURE))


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


# --- load data: torque sources, plausibility, two runs, locks, vendor text, F/T (issue 18) -----------------------
def _ur5_rtde(tmp):
    """A 2 s recording of UR's default recipe (target_moment and actual_current, no measured torque)."""
    t = np.arange(101) / 50.0
    q = 0.3 * np.sin(np.outer(t, np.arange(1, 7)))
    tau = nedyn.inverse_dynamics(nedyn.from_urdf(urdf_path("ur5")), q, np.zeros_like(q), np.zeros_like(q))
    return write_rtde(tmp / "default.csv", dict(timestamp=t, actual_q=q, target_moment=tau, actual_current=tau / 10))


def _table(path, t, q, tau):
    n = q.shape[1]
    header = ["t"] + [f"q{j}" for j in range(1, n + 1)] + [f"tau{j}" for j in range(1, n + 1)]
    rows = np.column_stack([t, q, tau])
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(f"{v:.10g}" for v in r) for r in rows) + "\n")
    return str(path)


def _calibrate_n_mm(tmp):
    """A UR5 log whose torques are in N mm (1000 x N m), with an unloaded run."""
    ur5 = nedyn.from_urdf(urdf_path("ur5"))
    t = np.arange(201) / 50.0
    q = 0.4 * np.sin(np.outer(t, np.linspace(0.5, 1.5, 6)))
    qd, qdd = 0.4 * np.linspace(0.5, 1.5, 6) * np.cos(np.outer(t, np.linspace(0.5, 1.5, 6))), np.zeros_like(q)
    tau = 1000.0 * nedyn.inverse_dynamics(ur5.with_payload(2.0, (0, 0, 0.05)), q, qd, qdd)
    tau_u = 1000.0 * nedyn.inverse_dynamics(ur5, q, qd, qdd)
    return main(["calibrate", urdf_path("ur5"), "--log", _table(tmp / "l.csv", t, q, tau), "--unloaded",
                 _table(tmp / "u.csv", t, q, tau_u), "--out", str(tmp / "o")])


def _calibrate_other_motion(tmp):
    """An unloaded run of another motion than the loaded one (the planar arm)."""
    arm, t, q, _, _, tau = _planar_log()
    other = nedyn.excitation_trajectory(arm, 2.0, seed=5, iterations=1)
    _, q_u, _, _, tau_u = experiment.measure(arm, other, 100)
    return main(["calibrate", "2r", "--log", _table(tmp / "l.csv", t, q, tau), "--unloaded",
                 _table(tmp / "u.csv", t[:len(q_u)], q_u, tau_u), "--out", str(tmp / "o")])


case("calibrate-model-torque")(lambda tmp: main(["calibrate", urdf_path("ur5"), "--log", _ur5_rtde(tmp),
                                                 "--out", str(tmp / "o")]))
case("calibrate-current-without-constants")(lambda tmp: main(["calibrate", urdf_path("ur5"), "--log", _ur5_rtde(tmp),
                                                              "--torque-source", "current", "--out", str(tmp / "o")]))
case("calibrate-torques-in-n-mm")(_calibrate_n_mm)
case("calibrate-not-the-same-motion")(_calibrate_other_motion)
case("lock-unknown-joint")(lambda tmp: nedyn.planar_2r().locked({"joint3": 0.0}))
case("calibrate-lock-unknown-joint")(lambda tmp: main(["calibrate", "2r", "--simulate", "m=1", "--lock", "joint3=0",
                                                       "--out", str(tmp / "o")]))
case("load-data-unparsable")(lambda tmp: nedyn.parse_load_data(
    "; tool 1\nLOAD_DATA[1]={M 2.5,CM {X abc,Y 0,Z 0,A 0,B 0,C 0},J {X 0,Y 0,Z 0}}"))
case("ft-without-orientation")(lambda tmp: nedyn.identify_payload_ft(np.arange(10) * 0.01, np.zeros((10, 6))))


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
def _specialize_with_cache(tmp, make):
    """specialize with NEDYN_CACHE_DIR at ``make(tmp, key)``, nothing of the robot's kernels in memory."""
    from nedyn.unrolled import generated

    arm = nedyn.planar_2r(m1=3.5)
    key = generated.content_key(arm.compiled.array, 1e-12)
    generated._LOADED.pop(key, None)
    sys.modules.pop(f"nedyn_generated_{key}", None)
    old = os.environ.get("NEDYN_CACHE_DIR")
    os.environ["NEDYN_CACHE_DIR"] = make(tmp, key)
    try:
        return nedyn.specialize(arm)
    finally:
        if old is None:
            del os.environ["NEDYN_CACHE_DIR"]
        else:
            os.environ["NEDYN_CACHE_DIR"] = old


def _planted(tmp, key):
    (tmp / "cache").mkdir(mode=0o700)
    (tmp / "cache" / f"g_{key}.py").write_text("import os\n")
    return str(tmp / "cache")


def _shared(tmp, key):
    (tmp / "cache").mkdir()
    os.chmod(tmp / "cache", 0o777)
    return str(tmp / "cache")


case("specialize-planted-module")(lambda tmp: _specialize_with_cache(tmp, _planted))
case("specialize-shared-cache-folder")(lambda tmp: _specialize_with_cache(tmp, _shared))
case("specialize-unwritable-cache-folder")(lambda tmp: _specialize_with_cache(tmp, lambda t, key: _file(t, "f", "x")))
case("codegen-unknown-language")(lambda tmp: nedyn.codegen(nedyn.planar_2r(), "fortran"))
case("codegen-unknown-function")(lambda tmp: nedyn.codegen(nedyn.planar_2r(), "c", functions=["jacobian"]))
case("codegen-bad-prefix")(lambda tmp: nedyn.codegen(nedyn.planar_2r(), "c", prefix="my-arm"))

# --- unknown keys of text specs ---------------------------------------------------------------------------
case("payload-unknown-key")(lambda tmp: nedyn.parse_payload("m=5,frmae=tool0"))
case("robot-spec-unknown-parameter")(lambda tmp: nedyn.load_robot("2r:i1=0.1"))
case("dynamics-too-many-dimensions")(lambda tmp: nedyn.inverse_dynamics(nedyn.planar_2r(), np.zeros((1,) * 40 + (2,)),
                                                                        [0, 0], [0, 0]))
case("dynamics-not-a-robot")(lambda tmp: nedyn.inverse_dynamics("2r", [0, 0], [0, 0], [0, 0]))
case("dynamics-symbolic-robot")(lambda tmp: nedyn.inverse_dynamics(nedyn.planar_2r(symbolic=True), [0, 0], [0, 0],
                                                                   [0, 0]))
case("dynamics-mimic-tree-state")(lambda tmp: nedyn.inverse_dynamics(nedyn.from_urdf(ARM.format(
    extra=MIMIC.format(mimic='<mimic joint="j"/>')), mimic="constrain"), np.zeros(2), np.zeros(2), np.zeros(2)))

# --- payload specs, rates from positions, ratings and offsets ------------------------------------------------
case("payload-empty-spec")(lambda tmp: nedyn.parse_payload(""))


def _cycle(tmp, t, name="c.csv"):
    t = np.asarray(t, dtype=float)
    rows = np.column_stack([t, np.sin(np.arange(t.size) / 10), np.cos(np.arange(t.size) / 10)]).tolist()
    return _file(tmp, name, "t,q1,q2\n" + "".join(",".join(repr(v) for v in row) + "\n" for row in rows))


def _loads(tmp, t):
    return main(["loads", "2r", "--trajectory", _cycle(tmp, t), "--out", str(tmp / "o.csv")])


def _size(tmp, *extra):
    return main(["size", "2r", "--trajectory", _cycle(tmp, np.arange(200) * 0.01), "--out", str(tmp / "o"), *extra])


def _duty(**kw):
    return nedyn.duty_cycle(nedyn.lecture_arm(), np.arange(100) * 0.01, np.zeros((100, 2)), **kw)


case("rates-repeated-stamps")(lambda tmp: derivatives(np.zeros(50), np.zeros((50, 2))))
case("rates-decreasing-stamps")(lambda tmp: derivatives(1.0 - 0.01 * np.arange(50), np.zeros((50, 2))))
case("rates-one-sample")(lambda tmp: _loads(tmp, [0.0]))
case("rates-absurd-step")(lambda tmp: _loads(tmp, np.linspace(1e300, 2e300, 50)))
case("ratings-out-of-range")(lambda tmp: _duty().check({"joint1": {"gear": {"ratio": 1e-320, "max_input_speed": 3e3}}}))
case("ratings-integer-beyond-float")(lambda tmp: _size(tmp, "--ratings", _file(
    tmp, "r.toml", "[joint1.bearing]\nallowable_tilting_moment = " + "9" * 400 + "\n")))
case("ratings-huge-pitch-diameter")(lambda tmp: _size(tmp, "--ratings", _file(
    tmp, "r.toml", "[joint1.bearing]\nstatic_rating = 5000\npitch_diameter = 1e308\n")))
case("bearing-offset-too-far")(lambda tmp: _duty(offset=1e300))
case("cli-offset-too-far")(lambda tmp: _size(tmp, "--offset", "1e300"))

case("external-wrench-offset-frame")(lambda tmp: nedyn.external_wrench(nedyn.planar_2r(), (0, -1.0, 0), frame="tool"))

# --- files and services (tables, spec files, outputs, resampling, the Dask scheduler) -----------------------
def _stamps_back(tmp):
    rows = "".join(f"{t},0,0,0,0,0,0\n" for t in (0, 0.1, 0.2, 0.3, 0.4, 0.1, 0.6))
    traj = _file(tmp, "t.csv", "t,q1,q2,qd1,qd2,qdd1,qdd2\n" + rows)
    return main(["loads", "2r", "--trajectory", traj, "--out", str(tmp / "l.csv")])


def _torque_back(tmp):
    torque = _file(tmp, "tau.csv", "t,tau1,tau2\n0,1,0\n0.5,2,0\n0.25,2,0\n")
    return main(["simulate", "2r", "--q0", "0,0", "--torque", torque, "--duration", "0.5", "--out", str(tmp / "o")])


def _fifo(tmp):
    os.mkfifo(tmp / "fifo")
    return str(tmp / "fifo")


def _passwd(tmp):
    return nedyn.parse_payload("@" + _file(tmp, "passwd", "root:x:0:0:root:/root:/bin/bash\n" * 1000))


def _resample(tmp):
    log = _file(tmp, "l.csv", "t,q1,q2,tau1,tau2\n" + "".join(f"{t},0,0,0,0\n" for t in range(5)))
    return main(["calibrate", "2r", "--log", log, "--resample", "1e9", "--out", str(tmp / "o")])


ENVELOPE = ["envelope", "2r", "--qdd-max", "1", "--qd-max", "1", "--samples", "1e3"]


def _at_server(tmp, reply):
    """nedyn envelope --scheduler at a local server that accepts and sends ``reply`` (b"": never a byte)."""
    import socket
    import threading

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    held = []

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)
            if reply:
                conn.sendall(reply)

    threading.Thread(target=serve, daemon=True).start()
    try:
        return main(ENVELOPE + ["--scheduler", f"tcp://127.0.0.1:{server.getsockname()[1]}", "--timeout", "0.5",
                                "--out", str(tmp / "e")])
    finally:
        for sock in [server] + held:
            sock.close()


case("table-line-too-long")(lambda tmp: read_csv("/dev/zero"))
case("table-stamps-go-back")(_stamps_back)
case("torque-file-stamps-go-back")(_torque_back)
case("output-fifo")(lambda tmp: atomic_write(_fifo(tmp), "x", force=True))
case("cli-output-fifo")(lambda tmp: main(["loads", "2r", "--trajectory", _file(tmp, "t.csv", "t,q1,q2,qd1,qd2,qdd1,qdd2"
                                                                                        "\n0,0,0,0,0,0,0\n"),
                                          "--out", _fifo(tmp), "--force"]))
case("payload-file-device")(lambda tmp: nedyn.parse_payload("@/dev/zero"))
case("payload-file-not-a-spec")(_passwd)
case("cli-resample-too-many-samples")(_resample)
case("cli-envelope-absurd-samples")(lambda tmp: main(ENVELOPE[:-2] + ["--samples", "1e15", "--out", str(tmp / "e")]))
case("cli-envelope-too-many-workers")(lambda tmp: main(ENVELOPE + ["--workers", "100000", "--out", str(tmp / "e")]))
case("cli-scheduler-malformed-address")(lambda tmp: main(ENVELOPE + ["--scheduler", "foo://bar:1", "--out",
                                                                     str(tmp / "e")]))
case("cli-scheduler-silent")(lambda tmp: _at_server(tmp, b""))
HTTP_REPLY = b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 4
case("cli-scheduler-not-dask")(lambda tmp: _at_server(tmp, HTTP_REPLY))


# --- command line ------------------------------------------------------------------------------------------
case("cli-calibrate-infinite-smoothing")(lambda tmp: main(["calibrate", "2r", "--simulate", "m=1", "--smoothing",
                                                           "inf", "--out", str(tmp / "o")]))
case("cli-calibrate-infinite-rate")(lambda tmp: main(["calibrate", "2r", "--simulate", "m=1", "--rate", "inf",
                                                      "--out", str(tmp / "o")]))
case("cli-simulate-absurd-duration")(lambda tmp: main(["simulate", "2r", "--q0", "0,0", "--duration", "1e12",
                                                       "--out", str(tmp / "o")]))
case("cli-existing-output")(lambda tmp: (tmp / "o").mkdir() or ((tmp / "o" / "simulation.csv").write_text("x") and
                            main(["simulate", "2r", "--q0", "0,0", "--duration", "0.1", "--out", str(tmp / "o")])))
case("cli-empty-payload")(lambda tmp: main(["loads", "2r", "--trajectory", _cycle(tmp, np.arange(50) * 0.01),
                                            "--payload", "", "--out", str(tmp / "o.csv")]))
case("cli-check-code")(lambda tmp: main(["check", "--term", "M[0,0]", "--expr", "__import__('os').getcwd()"]))
case("cli-check-too-large")(lambda tmp: main(["check", "--term", "H11", "--expr", "(m1+m2+l1+l2+lc1+lc2+I1+I2+g)**64"]))
case("cli-codegen-bad-prefix")(lambda tmp: main(["codegen", "2r", "--out", str(tmp / "o"), "--prefix", "1arm"]))


def _loads_of(tmp, header):
    width = header.count(",") + 1
    (tmp / "t.csv").write_text(header + "\n" + "\n".join(",".join([f"{k * 0.01:g}"] + ["0"] * (width - 1))
                                                        for k in range(30)) + "\n")
    return main(["loads", "2r", "--trajectory", str(tmp / "t.csv"), "--out", str(tmp / "o.csv")])


case("cli-loads-degree-column-misnamed")(lambda tmp: _loads_of(tmp, "t,q1,q2,qd1_deg,qd2_deg"))
case("cli-loads-rad-and-degree-columns")(lambda tmp: _loads_of(tmp, "t,q1,q1_deg,q2"))



# --- design: ratings, nedyn size, nedyn envelope ---------------------------------------------------------------
def _still(tmp):
    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    rows = "\n".join(f"{v:.4f},0.3,-0.2,0,0,0,0" for v in t)
    return _file(tmp, "c.csv", "t,q1,q2,qd1,qd2,qdd1,qdd2\n" + rows + "\n")


def _size_still(tmp, ratings=None, extra=()):
    argv = ["size", "2r", "--trajectory", _still(tmp), "--out", str(tmp / "o")] + list(extra)
    return main(argv + (["--ratings", _file(tmp, "r.toml", ratings)] if ratings else []))


def _duty_still():
    t = np.arange(0.0, 1.0, 0.01)
    q = np.zeros((t.size, 2))
    return nedyn.duty_cycle(nedyn.lecture_arm(), t, q, q, q)


def _envelope_check(tmp):
    env = nedyn.load_envelope(nedyn.lecture_arm(), samples=512, qd_max=0.0, qdd_max=3.0, chunk_size=256)
    return env.check({"joint1": {"gear": {"estop_deceleration": 50, "momentary_peak_torque": 100}}})


case("ratings-unknown-key")(lambda tmp: _duty_still().check({"joint1": {"gear": {"limit_for_average_torque": 49}}}))
case("ratings-both-estops")(lambda tmp: _duty_still().check({"joint1": {"gear": {"estop_torque": 9,
                                                                          "estop_deceleration": 20}}}))
case("envelope-estop-beyond-bound")(_envelope_check)
case("cli-size-unknown-rating-key")(lambda tmp: _size_still(tmp, "[joint1.gear]\nlimit_for_average_torque = 49\n"))
case("cli-size-negative-limit")(lambda tmp: _size_still(tmp, "[joint1.gear]\nrepeated_peak_torque = -5\n"))
case("cli-envelope-estop-without-bound")(lambda tmp: main(
    ["envelope", "2r", "--qdd-max", "3", "--qd-max", "1", "--out", str(tmp / "o"), "--ratings",
     _file(tmp, "r.toml", "[joint1.gear]\nestop_deceleration = 50\nmomentary_peak_torque = 100\n")]))
case("cli-size-payload-rpy")(lambda tmp: _size_still(tmp, extra=["--payload", "m=1,inertia=1,1,1,rpy=0,nan,0"]))
case("cli-size-wrench-window")(lambda tmp: _size_still(tmp, extra=["--wrench", "force=0,0,-40,frame=tool,t=0.9:5"]))

# --- the table in docs/errors.md --------------------------------------------------------------------------
ROW = re.compile(r"^\| `(?P<id>[a-z0-9-]+)` \| (?P<input>.+?) \| (?P<error>.+?) \| `(?P<message>.+)` \|$")
TYPES = {"ModelError": ModelError, "ValueError": ValueError, "DataFileError": nedyn.DataFileError,
         "ExpressionError": ValueError, "CacheWarning": nedyn.CacheWarning,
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
