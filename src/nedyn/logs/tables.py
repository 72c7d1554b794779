"""Numeric tables read strictly, with errors that name file, line and column.

Tables (CSV, TSV, semicolon- or whitespace-separated, the delimiter detected) take plain
decimal numbers only; a cell that is not one is an error naming file, line and column.

How: a file is streamed, never held whole.  A first pass scans it in blocks of bytes: when the
data hold nothing but digits, ``. e E + -``, the delimiter, spaces and line ends ``\\n`` or
``\\r\\n`` (no quotes, no other characters), numpy's C reader (``numpy.loadtxt``) parses them
straight into the array -- 10^6 rows in under a second, at about the memory of the numbers.
numpy's reader rather than pyarrow or polars: it is a dependency already, it converts with
Python's own correctly rounded parser (both paths give the same bits), and on those bytes what
it accepts is exactly the plain-number rule.  Any other file (quoted cells, ``nan``, a stray
letter, blank lines between rows, a row of the wrong length, an overflow) goes to the exact
reader, row by row in Python, which applies every rule and names the first cell that breaks
one; it streams too, storing the numbers as it goes.
"""

from __future__ import annotations

import array
import csv
import io
import math
import os
import re
import warnings
from collections.abc import Iterator

import numpy as np

from nedyn.errors import DataFileError, excerpt

# A number as a data file may write it: plain decimal with an optional exponent ("1", "-0.5", ".5",
# "2.", "1e-3").  Python's float() also reads "nan", "inf", "1_000" and " 1 "; a log should not.
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
DELIMITERS = {",": "comma", ";": "semicolon", "\t": "tab", " ": "whitespace"}
LINE_LIMIT = 16 * 2**20        # bytes in one line (a row of some 800,000 numbers): a longer one is no table
_CHUNK = 4 * 2**20             # bytes scanned at a time
_BOM = b"\xef\xbb\xbf"
_BREAKS = re.compile("[\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029]")     # where str.splitlines breaks, besides \n
_WHITE = b" \t\r\n"


def detect_delimiter(header_line: str) -> str:
    """The delimiter of a table from its header line: tab, semicolon or comma if present, else whitespace.

    An explicit rule rather than ``csv.Sniffer``: a header of names has no quoted cells or
    decimal separators to confuse it, and the rule's order (tab, semicolon, comma) is what
    makes a TSV with commas in its names or a semicolon CSV (decimal-comma locales) read right.
    """
    for delimiter in ("\t", ";", ","):
        if delimiter in header_line:
            return delimiter
    return " "


def _bad_cell(path, lineno, col, name, cell):
    text = cell.strip()
    if not text:
        why = "empty cell"
    elif text.lower().lstrip("+-") in ("nan", "inf", "infinity"):
        why = f"value is not finite ({text!r}: NaN and infinite values are refused; drop or repair those samples)"
    elif re.fullmatch(r"[+-]?\d+,\d+", text):
        why = f"{text!r} has a decimal comma; write numbers with a decimal point"
    else:
        why = f"{excerpt(text)} is not a number (plain decimal numbers such as -1.5 or 2e-3)"
    return DataFileError(f"{path}:{lineno}:{col}: column '{name}': {why}")


