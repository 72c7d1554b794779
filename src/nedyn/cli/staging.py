"""A command's output set appears whole: written into a hidden staging folder, then moved into place.

The staging folder sits beside the targets, on the same file system, so the final moves are
renames.  When the output folder does not exist yet, the staging folder *becomes* it by one
rename, so the set appears at once; otherwise each file is renamed into it after all of them
are written.  A run that fails or is interrupted (Ctrl-C, SIGTERM: the CLI turns both into an
exception) removes its staging folder; one killed outright (SIGKILL) leaves a hidden
``.nedyn-stage-<pid>-*`` folder, which no target name matches, so the rerun is not refused,
and which the next run in that place removes once process <pid> is gone.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import tempfile

from nedyn.io import check_writable, current_umask, move_into_place

PREFIX = ".nedyn-stage-"
_STALE = re.compile(re.escape(PREFIX) + r"(\d+)-")


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:          # someone else's process: leave its folder alone
        return True
    return True


def sweep(folder):
    """Remove staging folders in ``folder`` left by processes that no longer run."""
    try:
        entries = os.listdir(folder)
    except OSError:
        return
    for name in entries:
        match = _STALE.match(name)
        if match and int(match.group(1)) != os.getpid() and not _alive(int(match.group(1))):
            shutil.rmtree(os.path.join(folder, name), ignore_errors=True)


@contextlib.contextmanager
def staged(out_dir, force=False):
    """Yield a folder to write the outputs in; on success they are moved into ``out_dir``, else deleted.

    ``force`` false: a file of the set that exists in ``out_dir`` by the time of the move is
    refused (nothing is moved), as the command's early check refused it."""
    out_dir = os.path.abspath(out_dir)
    parent = os.path.dirname(out_dir)
    fresh = not os.path.exists(out_dir)
    home = parent if fresh else out_dir
    os.makedirs(home, exist_ok=True)
    sweep(home)
    stage = tempfile.mkdtemp(prefix=f"{PREFIX}{os.getpid()}-", dir=home)
    try:
        yield stage
        _move_into_place(stage, out_dir, fresh, force)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _move_into_place(stage, out_dir, fresh, force):
    if fresh and not os.path.exists(out_dir):
        os.chmod(stage, 0o777 & ~current_umask())          # mkdtemp makes 0700; give the folder the usual permissions
        try:
            os.rename(stage, out_dir)                # the whole set at once
            return
        except OSError:                              # the folder appeared meanwhile: move file by file
            os.makedirs(out_dir, exist_ok=True)
    names = sorted(os.listdir(stage))
    check_writable([os.path.join(out_dir, name) for name in names], force)
    for name in names:
        move_into_place(os.path.join(stage, name), os.path.join(out_dir, name))
