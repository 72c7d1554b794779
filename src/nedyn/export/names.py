"""The names of the generated C (light: the command line's parser reads them without loading the kernels)."""

from __future__ import annotations

import re

LANGUAGES = ("c",)
FUNCTIONS = ("inverse_dynamics", "joint_loads", "mass_matrix", "gravity_torques", "nonlinear_effects",
             "forward_dynamics")

_KEYWORDS = {"auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum",
             "extern", "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return",
             "short", "signed", "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void",
             "volatile", "while", "_Bool", "_Complex", "_Imaginary"}
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def c_identifier(text: str) -> str:
    """``text`` made a C identifier: other characters as ``_``, a leading digit prefixed, keywords suffixed."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", text) or "robot"
    if name[0].isdigit():
        name = "r_" + name
    return name + "_" if name in _KEYWORDS else name


def check_prefix(prefix: str) -> str:
    """``prefix`` when it is a C identifier that is not a keyword; ValueError otherwise."""
    if not isinstance(prefix, str) or not _IDENTIFIER.match(prefix) or prefix in _KEYWORDS:
        raise ValueError(f"prefix: expected a C identifier (letters, digits and _, not starting with a digit, "
                         f"not a C keyword), got {prefix!r}")
    return prefix