def read_table(path: str | os.PathLike[str], delimiter: str | None = None) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Read a numeric table with a header row, strictly.

    Parameters
    ----------
    path : str
    delimiter : {",", ";", "\\t", " "}, optional
        Default: detected from the header line (:func:`detect_delimiter`); ``" "`` splits at
        runs of spaces and tabs.

    Returns
    -------
    header : list of str
    data : ndarray (rows, columns)
    lines : ndarray (rows,) of int
        The 1-based line of each data row in the file (blank lines are skipped).

    Raises
    ------
    DataFileError
        "FILE:LINE:COLUMN: ..." for a cell that is not a plain finite number (``nan``,
        ``inf``, ``1_000`` and decimal commas are refused), a row of the wrong length, a
        missing or duplicated header name, or an empty table; a line longer than 16 MiB.
    """
    if delimiter is not None and delimiter not in DELIMITERS:
        raise ValueError(f"delimiter: expected one of {sorted(DELIMITERS)}, got {delimiter!r}")
    try:
        with open(path, "rb") as fh:
            table = _fast(path, fh, delimiter) if fh.seekable() else None
            if table is None:
                if fh.seekable():
                    fh.seek(0)
                table = _exact(path, fh, delimiter)
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return table


def _physical_lines(path, fh) -> Iterator[str]:
    """Each line of the binary file ``fh`` from where it stands, split at b"\\n" (kept), decoded as UTF-8.

    The byte-order mark opening a file is dropped; a line longer than LINE_LIMIT is an error (a
    device or binary file read by mistake must not fill the memory), as is a byte that is not UTF-8."""
    offset = fh.tell() if fh.seekable() else 0
    while True:
        raw = fh.readline(LINE_LIMIT + 1)
        if not raw:
            return
        if len(raw) > LINE_LIMIT:
            raise DataFileError(f"{path}: a line longer than {LINE_LIMIT // 2**20} MiB (from byte {offset}); "
                                "not a table")
        skip = 3 if offset == 0 and raw.startswith(_BOM) else 0     # the BOM is not part of the first name
        try:
            text = raw[skip:].decode("utf-8")
        except UnicodeDecodeError as exc:
            raise DataFileError(f"{path}: not a text file ({exc.reason} at byte {offset + skip + exc.start})") from None
        yield text
        offset += len(raw)


def _text_lines(path, fh) -> Iterator[str]:
    """The file's lines as ``str.splitlines`` splits a text (\\r, \\f, \\u2028 ... end lines too), streamed."""
    for line in _physical_lines(path, fh):
        yield from line.splitlines()


# --- the exact reader: every rule, row by row ---------------------------------------------------------------
def _exact(path, fh, delimiter):
    lines = _text_lines(path, fh)
    lineno, first = 0, ""
    for first in lines:
        lineno += 1
        if first.strip():
            break
    if not first.strip():
        raise DataFileError(f"{path}:1:1: missing header row")
    delimiter = detect_delimiter(first) if delimiter is None else delimiter
    rows = _split(_prepend(first, lines), delimiter)
    try:
        header = [cell.strip() for cell in next(rows)]
        _check_header(path, lineno, header)
        values, where = array.array("d"), array.array("q")
        for row_line, row in enumerate(rows, start=lineno + 1):
            if row and any(c.strip() for c in row):
                values.extend(_row_numbers(path, row_line, header, row, delimiter))
                where.append(row_line)
    except csv.Error as exc:
        raise DataFileError(f"{path}: not a {DELIMITERS[delimiter]}-separated table ({exc})") from None
    if not where:
        raise DataFileError(f"{path}:{lineno + 1}:1: the table has a header but no data rows")
    data = np.frombuffer(values, dtype=float).reshape(len(where), len(header))
    return header, data, np.frombuffer(where, dtype=np.int64)


def _prepend(first, lines):
    yield first
    yield from lines


def _split(lines, delimiter):
    if delimiter == " ":
        return (line.split() for line in lines)
    return csv.reader(lines, delimiter=delimiter)


def _row_numbers(path, lineno, header, row, delimiter):
    """The numbers of one data row, or the DataFileError naming its first bad cell."""
    if len(row) != len(header):
        raise DataFileError(f"{path}:{lineno}:{min(len(row), len(header)) + 1}: "
                            f"expected {len(header)} columns, got {len(row)} ({DELIMITERS[delimiter]}-separated)")
    row = [c.strip() for c in row]
    if not all(map(_NUMBER.fullmatch, row)):
        col = next(k for k, c in enumerate(row) if not _NUMBER.fullmatch(c))
        raise _bad_cell(path, lineno, col + 1, header[col], row[col])
    numbers = [float(c) for c in row]
    if any(map(math.isinf, numbers)):          # a plain number can still overflow a double (1e999)
        col = next(k for k, x in enumerate(numbers) if math.isinf(x))
        raise DataFileError(f"{path}:{lineno}:{col + 1}: column '{header[col]}': value is not finite "
                            f"({excerpt(row[col])} overflows a double)")
    return numbers


