"""The generated-kernel cache's files, trusted only when they are nedyn's: folders that only their user can
write, modules sealed with their key and a hash, read once without following a link, checked, and executed
from exactly the bytes checked.

A generated module runs as the user who imports it, so a file someone else could have put in its place is
never imported.  The rules:

* the cache folder (and each parent nedyn creates) is made 0700 whatever the umask; a folder owned by
  another user, or writable by group or others, is refused (:func:`folder_problem`);
* a module's first line is ``# nedyn generated module key=<key> sha256=<hex>``, the SHA-256 of the rest of
  the file (:func:`seal`); the key and the hash detect a damaged, cut-short or mislabelled file.  They are
  no signature (the key is computed from public inputs): what keeps others' code out is that only the
  user can write the folder and that the file must be a regular file the user owns and alone may write;
* a module is read through one descriptor opened with ``O_NOFOLLOW`` (a link, even to a good file, is
  refused), checked by :func:`read_sealed`, and executed by :func:`execute` from the bytes read -- a
  file changed between the check and the import changes nothing; ``__file__`` stays the real path, so
  numba's on-disk cache of the compiled entry points works as for an imported file;
* a module is written to a new file of the folder (``O_EXCL``, 0600) and linked or renamed into place
  (:func:`write_sealed`), so no reader ever sees half a file;
* when nedyn cannot use the cache, it generates into :func:`private_folder`, a temporary folder of its
  own (0700), one per process, removed when the process exits.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import os
import re
import secrets
import shutil
import stat
import sys
import tempfile
from types import ModuleType

from nedyn.io import write_staged

_SEAL = re.compile(rb"# nedyn generated module key=([0-9a-f]{32}) sha256=([0-9a-f]{64})\n")
_LARGEST = 1 << 28     # 256 MiB: a generated module of a humanoid is a few MB; a larger file is not nedyn's
_PRIVATE: dict[int, str] = {}


class Refused(Exception):
    """A cache folder or module nedyn does not use; the message says why (``"is a symbolic link"``)."""


def _writers(mode: int) -> str | None:
    """Who besides the owner may write, by the permission bits (None: nobody)."""
    who = [name for bit, name in ((stat.S_IWGRP, "group"), (stat.S_IWOTH, "others")) if mode & bit]
    return " and ".join(who) or None


def _ownership_problem(info: os.stat_result) -> str | None:
    """Why a file or folder with this status is not the current user's own, or None when it is."""
    uid = getattr(os, "getuid", lambda: info.st_uid)()      # no uids (Windows): the owner is not checked
    if info.st_uid != uid:
        return f"is owned by uid {info.st_uid}, not by this user (uid {uid})"
    writers = _writers(info.st_mode)
    if writers:
        return f"is writable by {writers} (mode {stat.S_IMODE(info.st_mode):04o}), not only by its owner"
    return None


def folder_problem(folder: str) -> str | None:
    """Why ``folder`` may not hold generated modules (another user could put code there), or None.

    Raises OSError when its status cannot be read, NotADirectoryError when it is not a folder."""
    info = os.stat(folder)      # a link to a folder is judged by the folder it leads to
    if not stat.S_ISDIR(info.st_mode):
        raise NotADirectoryError(errno.ENOTDIR, "it is a file, not a folder", folder)
    return _ownership_problem(info)


def make_folder(folder: str) -> None:
    """``folder`` and each missing parent, made 0700 whatever the umask (a cache is its user's own).

    Raises OSError (NotADirectoryError, PermissionError, ...) when one cannot be made; a folder
    that exists already is left as it is (:func:`folder_problem` judges it)."""
    missing = []
    head = os.path.abspath(folder)
    while not os.path.lexists(head):
        missing.append(head)
        head = os.path.dirname(head)
    for path in reversed(missing):
        try:
            os.mkdir(path, 0o700)
        except FileExistsError:     # another process made it first: it is judged like any existing folder
            continue
        os.chmod(path, 0o700)       # mkdir's mode is masked by the umask (0o200 would give 0500)


def private_folder() -> str:
    """This process's own temporary folder for generated modules (0700), made on first use and reused;
    removed when the process exits.  Keyed by process id: a forked child makes its own."""
    pid = os.getpid()
    folder = _PRIVATE.get(pid)
    if folder is None:
        folder = _PRIVATE[pid] = tempfile.mkdtemp(prefix="nedyn-generated-")
        atexit.register(_remove_private, pid, folder)
    return folder


def _remove_private(pid: int, folder: str) -> None:
    if os.getpid() == pid:      # a forked child inherits the handler, not the folder
        shutil.rmtree(folder, ignore_errors=True)


