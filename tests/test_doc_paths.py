"""Every repository path README.md and docs/*.md name exists in the tree as it is.

A path is a word of a backticked text (a name, or a command's argument) or a link's target.  It is
named from the repository's root when it starts with one of the root's folders or files
(``tests/...``, ``src/nedyn/...``, ``pyproject.toml``); from ``src/nedyn`` when it starts with the
package's own name or one of its subpackages (``nedyn/io.py``, ``kernels/rne.py``); a bare module
name (``spatial.py``) exists somewhere in the repository's folders; a link's target is relative to
the document.  Placeholders (``g_<key>.py``, ``NAME.c``) and what a command writes
(``sizing/duty.csv``, ``docs/_build/...``) are not paths of the tree.
"""

import glob
import os
import re

import pytest

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
PACKAGE = os.path.join(ROOT, "src", "nedyn")
DOCUMENTS = [os.path.join(ROOT, "README.md"), *sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))]
# folders a build or a command writes, never committed
WRITTEN = ("docs/_build",)
TOKEN = re.compile(r"`([^`]+)`|\]\(([^)\s]+)\)")
MODULE = re.compile(r"^[a-z_][a-z0-9_]*\.py$")
# another project's files that a document cites (UR's RTDE client, in docs/load-data.md)
ELSEWHERE = {"record.py", "csv_writer.py"}


def _candidates(token, document):
    """The places ``token`` names (any of them may exist), or None when it names no path of the tree."""
    token = token.split("::")[0].split("#")[0].rstrip("/")
    if not token or re.search(r"[<>$~*(){}]|://", token) or token.startswith(("/", "./", *WRITTEN)):
        return None
    first = token.split("/")[0]
    if first in {"src", "tests", "benchmarks", "docs", "examples", "ci", ".ci", "pyproject.toml",
                 "CHANGELOG.md", "README.md"}:
        return [os.path.join(ROOT, token)]
    if first == "nedyn" and "/" in token:
        return [os.path.join(ROOT, "src", token)]
    if "/" in token and os.path.isdir(os.path.join(PACKAGE, first)):
        return [os.path.join(PACKAGE, token)]
    if MODULE.match(token) and token not in ELSEWHERE:
        return glob.glob(os.path.join(ROOT, "*", "**", token), recursive=True) or [os.path.join(ROOT, token)]
    return None


def named_paths(text, document):
    """(line, token, candidates) of every repository path named in ``text``."""
    found = []
    for match in TOKEN.finditer(text):
        code, link = match.groups()
        line = text.count("\n", 0, match.start()) + 1
        if link is not None:
            if re.match(r"[a-z]+:|#", link):
                continue
            target = os.path.normpath(os.path.join(os.path.dirname(document), link.split("#")[0]))
            found.append((line, link, [target]))
            continue
        for word in code.split():
            places = _candidates(word, document)
            if places is not None:
                found.append((line, word, places))
    return found


def missing(document):
    with open(document, encoding="utf-8") as fh:
        text = fh.read()
    return [f"{os.path.relpath(document, ROOT)}:{line}: {token}" for line, token, places in named_paths(text, document)
            if not any(os.path.exists(place) for place in places)]


@pytest.mark.parametrize("document", DOCUMENTS, ids=[os.path.relpath(d, ROOT) for d in DOCUMENTS])
def test_every_named_path_exists(document):
    assert missing(document) == []


def test_the_paths_are_found_and_a_wrong_one_is_reported(tmp_path):
    document = tmp_path / "docs" / "note.md"
    document.parent.mkdir()
    document.write_text("See `tests/test_doc_paths.py::test_x`, `kernels/rne.py`, `nedyn/io.py`, `rne.py`,\n"
                        "[the errors](errors.md), `pytest tests/test_properties.py -q`, `kernels/nowhere.py`,\n"
                        "`no_such_module.py`, [gone](gone.md); not paths: `g_<key>.py`, `sizing/duty.csv`,\n"
                        "`docs/_build/html/index.html`, `numpy.ndarray`, [web](https://example.org).\n")
    tokens = [token for _, token, _ in named_paths(document.read_text(), str(document))]
    assert tokens == ["tests/test_doc_paths.py::test_x", "kernels/rne.py", "nedyn/io.py", "rne.py", "errors.md",
                      "tests/test_properties.py", "kernels/nowhere.py", "no_such_module.py", "gone.md"]
    # the document's own folder holds no errors.md: a link is relative to the document
    assert [entry.split(": ")[1] for entry in missing(str(document))] == [
        "errors.md", "tests/test_properties.py", "kernels/nowhere.py", "no_such_module.py", "gone.md"]
