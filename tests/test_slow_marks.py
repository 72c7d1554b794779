"""The names of conftest.SLOW (the tests the `slow` marker leaves out of the quick run) name tests that exist.

The marks are keyed on file and function names so that a file can move between folders; a file or
test renamed, merged or removed would silently drop its mark and put a slow test back in the quick
run, so each name is looked up here in the test files' source.
"""

import ast
import pathlib

import conftest

TESTS = pathlib.Path(__file__).resolve().parent


def defined_tests(path):
    """Names of the ``test_*`` functions and methods a test file defines."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {node.name for node in ast.walk(tree)
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.name.startswith("test")}


def unknown_slow_names(slow, root):
    """Lines naming each file of ``slow`` not found under ``root`` (or found twice), and each test not in it."""
    lines = []
    for file_name, names in sorted(slow.items()):
        paths = sorted(root.rglob(file_name))
        if len(paths) != 1:
            lines.append(f"{file_name}: {len(paths)} files of that name under {root}")
            continue
        if names != conftest.EVERY:
            defined = defined_tests(paths[0])
            lines += [f"{file_name}: no test {name}" for name in names if name not in defined]
    return lines


def test_every_slow_name_names_a_test():
    assert not unknown_slow_names(conftest.SLOW, TESTS), "\n".join(unknown_slow_names(conftest.SLOW, TESTS))


def test_a_renamed_file_or_test_is_found(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "test_a.py").write_text("def test_one():\n    pass\n\nclass TestB:\n    def test_two(self):\n"
                                                "        pass\n", encoding="utf-8")
    assert unknown_slow_names({"test_a.py": ("test_one", "test_two")}, tmp_path) == []
    assert unknown_slow_names({"test_a.py": conftest.EVERY}, tmp_path) == []
    assert unknown_slow_names({"test_gone.py": conftest.EVERY, "test_a.py": ("test_three",)}, tmp_path) == [
        "test_a.py: no test test_three", f"test_gone.py: 0 files of that name under {tmp_path}"]
