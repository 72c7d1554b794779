"""The layers of docs/architecture.md hold: no import runs from a lower floor to a higher one or
between two packages of one floor, no unit imports one that the forbidden pairs keep it from, and no
modules import each other in a circle.

The table is read from docs/architecture.md (between the ``layers:begin`` and ``layers:end``
markers), the way tests/test_error_catalogue.py reads docs/errors.md; every import is read from
the source, those inside functions included (a function-local import is still a dependency).
"""

from __future__ import annotations

import ast
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "nedyn"
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def layer_table(text):
    """{unit: (floor, [module prefixes])} from the table between the markers."""
    block = text.split("<!-- layers:begin -->", 1)[1].split("<!-- layers:end -->", 1)[0]
    units = {}
    for line in block.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3 or not cells[0].isdigit():
            continue
        units[cells[1]] = (int(cells[0]), re.findall(r"`([\w.]+)`", cells[2]))
    return units


def forbidden_pairs(text):
    """{unit: {units it may not import}} from the table between the ``forbidden`` markers."""
    block = text.split("<!-- forbidden:begin -->", 1)[1].split("<!-- forbidden:end -->", 1)[0]
    pairs = {}
    for line in block.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 2 and re.fullmatch(r"\w+", cells[0]) and "`" in cells[1]:
            pairs[cells[0]] = set(re.findall(r"`(\w+)`", cells[1]))
    return pairs


