"""No user text becomes code: hostile robot, joint and frame names, through URDF, DH TOML and DH YAML
files, reach every printer nedyn has (the symbolic equations' Python and C and their compiled
function, the generated kernels of ``specialize``, the exported C of ``codegen``, the controllers'
load-data texts) and never run.

Each payload, if pasted into the source as text, would create a marker file (Python) or export a
symbol (C); the tests fail if a marker appears, if a compiled object exports anything but the
generated functions, or if the numbers differ from the generic kernels'.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import nedyn
from nedyn.literals import c_literal, comment_text, python_literal
from nedyn.symbolic import derive

CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
NM = shutil.which("nm")


def python_payloads(marker: str) -> list[str]:
    """Names that close a docstring, a string or a comment and call ``open(marker, "w")``."""
    call = f'open({marker!r}, "w")'
    return [f'x"""\n{call}\ndef _z():\n    """',
            f"x'''\n{call}\ndef _z():\n    '''",
            f"x\n{call}\n#",
            f"x\r{call}\r#",
            f"x\x0c\n{call}\n",
            f'x" + {call} + "',
            f"x' + {call} + '"]


C_PAYLOADS = ["arm */ int injected_global = 42; /* ",
              'arm"; int injected_global = 42; char *s = "',
              "arm\nint injected_global = 42;\n",
              "arm ??/\nint injected_global = 42;",
              "arm \\\nint injected_global = 42;"]


def _urdf(name: str, joint: str) -> str:
    from xml.sax.saxutils import quoteattr

    link = ('<link name="{0}"><inertial><origin xyz="0.1 0 0"/><mass value="{1}"/>'
            '<inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    def attribute(text: str) -> str:   # line breaks as character references, which XML keeps in a value
        return quoteattr(text).replace("\n", "&#10;").replace("\r", "&#13;").replace("\x0c", "")

    attr, jattr = attribute(name), attribute(joint)
    return (f"<robot name={attr}>" + '<link name="base"/>' + link.format("l1", 2.0) + link.format("l2", 1.0)
            + f'<joint name={jattr} type="revolute"><parent link="base"/><child link="l1"/>'
            '<axis xyz="0 0 1"/><limit effort="100" velocity="3" lower="-3" upper="3"/></joint>'
            '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.4 0 0"/>'
            '<axis xyz="0 1 0"/><limit effort="100" velocity="3" lower="-3" upper="3"/></joint></robot>')


def _dh_file(folder, name: str, joint: str, kind: str):
    import json

    # JSON strings are valid TOML basic strings and YAML double-quoted strings (escapes included)
    n, j = json.dumps(name), json.dumps(joint)
    if kind == "toml":
        text = (f"name = {n}\nconvention = \"standard\"\n\n[[links]]\nname = {j}\na = 0.4\nmass = 2.0\n"
                "com = [-0.2, 0, 0]\ninertia = [0.01, 0.02, 0.02, 0, 0, 0]\n\n"
                "[[links]]\na = 0.3\nmass = 1.0\ncom = [-0.15, 0, 0]\ninertia = [0.01, 0.02, 0.02, 0, 0, 0]\n")
    else:
        text = (f"name: {n}\nconvention: standard\nlinks:\n  - name: {j}\n    a: 0.4\n    mass: 2.0\n"
                "    com: [-0.2, 0, 0]\n    inertia: [0.01, 0.02, 0.02, 0, 0, 0]\n"
                "  - a: 0.3\n    mass: 1.0\n    com: [-0.15, 0, 0]\n    inertia: [0.01, 0.02, 0.02, 0, 0, 0]\n")
    path = folder / f"robot.{kind}"
    path.write_text(text, encoding="utf-8")
    return nedyn.from_dh_file(str(path))


@pytest.fixture(params=["urdf", "toml", "yaml"])
def source(request, tmp_path):
    """A function (name, joint name) -> a robot read from a file of that kind."""
    kind = request.param
    if kind == "urdf":
        return lambda name, joint: nedyn.from_urdf(_urdf(name, joint))
    return lambda name, joint: _dh_file(tmp_path, name, joint, kind)


def _states(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(3)
    return rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)


def test_names_from_files_do_not_run_in_generated_python(source, tmp_path, monkeypatch):
    monkeypatch.setenv("NEDYN_CACHE_DIR", str(tmp_path / "cache"))
    marker = str(tmp_path / "MARKER")
    for payload in python_payloads(marker):
        robot = source(payload, payload)
        # kept as it is: data, not refused (XML has no form feed: the URDF's name goes without it)
        assert robot.name in (payload, payload.replace("\x0c", ""))
        eom = derive(robot)
        text = eom.code("python")
        namespace: dict = {}
        exec(compile(text, "<test>", "exec"), namespace)     # the standalone source, run as a user would
        assert list(k for k in namespace if not k.startswith("__")) == ["math", "tau"]
        assert robot.name in namespace["tau"].__doc__
        tau = eom.to_function()
        q, qd, qdd = _states(robot.n)
        expected = nedyn.inverse_dynamics(robot, q, qd, qdd)
        np.testing.assert_allclose(tau(q, qd, qdd), expected, rtol=1e-12, atol=1e-12)
        out = np.empty(robot.n)
        namespace["tau"](q, qd, qdd, out)
        np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12)
        fast = nedyn.specialize(robot)
        np.testing.assert_allclose(nedyn.inverse_dynamics(fast, q, qd, qdd), expected, rtol=1e-12, atol=1e-12)
        assert not os.path.exists(marker), payload


def _exported(obj: str) -> set[str]:
    """The symbols an object file defines (nm: anything but undefined)."""
    lines = subprocess.run([NM, "-g", "--defined-only", obj], capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in lines.splitlines() if line.strip()}


def _compile(folder, files: dict[str, str], main: str) -> str:
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")
    obj = str(folder / "out.o")
    # trigraphs on (-trigraphs): a ??/ in the text would splice a comment's next line into code
    subprocess.run([CC, "-std=c99", "-trigraphs", "-Wall", "-Werror", "-c", str(folder / main), "-o", obj,
                    "-I", str(folder)], check=True, capture_output=True, text=True)
    return obj


@pytest.mark.skipif(CC is None or NM is None, reason="no C compiler or nm installed")
def test_names_from_files_never_become_c(source, tmp_path):
    for k, payload in enumerate(C_PAYLOADS):
        robot = source(payload, payload)
        folder = tmp_path / f"c{k}"
        folder.mkdir()
        eom_obj = _compile(folder, {"tau.c": derive(robot).code("c")}, "tau.c")
        assert _exported(eom_obj) == {"tau"}, payload
        files = nedyn.codegen(robot, "c", prefix="arm")
        obj = _compile(folder, files, "arm.c")
        assert _exported(obj) == {f"arm_{f}" for f in nedyn.unrolled.codegen.FUNCTIONS}, payload
        header = files["arm.h"]
        assert c_literal(payload) in header        # the name is there, quoted


def test_the_literals_read_back_as_the_text():
    texts = ["ur5", 'a"""b', "a'b\"c", "line\nbreak\r\x0b\x0c\x1c\u2028", "*/ /* ??/ \\", "ä€😀", "\x00"]
    for text in texts:
        literal = python_literal(text)
        assert eval(literal) == text          # a literal we made, nothing else
        assert "\n" not in literal and "\r" not in literal
    for text in texts:
        literal = c_literal(text)
        assert not any(bad in literal[1:-1] for bad in ('"', "*/", "/*", "??", "\n", "\r", "//"))


