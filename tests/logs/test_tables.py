"""Strict table reading: delimiters detected, plain numbers only, located errors, exact joint columns."""

import os

import numpy as np
import pytest

import nedyn
from nedyn.errors import DataFileError
from nedyn.logs.columns import joint_columns
from nedyn.logs.tables import read_csv, read_table

ROWS = [[0.0, 0.5, -1.25], [0.002, 0.5001, -1.2e-3]]


@pytest.mark.parametrize("sep", [",", ";", "\t", " ", "   "])
def test_delimiters_are_detected(tmp_path, sep):
    path = tmp_path / "log.txt"
    path.write_text(sep.join(["t", "q1", "q2"]) + "\n" + "\n".join(sep.join(repr(v) for v in r) for r in ROWS) + "\n")
    header, data = read_csv(str(path))
    assert header == ["t", "q1", "q2"]
    np.testing.assert_array_equal(data, ROWS)


def test_blank_lines_bom_and_line_numbers(tmp_path):
    path = tmp_path / "log.csv"
    path.write_bytes("\ufefft,q1\r\n\r\n1,2\r\n\r\n3,4\r\n".encode())
    header, data, lines = read_table(str(path))
    assert header == ["t", "q1"] and lines.tolist() == [3, 5]
    np.testing.assert_array_equal(data, [[1, 2], [3, 4]])


@pytest.mark.parametrize("cell, message", [
    ("nan", "NaN and infinite values are refused"), ("-inf", "NaN and infinite"), ("Infinity", "NaN and infinite"),
    ("1_000", "'1_000' is not a number"), ("0x10", "is not a number"), ("", "empty cell"),
    ("1e999", "overflows a double"), ("1.5.2", "is not a number"),
])
def test_cells_that_are_not_plain_finite_numbers(tmp_path, cell, message):
    path = tmp_path / "bad.csv"
    path.write_text(f"t,q1,q2\n0,1,2\n0.1,{cell},3\n")
    with pytest.raises(DataFileError, match=f"bad.csv:3:2: column 'q1': .*{message}"):
        read_csv(str(path))


def test_decimal_comma_is_named(tmp_path):
    path = tmp_path / "de.csv"
    path.write_text("t;q1\n0;1,5\n")
    with pytest.raises(DataFileError, match=r"de\.csv:2:2: column 'q1': '1,5' has a decimal comma"):
        read_csv(str(path))


@pytest.mark.parametrize("text, message", [
    ("", ":1:1: missing header row"), ("t,q1\n", "header but no data rows"), ("t,t\n1,2\n", "'t' appears twice"),
    ("t,,q\n1,2,3\n", ":1:2: empty column name"), ("0,1\n1,2\n", "the first row holds numbers"),
    ("t,q1\n1,2\n1,2,3\n", ":3:3: expected 2 columns"),
])
def test_malformed_tables(tmp_path, text, message):
    path = tmp_path / "x.csv"
    path.write_text(text)
    with pytest.raises(DataFileError, match=message):
        read_csv(str(path))


def test_joint_columns_by_number_or_name_in_the_robots_order():
    robot = nedyn.planar_2r()
    names = robot.joint_names
    header = ["t", f"q_{names[1]}", "q1", "tau2", "tau1"]
    data = np.arange(10.0).reshape(2, 5)
    q, tau = joint_columns("f", header, data, robot, ("q", "tau"))
    np.testing.assert_array_equal(q, data[:, [2, 1]])
    np.testing.assert_array_equal(tau, data[:, [4, 3]])


@pytest.mark.parametrize("header, message", [
    (["t", "q1", "q2", "q3"], "column 'q3': robot '.*' has 2 joints"),
    (["t", "q1", "q2", "q_elbow9"], "column 'q_elbow9': robot '.*' has no joint 'elbow9'"),
    (["t", "q1"], "missing column 'q2'"),
])
def test_joint_columns_must_be_exactly_the_robots(header, message):
    with pytest.raises(DataFileError, match=message):
        joint_columns("f.csv", header, np.zeros((1, len(header))), nedyn.planar_2r(), ("q",))


def test_the_same_joint_twice_is_refused():
    robot = nedyn.planar_2r()
    header = ["q1", "q2", f"q_{robot.joint_names[0]}"]
    with pytest.raises(DataFileError, match="both give joint 1"):
        joint_columns("f.csv", header, np.zeros((1, 3)), robot, ("q",))


# --- reading large tables: streamed, in a few times the file's size, the same answers and errors -------------
def _plain_table(path, rows, rng):
    values = np.column_stack([np.arange(rows) * 0.002, rng.uniform(-3, 3, (rows, 2))])
    path.write_text("t,q1,q2\n" + "".join(f"{t!r},{a!r},{b!r}\n" for t, a, b in values.tolist()))
    return values


