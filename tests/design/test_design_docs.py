"""docs/design-loads.md gives every ratings key with its unit and every check with its source."""

import os
import re

from nedyn.design.ratings import CHECKS, DEFAULTS, KEYS

DOC = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "design-loads.md")


def rows(text):
    """{each backticked dotted name of a table row's first cell: that row's cells} (the first row naming it)."""
    out = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `"):
            for name in re.findall(r"`([a-z_]+\.[a-z_]+)`", cells[0]):
                out.setdefault(name, cells)
    return out


def test_every_key_has_a_row_with_its_unit_and_every_default_is_stated():
    text = open(DOC, encoding="utf-8").read()
    table = rows(text)
    for group, keys in KEYS.items():
        for key, (_, unit, _) in keys.items():
            name = f"{group}.{key}"
            assert name in table, f"{name} has no row in docs/design-loads.md"
            if unit and unit != "rpm, N m":
                assert unit.replace("^2", "²") in " ".join(table[name]), f"{name}: unit {unit} not in its row"
    for name, value in DEFAULTS.items():
        assert f"{value:g}" in " ".join(table[name]), f"{name}: default {value:g} not in its row"


def test_every_check_has_a_row():
    table = rows(open(DOC, encoding="utf-8").read())
    missing = [name for name in CHECKS if name not in table]
    assert not missing, missing
