"""``src/nedyn/__init__.pyi`` types the lazy public names: it is the rendering of ``__init__.py``'s name table.

``nedyn/__init__.py`` imports each public name from its module on first use (``__getattr__`` over the
table ``_EXPORTS``), which a type checker cannot follow: without the stub, mypy and editors see every
``nedyn.<name>`` as ``Any``.  The stub re-exports each name from the module the table names, so
``nedyn.inverse_dynamics`` has the type of ``nedyn.dynamics.inverse.inverse_dynamics``.  It is
generated, never edited: ``python tests/test_stub.py`` writes it from the table, and a test here fails
when the file and the table differ (a name added to the table without regenerating, for one).
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import tomllib
from fnmatch import fnmatch

import nedyn

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = pathlib.Path(nedyn.__file__).resolve().parent
STUB = PACKAGE / "__init__.pyi"

HEADER = ("# Generated from the name table of __init__.py by tests/test_stub.py: run `python tests/test_stub.py`\n"
          "# after changing the table (tests/test_stub.py fails until then).  Types the lazily loaded names.\n")


def render_stub(exports: dict[str, tuple[str, ...]], subpackages: tuple[str, ...]) -> str:
    """The text of ``__init__.pyi`` for a name table ``{module: names}`` and the subpackages ``__getattr__`` loads."""
    lines = [HEADER]
    # one `from M import X as X` a line: the redundant alias marks a re-export in a stub, and the lines come in
    # the order ruff's isort keeps
    lines += [f"from . import {name} as {name}" for name in sorted(subpackages)]
    lines += [f"from {module} import {name} as {name}" for module, names in sorted(exports.items())
              for name in sorted(names)]
    lines += ["", "__version__: str", "", "__all__ = ["]
    lines += [f"    {name!r}," for name in sorted(n for names in exports.values() for n in names)]
    lines += ["]", "", "def __dir__() -> list[str]: ...", ""]
    return "\n".join(lines)


def current_rendering() -> str:
    return render_stub(nedyn._EXPORTS, nedyn._SUBPACKAGES)


def test_the_stub_is_the_rendering_of_the_name_table():
    assert STUB.read_text(encoding="utf-8") == current_rendering(), (
        f"{STUB} differs from nedyn._EXPORTS: run `python tests/test_stub.py` to write it again")


def test_a_name_added_to_the_table_changes_the_rendering():
    # the other helper's case: a public name (`prepare`) added to the table, the stub not regenerated
    exports = dict(nedyn._EXPORTS)
    exports[".dynamics.prepared"] = ("prepare",)
    planted = render_stub(exports, nedyn._SUBPACKAGES)
    assert planted != STUB.read_text(encoding="utf-8")
    assert "from .dynamics.prepared import prepare as prepare\n" in planted
    assert "    'prepare',\n" in planted


def test_the_stub_names_what_the_package_exports():
    # the runtime view of the same table: every name of __all__ resolves, and the stub lists exactly __all__
    text = STUB.read_text(encoding="utf-8")
    for name in nedyn.__all__:
        assert f" import {name} as {name}\n" in text, name
        assert f"    {name!r},\n" in text, name
    assert text.count(" as ") == len(nedyn.__all__) + len(nedyn._SUBPACKAGES)


def test_the_stub_and_py_typed_are_package_data():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["package-data"]
    for shipped in (STUB, PACKAGE / "py.typed"):
        assert shipped.is_file()
        assert any(fnmatch(shipped.name, pattern) for pattern in data["nedyn"]), shipped.name


USER_CODE = """\
import numpy as np
import nedyn

robot = nedyn.planar_2r()
reveal_type(nedyn.inverse_dynamics)
reveal_type(robot)
nedyn.inverse_dynamics("ur5", np.zeros(2), np.zeros(2), np.zeros(2))
nedyn.inverse_dynamic(robot, np.zeros(2), np.zeros(2), np.zeros(2))
"""


def test_mypy_reads_the_lazy_names_with_their_home_types(tmp_path):
    """A user's file checked by mypy against this checkout's sources: the lazy names carry their home
    modules' types, a wrong argument type and a misspelt name are reported."""
    user = tmp_path / "user.py"
    user.write_text(USER_CODE, encoding="utf-8")
    env = dict(os.environ, MYPYPATH=str(PACKAGE.parent))    # this checkout's nedyn, not an installed one
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-error-summary", "--ignore-missing-imports", "--follow-imports=silent",
         "--cache-dir", str(tmp_path / "cache"), "--python-version", "3.11", str(user)],
        capture_output=True, text=True, env=env, cwd=tmp_path, check=False)
    lines = result.stdout.splitlines()
    revealed = [line for line in lines if "note: Revealed type" in line]
    errors = [line for line in lines if ": error:" in line]
    assert len(revealed) == 2, result.stdout + result.stderr
    assert "robot: nedyn.model.robot.Robot" in revealed[0] and "numpy.ndarray" in revealed[0], revealed[0]
    assert '"nedyn.model.robot.Robot"' in revealed[1], revealed[1]
    assert len(errors) == 2, result.stdout
    assert ('user.py:7: error: Argument 1 to "inverse_dynamics" has incompatible type "str"; expected "Robot"'
            in errors[0]), errors[0]
    assert 'user.py:8: error: Module has no attribute "inverse_dynamic"' in errors[1]


if __name__ == "__main__":
    STUB.write_text(current_rendering(), encoding="utf-8")
    print(f"wrote {STUB}")