def test_a_plain_table_is_read_in_a_few_times_its_size(tmp_path, rng):
    import tracemalloc

    path = tmp_path / "big.csv"
    values = _plain_table(path, 100_000, rng)
    tracemalloc.start()
    try:
        header, data, lines = read_table(str(path))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert header == ["t", "q1", "q2"] and lines.tolist() == list(range(2, 100_002))
    np.testing.assert_array_equal(data, values)              # repr() round-trips: the very same doubles
    assert peak <= 3 * path.stat().st_size, f"{peak / path.stat().st_size:.1f} x the file"


TEXTS = {
    "plain": "t,q1\n0,1.5\n0.1,-2e-3\n",
    "crlf and trailing blank lines": "t,q1\r\n0,1\r\n1,2\r\n\r\n\n",
    "blank line between rows": "t,q1\n0,1\n\n1,2\n",
    "blank lines before the header": "\n  \nt q1\n0 1\n",
    "spaces around cells": "t , q1\n 0 , 1 \n",
    "whitespace with tabs": "t\tq1 q2\n0 \t 1  2\n",
    "quoted cells": 't,q1\n"0","1"\n',
    "a form feed ends a line": "t,q1\n0,1\x0c1,2\n",
    "a lone carriage return": "t,q1\r0,1\r1,2\r",
    "bom": "\ufefft;q1\n0;1\n",
    "nan": "t,q1\n0,nan\n",
    "overflow after a bad cell": "t,q1\n0,1e999\n1,x\n",
    "a short row": "t,q1\n0,1\n1\n",
    "a long row": "t,q1\n0,1,2\n",
    "the same wrong length everywhere": "t,q1\n0,1,2\n1,2,3\n",
    "trailing delimiter": "t,q1\n0,1,\n",
    "letters": "t,q1\n0,1e\n",
    "only delimiters": "t,q1\n,\n0,1\n",
    "spaces only in a row": "t,q1\n0,1\n   \n1,2\n",
    "no rows": "t,q1\n\n",
    "no newline at the end": "t,q1\n0,1",
    "numbers as the header": "0,1\n1,2\n",
}


@pytest.mark.parametrize("name", sorted(TEXTS))
def test_the_fast_and_the_exact_reader_agree(tmp_path, name):
    from nedyn.logs import tables

    path = tmp_path / "t.csv"
    path.write_bytes(TEXTS[name].encode())

    def outcome(read):
        try:
            header, data, lines = read()
            return header, data.tolist(), lines.tolist()
        except DataFileError as exc:
            return str(exc)

    with open(path, "rb") as fh:
        exact = outcome(lambda: tables._exact(str(path), fh, None))
    assert outcome(lambda: read_table(str(path))) == exact


def test_a_header_of_200000_names_is_not_quadratic(tmp_path):
    """Not a timing test: a guard (the header check searched the list for every name: 200,000 took minutes)."""
    import time

    path = tmp_path / "wide.csv"
    names = ["t", "q1", "q2"] + [f"x{k}" for k in range(200_000)]
    path.write_text(",".join(names) + "\n" + ",".join(["0"] * len(names)) + "\n")
    start = time.process_time()
    header, data = read_csv(str(path))
    assert header == names and data.shape == (1, len(names))
    assert time.process_time() - start < 10
    path.write_text(",".join(names + ["x7"]) + "\n" + ",".join(["0"] * (len(names) + 1)) + "\n")
    with pytest.raises(DataFileError, match=r"wide\.csv:1:200004: column 'x7' appears twice"):
        read_csv(str(path))


def test_a_device_or_binary_file_is_refused_without_filling_the_memory(tmp_path):
    if os.path.exists("/dev/zero"):
        with pytest.raises(DataFileError, match=r"/dev/zero: a line longer than 16 MiB \(from byte 0\); not a table"):
            read_csv("/dev/zero")
    path = tmp_path / "bin.csv"
    path.write_bytes(b"t,q1\n0,1\n1,\xff\n")
    with pytest.raises(DataFileError, match=r"bin\.csv: not a text file \(invalid start byte at byte 11\)"):
        read_csv(str(path))


def test_a_pipe_is_read_too(tmp_path):
    import threading

    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)

    def write():
        with open(fifo, "w") as fh:
            fh.write("t,q1\n0,1\n1,2\n")

    writer = threading.Thread(target=write)
    writer.start()
    header, data, lines = read_table(str(fifo))
    writer.join()
    assert header == ["t", "q1"] and data.tolist() == [[0, 1], [1, 2]] and lines.tolist() == [2, 3]
