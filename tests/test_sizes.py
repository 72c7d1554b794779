"""The package stays readable: no source file over 800 lines, no function over 80 lines of code
(its docstring, blank lines and comment lines not counted).  The caps are a backstop, not a design
rule: a module holds one idea whole, and a module or function that outgrows them is split where
its ideas or steps part (see docs/architecture.md)."""

import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "src" / "nedyn"
MAX_FILE, MAX_FUNCTION = 800, 80


def code_lines(source_lines, node):
    """Lines of ``node``'s body that are code: its docstring, blank and comment-only lines left out."""
    body = node.body
    first = body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        if len(body) == 1:
            return 0
        first = body[1]
    span = source_lines[first.lineno - 1: node.end_lineno]
    return sum(1 for line in span if line.strip() and not line.strip().startswith("#"))


def too_long(package):
    found = []
    for path in sorted(package.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines()
        if len(lines) > MAX_FILE:
            found.append(f"{path.relative_to(package.parent)}: {len(lines)} lines (at most {MAX_FILE})")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                count = code_lines(lines, node)
                if count > MAX_FUNCTION:
                    found.append(f"{path.relative_to(package.parent)}:{node.lineno}: {node.name} has {count} lines "
                                 f"of code (at most {MAX_FUNCTION})")
    return found


def test_no_file_or_function_is_too_long():
    assert too_long(PACKAGE) == []


@pytest.mark.parametrize("body, expected", [(MAX_FUNCTION + 1, 1), (MAX_FUNCTION, 0)])
def test_a_long_function_is_found(tmp_path, body, expected):
    package = tmp_path / "nedyn"
    package.mkdir()
    code = "\n".join(f"    x{i} = {i}  # a line" for i in range(body))
    (package / "m.py").write_text(f'def f():\n    """Doc.\n\n    More doc.\n    """\n    # a comment\n\n{code}\n')
    assert len(too_long(package)) == expected


@pytest.mark.parametrize("length, expected", [(MAX_FILE + 1, 1), (MAX_FILE, 0)])
def test_a_long_file_is_found(tmp_path, length, expected):
    package = tmp_path / "nedyn"
    package.mkdir()
    (package / "m.py").write_text("\n".join(f"x{i} = {i}" for i in range(length)) + "\n")
    assert len(too_long(package)) == expected
