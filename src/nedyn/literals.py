"""User text in generated source: only ever as a literal of the target language or as an identifier
made from a whitelist.

Names of robots, bodies, joints and frames come from model files.  Every printer of Python or C
(the symbolic equations' code and compiled function, the generated kernels, the exported C) puts
them into its text through the functions here, and nowhere else:

* :func:`python_literal` -- a Python string literal (``repr``: it evaluates to the text, and holds
  no line break, so it is also safe after ``#``);
* :func:`c_literal` -- a C string literal of the text's UTF-8 bytes, every byte outside a small
  printable whitelist written as a three-digit octal escape: it holds no quote, backslash, line
  break, ``*`` or ``/`` (so it cannot close a comment it is quoted in) and no ``?`` (no trigraph);
* :func:`c_identifier` -- a name made a C identifier from a whitelist of characters;
  :func:`is_c_identifier`, :func:`is_python_identifier` -- whether a name may stand as itself;
* :func:`comment_text` -- free text (a note, a frame) for a one-line comment of any of the texts
  nedyn writes (C, Python, URScript, KRL, RAPID, XML): printable, no line break, nothing that
  closes a comment.
"""

from __future__ import annotations

import keyword
import re

# characters written as themselves in a C literal: none of " \ * / ? and no control character
_C_PLAIN = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789 _.,:;()[]+=<>'-#@!%&^~|{}$")
_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
C_KEYWORDS = frozenset({
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum", "extern",
    "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return", "short", "signed",
    "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "_Bool",
    "_Complex", "_Imaginary"})


def python_literal(text: str) -> str:
    """``text`` as a Python string literal that evaluates to exactly ``text`` (one line)."""
    if not isinstance(text, str):
        raise TypeError(f"expected text, got {type(text).__name__}")
    literal = repr(text)
    # repr escapes every character that is not printable, line breaks included; checked, not assumed
    if any(ch in literal for ch in "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"):
        raise AssertionError("repr left a line break in a string literal")
    return literal


def c_literal(text: str) -> str:
    """``text`` as a C99 string literal of its UTF-8 bytes (see the module docstring)."""
    if not isinstance(text, str):
        raise TypeError(f"expected text, got {type(text).__name__}")
    data = text.encode("utf-8", "surrogatepass")
    return '"' + "".join(chr(b) if chr(b) in _C_PLAIN else f"\\{b:03o}" for b in data) + '"'


def c_identifier(text: str, fallback: str = "robot") -> str:
    """``text`` made a C identifier: other characters as ``_``, a leading digit prefixed, keywords suffixed."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", text) or fallback
    if name[0].isdigit():
        name = "r_" + name
    return name + "_" if name in C_KEYWORDS else name


def is_c_identifier(text: object) -> bool:
    """Whether ``text`` is a C identifier that is not a keyword (ASCII letters, digits and ``_``)."""
    return isinstance(text, str) and bool(_C_IDENTIFIER.match(text)) and text not in C_KEYWORDS


def is_python_identifier(text: object) -> bool:
    """Whether ``text`` is an ASCII Python identifier that is not a keyword (also a C identifier's form)."""
    return (isinstance(text, str) and text.isascii() and text.isidentifier() and not keyword.iskeyword(text)
            and not keyword.issoftkeyword(text))


def comment_text(text: str) -> str:
    """``text`` for a one-line comment (see the module docstring): what is not printable as ``?``,
    ``--`` (which ends an XML comment) as ``-~``, ``*/`` (which ends a C comment) as ``*?``."""
    line = "".join(ch if ch.isprintable() else "?" for ch in str(text))
    while "--" in line:
        line = line.replace("--", "-~")
    return line.replace("*/", "*?")