def seal(key: str, text: str) -> bytes:
    """A module's file: the header line with its key and the SHA-256 of ``text``, then ``text``."""
    body = text.encode("utf-8")
    return f"# nedyn generated module key={key} sha256={hashlib.sha256(body).hexdigest()}\n".encode() + body


def unseal(data: bytes, key: str) -> str:
    """The whole text of a module's file ``data`` when its header names ``key`` and its hash matches.

    Raises Refused naming the rule broken (empty, no header, another key, a hash that does not match)."""
    if not data:
        raise Refused("is empty")
    first, newline, body = data.partition(b"\n")
    sealed = _SEAL.fullmatch(first + newline)
    if sealed is None:
        raise Refused("does not start with nedyn's header line (not a module nedyn wrote)")
    if sealed.group(1).decode() != key:
        raise Refused(f"is sealed for key {sealed.group(1).decode()}, not for its own key {key}")
    if hashlib.sha256(body).hexdigest() != sealed.group(2).decode():
        raise Refused("does not match the SHA-256 of its header (changed or cut short since nedyn wrote it)")
    return data.decode("utf-8")     # hashed as nedyn wrote it, so UTF-8; the header line kept for line numbers


def read_sealed(path: str, key: str) -> str:
    """The checked text of the module at ``path`` (see :func:`unseal`), read through one descriptor.

    Raises FileNotFoundError when nothing is at ``path``, Refused when something is that nedyn
    does not import: a link (even to a good file), a folder or other non-regular file, a file
    another user owns or may write, a damaged or foreign module."""
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    if not hasattr(os, "O_NOFOLLOW") and os.path.islink(path):     # no O_NOFOLLOW: the check before opening
        raise Refused("is a symbolic link")
    try:
        fd = os.open(path, flags)   # O_NONBLOCK: a FIFO opens (and is refused below) instead of blocking
    except FileNotFoundError:
        raise
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise Refused("is a symbolic link") from None
        raise Refused(f"cannot be read ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)     # the status of what was opened, not of what the name means now
        if stat.S_ISDIR(info.st_mode):
            raise Refused("is a folder")
        if not stat.S_ISREG(info.st_mode):
            raise Refused("is not a regular file")
        problem = _ownership_problem(info)
        if problem:
            raise Refused(problem)
        if info.st_size > _LARGEST:
            raise Refused(f"is {info.st_size:,} bytes, larger than any generated module")
        with os.fdopen(fd, "rb", closefd=False) as fh:      # only now: a file object refuses a folder (EISDIR)
            data = fh.read(_LARGEST + 1)
    finally:
        os.close(fd)
    return unseal(data, key)


def write_sealed(path: str, data: bytes, replace: bool) -> bool:
    """Put ``data`` at ``path`` whole (a new 0600 file of the folder, then linked or renamed into place).

    With ``replace`` false the file is linked, so that of two processes writing the same module the
    first wins: False when a file was there already (left as it is).  With ``replace`` true whatever is
    at ``path`` is replaced (a link, a file; a folder is moved aside).  Raises OSError when the folder
    cannot be written (no permission, a read-only or full disk)."""
    tmp = write_staged(os.path.dirname(path), data, 0o600, prefix=".g-")
    try:
        if not replace:
            try:
                os.link(tmp, path)
                return True
            except FileExistsError:
                return False
            except OSError:     # a file system without hard links: renamed (which may replace an equal file)
                pass
        _move_aside_folder(path)
        os.replace(tmp, path)
        return True
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def _move_aside_folder(path: str) -> None:
    """A folder at ``path`` out of the way of a rename: removed when empty, else renamed beside it (its
    contents are not nedyn's to delete).  Raises OSError when neither can be done."""
    with contextlib.suppress(FileNotFoundError):
        if not stat.S_ISDIR(os.lstat(path).st_mode):
            return
        try:
            os.rmdir(path)
        except OSError:
            os.rename(path, f"{path}.aside-{secrets.token_hex(4)}")


class _SealedLoader(importlib.abc.Loader):
    """Executes a module from text already read and checked, never from the file again."""

    def __init__(self, path: str, text: str) -> None:
        self.path, self.text = path, text

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> None:
        return None     # the default module object

    def exec_module(self, module: ModuleType) -> None:
        # compiled under the real path: tracebacks, inspect and numba's cache locator read it as the module's file
        exec(compile(self.text, self.path, "exec"), module.__dict__)

    def get_source(self, fullname: str) -> str:
        return self.text


def execute(path: str, text: str, name: str) -> ModuleType:
    """The module ``name`` run from ``text`` (checked by :func:`read_sealed` or just written), registered in
    ``sys.modules``, its ``__file__`` the real ``path``."""
    spec = importlib.machinery.ModuleSpec(name, _SealedLoader(path, text), origin=path)
    spec.has_location = True        # so module_from_spec sets __file__
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        assert spec.loader is not None
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module