def _check_header(path, lineno, header):
    if not any(header):
        raise DataFileError(f"{path}:{lineno}:1: missing header row")
    seen = set()
    for col, name in enumerate(header, start=1):
        if not name:
            raise DataFileError(f"{path}:{lineno}:{col}: empty column name")
        if _NUMBER.fullmatch(name):
            raise DataFileError(f"{path}:{lineno}:{col}: the first row holds numbers ({excerpt(name)}); "
                                "the table needs a header row of column names")
        if name in seen:            # a set, not header.index: a header of 200,000 names is checked in milliseconds
            raise DataFileError(f"{path}:{lineno}:{col}: column '{name}' appears twice")
        seen.add(name)


# --- the fast path: numpy's C reader on plain files -------------------------------------------------------
def _allowed(delimiter):
    """The bytes a plain file's data may hold: digits, ``. e E + -``, spaces, line ends, the delimiter (and tabs
    where they separate cells)."""
    return b"0123456789.eE+- \r\n" + delimiter.encode() + (b"\t" if delimiter in " \t" else b"")


def _fast(path, fh, delimiter):
    """(header, data, lines) by numpy's reader when the file is plain (see the module's docstring), else None."""
    lineno, header_line = 0, ""
    for line in _physical_lines(path, fh):
        lineno += 1
        header_line = line[:-2] if line.endswith("\r\n") else line.rstrip("\n")
        if _BREAKS.search(header_line) or '"' in header_line:
            return None                 # lines broken where str.splitlines breaks them, quoted names: exact reader
        if header_line.strip():
            break
    if not header_line.strip():
        return None
    delimiter = detect_delimiter(header_line) if delimiter is None else delimiter
    header = [c.strip() for c in (header_line.split() if delimiter == " " else header_line.split(delimiter))]
    _check_header(path, lineno, header)
    start = fh.tell()
    rows = _plain_rows(fh, _allowed(delimiter))
    if not rows:
        return None
    fh.seek(start)
    text = io.TextIOWrapper(fh, encoding="ascii", newline=None)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            data = np.loadtxt(text, dtype=float, comments=None, delimiter=None if delimiter == " " else delimiter,
                              ndmin=2)
    except ValueError:                  # the exact reader names the cell
        return None
    finally:
        text.detach()                   # the file stays open for the exact reader
    if data.shape != (rows, len(header)) or not np.isfinite(data).all():
        return None
    return header, data, np.arange(lineno + 1, lineno + 1 + rows, dtype=np.int64)


def _plain_rows(fh, allowed):
    """The number of lines from where ``fh`` stands to the last one holding anything, if every byte is allowed
    and lines end in \\n or \\r\\n; else 0.  (A blank line among the rows makes numpy's row count smaller.)"""
    newlines = content_lines = 0
    while True:
        chunk = fh.read(_CHUNK)
        if not chunk:
            return content_lines
        if not chunk.endswith(b"\n"):
            chunk += fh.readline(LINE_LIMIT)   # whole lines only, so that no \r\n straddles two blocks
        if chunk.translate(None, allowed) or chunk.count(b"\r") != chunk.count(b"\r\n"):     # another byte left
            return 0
        end = len(chunk.rstrip(_WHITE))
        if end:
            content_lines = newlines + chunk.count(b"\n", 0, end) + 1
        newlines += chunk.count(b"\n")


def check_increasing(path: object, t: np.ndarray, lines: np.ndarray, col: int, name: str, hint: str = "") -> np.ndarray:
    """``t``, the table's column ``col`` named ``name``, if its stamps increase strictly; else the DataFileError
    naming file, line and column of the first stamp that does not follow the one before (``hint``: what to do)."""
    bad = np.flatnonzero(~(np.diff(t) > 0))
    if bad.size:
        k = int(bad[0])
        raise DataFileError(f"{path}:{lines[k + 1]}:{col + 1}: column '{name}': time stamp {t[k + 1]:.9g} does not "
                            f"follow {t[k]:.9g} (stamps must increase{hint})")
    return t


def read_csv(path: str | os.PathLike[str], delimiter: str | None = None) -> tuple[list[str], np.ndarray]:
    """Read a numeric CSV (or TSV, semicolon- or whitespace-separated table) with a header row.

    Returns ``(header, data)``; see :func:`read_table` for the rules and the errors.
    """
    header, data, _ = read_table(path, delimiter)
    return header, data