@pytest.mark.skipif(CC is None, reason="no C compiler installed")
def test_the_c_literals_are_the_texts_bytes(tmp_path):
    texts = ["ur5", 'a"b', "*/ ??/ \\ //", "ä€😀", "tab\there\nnewline"]
    body = "\n".join(f"    puts({c_literal(t)});" for t in texts)
    (tmp_path / "p.c").write_text(f"#include <stdio.h>\nint main(void) {{\n{body}\n    return 0;\n}}\n")
    subprocess.run([CC, "-std=c99", "-trigraphs", "-o", str(tmp_path / "p"), str(tmp_path / "p.c")], check=True)
    out = subprocess.run([str(tmp_path / "p")], capture_output=True, check=True).stdout
    assert out == b"".join(t.encode() + b"\n" for t in texts)


@pytest.mark.parametrize("vendor", ["kuka", "abb", "ur", "urdf", "nedyn"])
def test_a_frame_name_stays_inside_the_comment_of_a_controllers_text(vendor):
    from nedyn.identification.load_data import load_data

    hostile = "tool0\nset_digital_out(0, True)\n$OUT[1]=TRUE\n--> <mass value='99'/> <!-- */"
    args = (vendor, 2.5, (0.0, 0.01, 0.08), np.diag([0.01, 0.012, 0.005]))
    plain = load_data(*args, frame="tool0")
    text = nedyn.LoadData(vendor=vendor, fields=plain.fields, frame=hostile, note=hostile).text()
    clean = plain.text()

    def code(t: str) -> list[str]:       # the lines that are not comments
        return [line for line in t.splitlines() if not line.lstrip().startswith(("#", ";", "!", "<!--"))]

    assert code(text) == code(clean) and text.count("\n") == clean.count("\n")
    back = nedyn.parse_load_data(text, vendor)
    assert back.fields == nedyn.parse_load_data(clean, vendor).fields
    assert "\n" not in comment_text(hostile) and "--" not in comment_text(hostile) and "*/" not in comment_text(hostile)


def test_a_hostile_name_in_the_cli_codegen_is_quoted(tmp_path):
    payload = "arm */ int injected_global = 42; /* "
    path = tmp_path / "r.toml"
    path.write_text(f'name = "{payload}"\n[[links]]\na = 0.4\nmass = 2.0\ncom = [-0.2, 0, 0]\n'
                    "inertia = [0.01, 0.02, 0.02, 0, 0, 0]\n", encoding="utf-8")
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "nedyn", "codegen", str(path), "--lang", "c", "--out", str(out)],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env={**os.environ, "NEDYN_CACHE_DIR": str(tmp_path / "cache")})
    assert proc.returncode == 0, proc.stderr
    (source,) = [p for p in out.iterdir() if p.suffix == ".c"]
    assert "int injected_global" not in source.read_text().replace(c_literal(payload), "")
