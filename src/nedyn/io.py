"""Files out: writes that are whole or absent, and the result records' tables.

Every writer goes through :func:`atomic_write`: the content is written to a temporary file
in the destination folder and renamed over the target only when complete, so a failure
never leaves half a file; an existing file is replaced only with ``force=True``.  Outputs go to
regular files or new paths: a character device (``/dev/null``, ``/dev/full``) is written through,
never replaced by a file (which a rename would do, for root); a FIFO, socket or block device is
refused.

A result record that is a table (a duty cycle, an envelope, a simulation) says what its columns
are and takes :class:`Tabular`'s ``table()``, ``to_csv()`` and ``to_dataframe()``.
"""

from __future__ import annotations

import csv
import hashlib
import io
import os
import stat
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.errors import OutputExistsError

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

# a file name: a string or a path object
StrPath = str | os.PathLike[str]
#: a table: column name -> one entry per row (names as str, the others numbers)
Columns = Mapping[str, Sequence[Any] | NDArray[Any]]


def current_umask() -> int:
    """The process's file-creation mask (read without changing it), for files and folders made by hand."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


_REFUSED = ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"), (stat.S_ISBLK, "a block device"))


def _mode(path: StrPath) -> int | None:
    try:
        return os.stat(path).st_mode
    except OSError:
        return None


def is_device(path: StrPath) -> bool:
    """True when ``path`` is a character device (``/dev/null``, a terminal): outputs are written through it."""
    mode = _mode(path)
    return mode is not None and stat.S_ISCHR(mode)


def check_writable(paths: Iterable[StrPath], force: bool = False) -> None:
    """Check output paths before writing anything.

    ValueError if one is a FIFO, socket or block device (an output never goes into or over one);
    OutputExistsError if one exists and ``force`` is false (a character device counts as existing:
    with ``force`` it is written through)."""
    paths = list(paths)
    for path in paths:
        mode = _mode(path)
        for test, what in _REFUSED:
            if mode is not None and test(mode):
                raise ValueError(f"{path}: is {what}; outputs go to regular files or new paths (or through a "
                                 "character device such as /dev/null), never into or over " + what)
    if force:
        return
    existing = [p for p in paths if os.path.exists(p)]
    if existing:
        more = f" (and {len(existing) - 1} more)" if len(existing) > 1 else ""
        raise OutputExistsError(f"{existing[0]}: exists{more}; use --force to overwrite")


def atomic_write(path: StrPath, data: str | bytes, force: bool = False) -> None:
    """Write ``data`` (str or bytes) to ``path`` whole or not at all (through it, when it is a character device)."""
    check_writable([path], force)
    if is_device(path):
        _write_through(path, data if isinstance(data, bytes) else data.encode("utf-8"))
        return
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = write_staged(folder, data, 0o666 & ~current_umask())     # the usual permissions of a new file
    try:
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_staged(folder: StrPath, data: str | bytes, mode: int, prefix: str = ".nedyn-") -> str:
    """A new temporary file in ``folder`` holding ``data`` (str as UTF-8), permissions ``mode``; its path.

    The file is created exclusively (``O_EXCL``, never through a link, by :func:`tempfile.mkstemp`)
    and is removed again if writing fails (a full disk), so the caller gets a whole file or an
    ``OSError``; it renames (or links) the file into place itself."""
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=prefix, suffix=".tmp")
    try:
        if isinstance(data, bytes):
            with os.fdopen(fd, "wb") as binary:
                binary.write(data)
        else:
            with os.fdopen(fd, "w", newline="", encoding="utf-8") as text:
                text.write(data)
        os.chmod(tmp, mode)     # exactly ``mode``: mkstemp's 0600 is masked by the umask
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return tmp


def _write_through(path: StrPath, data: bytes) -> None:
    try:
        with open(path, "wb") as fh:
            fh.write(data)
    except OSError as exc:
        raise OSError(f"{path}: cannot write ({exc.strerror or exc})") from None


def move_into_place(src: StrPath, dst: StrPath) -> None:
    """Rename the finished file ``src`` over ``dst``; write it through ``dst`` if that is a character device."""
    if is_device(dst):
        with open(src, "rb") as fh:
            _write_through(dst, fh.read())
        os.unlink(src)
    else:
        os.replace(src, dst)


def _csv(header: Sequence[str], rows: Iterable[Iterable[Any]], fmt: str) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([v if isinstance(v, str) else fmt % v for v in row])
    return buf.getvalue()


def csv_text(header: Sequence[str], rows: ArrayLike, fmt: str = "%.10g") -> str:
    """CSV text of a header and a 2-D array of numbers."""
    return _csv(header, np.atleast_2d(rows), fmt)


def table_csv_text(columns: Columns, fmt: str = "%.10g") -> str:
    """CSV text of a table: a header of the column names, one row per entry; numbers with ``fmt``."""
    return _csv(list(columns), zip(*columns.values(), strict=True), fmt)


def write_csv(path: StrPath, header: Sequence[str], rows: ArrayLike, force: bool = False) -> None:
    """Write a numeric table to ``path`` atomically."""
    rows = np.asarray(rows, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != len(header):
        raise ValueError(f"rows: expected shape (samples, {len(header)}), got {rows.shape}")
    atomic_write(path, csv_text(header, rows), force)


def write_table_csv(path: StrPath, columns: Columns, force: bool = False) -> None:
    """Write a table (names and numbers) to ``path`` as CSV, atomically; an existing file only with ``force``."""
    atomic_write(path, table_csv_text(columns), force)


class Tabular:
    """A result record that is a table: it gives :meth:`columns`, and takes ``table()``, ``to_csv()`` and
    ``to_dataframe()`` from here (written once for every record)."""

    #: the column that indexes :meth:`to_dataframe`'s frame (None: the rows' numbers)
    frame_index: ClassVar[str | None] = None

    def columns(self) -> Columns:
        """The table: column name -> one entry per row."""
        raise NotImplementedError

    def table(self) -> dict[str, NDArray[Any]]:
        """:meth:`columns` as a dict of numpy arrays, one entry per row (names an array of str), whatever is
        installed."""
        return {k: np.asarray(v) for k, v in self.columns().items()}

    def to_dataframe(self) -> pandas.DataFrame:
        """:meth:`table` as a pandas DataFrame, indexed by :attr:`frame_index` when the record names one.

        pandas is optional (nedyn does not install it): without it a ModuleNotFoundError naming the
        method, ``pip install pandas`` and ``table()``, which works without it."""
        try:
            import pandas
        except ImportError:
            raise ModuleNotFoundError(f"{type(self).__name__}.to_dataframe needs pandas (pip install pandas); "
                                      "table() gives the same columns as a dict of arrays", name="pandas") from None
        columns = self.table()
        index = None if self.frame_index is None else columns.pop(self.frame_index)
        frame = pandas.DataFrame(columns)
        if index is not None:
            frame.index = pandas.Index(index, name=self.frame_index)
        return frame

    def to_csv(self, path: StrPath, force: bool = False) -> None:
        """Write :meth:`table` as CSV (whole or not at all; an existing file only with ``force``)."""
        write_table_csv(path, self.columns(), force)


def save_figure(fig: Figure, path: StrPath, force: bool = False, **kwargs: Any) -> None:
    """Save a matplotlib figure atomically (PNG unless the suffix says otherwise)."""
    buf = io.BytesIO()
    fig.savefig(buf, format=os.path.splitext(path)[1].lstrip(".") or "png", **kwargs)
    atomic_write(path, buf.getvalue(), force)


def file_sha256(path: StrPath) -> str:
    """The SHA-256 of a file's bytes, in hex (read in 1 MiB blocks: inputs of any size), for the reports'
    record of their input files."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
