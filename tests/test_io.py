"""Outputs are whole or absent, and go only to regular files or new paths: a device is written through,
never replaced; a FIFO, socket or block device is refused."""

import os
import socket
import stat
import sys

import pytest

from nedyn.cli import main
from nedyn.errors import OutputExistsError
from nedyn.io import Tabular, atomic_write, check_writable


def _device(tmp_path, name, minor):
    """A character device node like /dev/null (minor 3) or /dev/full (minor 7), made here: needs root."""
    path = tmp_path / name
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    except (PermissionError, AttributeError):
        pytest.skip("making a device node needs root")
    return path


def test_a_character_device_is_written_through_and_stays_a_device(tmp_path):
    null = _device(tmp_path, "null", 3)
    with pytest.raises(OutputExistsError, match="null: exists; use --force"):
        atomic_write(null, "x")
    atomic_write(null, "x", force=True)
    assert stat.S_ISCHR(os.stat(null).st_mode)
    full = _device(tmp_path, "full", 7)
    with pytest.raises(OSError, match=r"full: cannot write \(No space left on device\)$"):
        atomic_write(full, b"x" * 10, force=True)
    assert stat.S_ISCHR(os.stat(full).st_mode) and sorted(os.listdir(tmp_path)) == ["full", "null"]


def test_the_cli_writes_through_a_device_and_reports_a_full_one(tmp_path, capsys):
    full = _device(tmp_path, "full", 7)
    traj = tmp_path / "tr.csv"
    traj.write_text("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n")
    assert main(["loads", "2r", "--trajectory", str(traj), "--out", str(full), "--force"]) == 2
    assert capsys.readouterr().err == f"nedyn: error: {full}: cannot write (No space left on device)\n"
    assert stat.S_ISCHR(os.stat(full).st_mode)
    null = _device(tmp_path, "null", 3)
    assert main(["loads", "2r", "--trajectory", str(traj), "--out", str(null), "--force"]) == 0
    assert stat.S_ISCHR(os.stat(null).st_mode)


def test_a_fifo_or_socket_is_refused_even_with_force(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match=r"fifo: is a FIFO; outputs go to regular files or new paths"):
        atomic_write(fifo, "x", force=True)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(tmp_path / "sock"))
        with pytest.raises(ValueError, match=r"sock: is a socket"):
            check_writable([tmp_path / "new.csv", tmp_path / "sock"], force=True)
    assert stat.S_ISSOCK(os.stat(tmp_path / "sock").st_mode)


def test_a_staged_set_writes_through_a_device_it_meets(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    null = _device(out, "simulation.csv", 3)
    assert main(["simulate", "2r", "--q0", "0,0", "--duration", "0.1", "--no-animation", "--out", str(out),
                 "--force"]) == 0
    assert stat.S_ISCHR(os.stat(null).st_mode) and (out / "motion.png").stat().st_size > 0


class _Record(Tabular):
    """A record planted here: names and numbers, of two rows."""

    def columns(self):
        return {"joint": ["shoulder", "elbow"], "t": [0.0, 0.5], "x": [1.5, 2.0]}


class _Timed(_Record):
    frame_index = "t"


def test_a_tabular_record_writes_its_columns_whole_names_as_text_numbers_as_numbers(tmp_path):
    record = _Record()
    table = record.table()
    assert list(table) == ["joint", "t", "x"] and table["joint"].tolist() == ["shoulder", "elbow"]
    assert table["x"].dtype.kind == "f"
    path = tmp_path / "r.csv"
    record.to_csv(path)
    assert path.read_text() == "joint,t,x\nshoulder,0,1.5\nelbow,0.5,2\n"
    with pytest.raises(OutputExistsError):
        record.to_csv(path)
    record.to_csv(path, force=True)


def test_a_tabular_record_without_pandas_names_itself(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)          # import pandas now fails
    with pytest.raises(ModuleNotFoundError, match=r"^_Timed.to_dataframe needs pandas \(pip install pandas\)"):
        _Timed().to_dataframe()


def test_a_tabular_record_indexes_its_frame_by_the_column_it_names():
    pandas = pytest.importorskip("pandas")
    plain, timed = _Record().to_dataframe(), _Timed().to_dataframe()
    assert list(plain) == ["joint", "t", "x"] and plain.index.tolist() == [0, 1]
    assert list(timed) == ["joint", "x"] and timed.index.name == "t" and timed.index.tolist() == [0.0, 0.5]
    assert isinstance(timed, pandas.DataFrame)