def module_name(path, package_dir):
    parts = list(path.relative_to(package_dir.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(package_dir):
    """{module: {(imported module, line)}} for every module of the package, function-local imports included."""
    found = {}
    modules = {module_name(p, package_dir): p for p in package_dir.rglob("*.py")}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        is_package = path.name == "__init__.py"
        own = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [(a.name, node.lineno) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = name.split(".") if is_package else name.split(".")[:-1]
                    anchor = anchor[: len(anchor) - node.level + 1]
                    base = ".".join(anchor + ([node.module] if node.module else []))
                # `from pkg import sub` imports the module pkg.sub when it is one
                targets = [(f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base, node.lineno)
                           for a in node.names]
            else:
                continue
            own.update((t, line) for t, line in targets if t.split(".")[0] == package_dir.name and t != name)
        found[name] = own
    return found


def unit_of(module, units):
    """(unit, floor, prefix length) of a module; the package root (``nedyn``) stands for itself only."""
    best = None
    for unit, (floor, prefixes) in units.items():
        for prefix in prefixes:
            if module == prefix or ("." in prefix and module.startswith(prefix + ".")):
                if best is None or len(prefix) > best[2]:
                    best = (unit, floor, len(prefix))
    return best


def violations(package_dir, units, forbidden=None):
    """Lines describing every import that breaks the table or a forbidden pair, every module outside the
    table, and every circle."""
    graph = imports(package_dir)
    out = []
    for module, targets in sorted(graph.items()):
        here = unit_of(module, units)
        if here is None:
            out.append(f"{module}: not in the layer table")
            continue
        for target, line in sorted(targets):
            there = unit_of(target, units)
            if there is None or there[0] == here[0]:
                continue
            if there[0] in (forbidden or {}).get(here[0], ()):
                out.append(f"{module}:{line} imports {target}: forbidden, {here[0]} may not import {there[0]}")
            if there[1] > here[1]:
                out.append(f"{module}:{line} imports {target}: upward, from floor {here[1]} ({here[0]}) "
                           f"to floor {there[1]} ({there[0]})")
            elif there[1] == here[1]:
                out.append(f"{module}:{line} imports {target}: sideways, between {here[0]} and {there[0]} "
                           f"on floor {here[1]}")
    out += [f"circle: {' -> '.join(c)}" for c in circles({m: {t for t, _ in ts} for m, ts in graph.items()})]
    return out


def circles(graph):
    """Each strongly connected group of two or more modules (Tarjan), as a list of names."""
    index, low, stack, on_stack, result = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                result.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return result


def test_the_table_names_every_floor():
    units = layer_table(ARCHITECTURE.read_text(encoding="utf-8"))
    floors = sorted({floor for floor, _ in units.values()})
    assert floors == list(range(1, len(floors) + 1)) and len(units) >= 9
    for unit, (_, prefixes) in units.items():
        for prefix in prefixes:
            path = ROOT / "src" / pathlib.Path(*prefix.split("."))
            assert path.is_dir() or path.with_suffix(".py").exists(), f"{unit}: {prefix} does not exist"


def test_no_import_runs_up_or_sideways_or_to_a_forbidden_unit_and_no_circle():
    text = ARCHITECTURE.read_text(encoding="utf-8")
    units, forbidden = layer_table(text), forbidden_pairs(text)
    assert forbidden["design"] >= {"kernels", "unrolled"}
    for unit, others in forbidden.items():
        assert unit in units and others <= set(units), (unit, others)
    assert violations(PACKAGE, units, forbidden) == []


@pytest.mark.parametrize("planted", [
    "from nedyn.kernels.runner import map_chunks\n",
    "def f():\n    from nedyn.unrolled import generated\n",
])
def test_a_planted_import_of_kernels_from_design_is_found_with_the_real_tables(tmp_path, planted):
    """design sits above kernels and unrolled, so only the forbidden pairs catch it."""
    text = ARCHITECTURE.read_text(encoding="utf-8")
    units, forbidden = layer_table(text), forbidden_pairs(text)
    package = tmp_path / "nedyn"
    for sub in ("kernels", "unrolled", "dynamics", "design"):
        (package / sub).mkdir(parents=True)
        (package / sub / "__init__.py").write_text("")
    (package / "__init__.py").write_text("")
    (package / "kernels" / "runner.py").write_text("")
    (package / "design" / "extra.py").write_text(planted)
    assert not any("design.extra" in line for line in violations(package, units))     # no floor rule breaks
    found = violations(package, units, forbidden)
    assert any(line.startswith("nedyn.design.extra:") and "forbidden, design may not import" in line
               for line in found), found


@pytest.mark.parametrize("planted, expected", [
    ("def f():\n    from nedyn.cli import main\n", "nedyn.model.extra:2 imports nedyn.cli: upward, from floor 2"),
    ("from nedyn.logs import x\n", "nedyn.model.extra:1 imports nedyn.logs: upward"),
    ("from ..dynamics import y\n", "nedyn.model.extra:1 imports nedyn.dynamics: upward"),
])
def test_a_planted_upward_import_is_found(tmp_path, planted, expected):
    package = tmp_path / "nedyn"
    for sub in ("model", "logs", "dynamics", "cli"):
        (package / sub).mkdir(parents=True)
        (package / sub / "__init__.py").write_text("")
    (package / "__init__.py").write_text("")
    (package / "model" / "extra.py").write_text(planted)
    units = {"base": (1, ["nedyn"]), "model": (2, ["nedyn.model"]), "dynamics": (3, ["nedyn.dynamics"]),
             "logs": (4, ["nedyn.logs"]), "cli": (5, ["nedyn.cli"])}
    found = violations(package, units)
    assert any(line.startswith(expected) for line in found), found


def test_a_planted_circle_and_a_sideways_import_are_found(tmp_path):
    package = tmp_path / "nedyn"
    for sub in ("design", "symbolic"):
        (package / sub).mkdir(parents=True)
        (package / sub / "__init__.py").write_text("")
    (package / "__init__.py").write_text("")
    (package / "design" / "a.py").write_text("def f():\n    from nedyn.design import b\n")
    (package / "design" / "b.py").write_text("from nedyn.design.a import f\n")
    (package / "symbolic" / "c.py").write_text("from nedyn.design.a import f\n")
    units = {"base": (1, ["nedyn"]), "design": (2, ["nedyn.design"]), "symbolic": (2, ["nedyn.symbolic"])}
    found = violations(package, units)
    assert "circle: nedyn.design.a -> nedyn.design.b" in found
    assert any("sideways, between symbolic and design" in line for line in found), found


@pytest.mark.parametrize("module, planted", [
    ("kernels", "from nedyn.unrolled.program import Program\n"),     # the generic kernels below code generation
    ("unrolled", "from nedyn.dynamics.batch import Kernel\n"),       # code generation below the dynamics layer
])
def test_the_real_table_puts_code_generation_between_kernels_and_dynamics(tmp_path, module, planted):
    units = layer_table(ARCHITECTURE.read_text(encoding="utf-8"))
    assert units["kernels"][0] < units["unrolled"][0] < units["dynamics"][0] and "export" not in units
    package = tmp_path / "nedyn"
    for sub in ("kernels", "unrolled", "dynamics"):
        (package / sub).mkdir(parents=True)
        (package / sub / "__init__.py").write_text("")
    (package / "__init__.py").write_text("")
    (package / module / "extra.py").write_text(planted)
    found = violations(package, units)
    assert any(line.startswith(f"nedyn.{module}.extra:1 imports nedyn.") and "upward" in line for line in found), found
