"""ci/constraints.txt against pyproject.toml: every package nedyn declares (run time, every extra, the
build) is pinned to one exact version, and that version is inside the bounds pyproject.toml declares.

CI installs through the constraints (.ci/run, the README's test command), so the versions the suite
runs with are the pinned ones; a pin outside a declared bound would mean the declared range is not
the tested one.
"""

from __future__ import annotations

import pathlib
import re
import tomllib

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONSTRAINTS = ROOT / "ci" / "constraints.txt"


def _pins(text: str) -> dict[str, Version]:
    pins: dict[str, Version] = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        match = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)==([0-9][0-9A-Za-z.+!-]*)", line)
        assert match, f"ci/constraints.txt:{number}: {line!r} is not an exact pin NAME==VERSION"
        name = canonicalize_name(match.group(1))
        assert name not in pins, f"ci/constraints.txt:{number}: {name} pinned twice"
        pins[name] = Version(match.group(2))
    return pins


def _declared() -> list[tuple[str, Requirement]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    found = [("build-system", Requirement(r)) for r in project["build-system"]["requires"]]
    found += [("dependencies", Requirement(r)) for r in project["project"]["dependencies"]]
    for extra, requirements in project["project"]["optional-dependencies"].items():
        found += [(f"[{extra}]", Requirement(r)) for r in requirements]
    return found


def _outside(pins: dict[str, Version], declared: list[tuple[str, Requirement]]) -> list[str]:
    """Each declared requirement that is not pinned, or pinned outside its bounds (words)."""
    problems = []
    for where, requirement in declared:
        if requirement.marker is not None and not requirement.marker.evaluate():
            continue
        pin = pins.get(canonicalize_name(requirement.name))
        if pin is None:
            problems.append(f"{where} {requirement}: not pinned in ci/constraints.txt")
        elif not requirement.specifier.contains(pin, prereleases=True):
            problems.append(f"{where} {requirement}: pinned at {pin}, outside the declared bounds")
    return problems


def test_every_declared_package_is_pinned_inside_its_bounds() -> None:
    pins = _pins(CONSTRAINTS.read_text(encoding="utf-8"))
    assert _outside(pins, _declared()) == []


def test_every_declared_package_has_a_lower_bound() -> None:
    # an open range would say nothing about what was tested
    unbounded = [f"{where} {r}" for where, r in _declared() if not any(s.operator in (">=", "==", "~=")
                                                                       for s in r.specifier)]
    assert unbounded == []


@pytest.mark.parametrize("pin, expected", [
    ("numpy==2.4.6", None),
    ("numpy==1.0.0", "outside the declared bounds"),
    ("numba==0.58.0", "outside the declared bounds"),
])
def test_a_pin_outside_the_bounds_is_found(pin: str, expected: str | None) -> None:
    # the check above on planted pins: one below numpy's lower bound, one below numba's
    pins = _pins(CONSTRAINTS.read_text(encoding="utf-8"))
    pins.update(_pins(pin))
    declared = [(w, r) for w, r in _declared() if canonicalize_name(r.name) == canonicalize_name(pin.split("==")[0])]
    problems = _outside(pins, declared)
    if expected is None:
        assert problems == []
    else:
        assert problems and all(expected in p for p in problems)


def test_an_unpinned_package_is_found() -> None:
    pins = _pins(CONSTRAINTS.read_text(encoding="utf-8"))
    del pins["scipy"]
    problems = _outside(pins, _declared())
    assert len(problems) == 1
    assert re.fullmatch(r"dependencies scipy>=\S+: not pinned in ci/constraints.txt", problems[0])


def test_ci_and_the_readme_install_through_the_constraints() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    command = "pip install -e '.[test]' -c ci/constraints.txt && pytest"
    assert command in readme
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert command in ci
    assert "'.[lint,docs]' -c ci/constraints.txt" in ci
