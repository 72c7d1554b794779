"""Exception types shared by every part of nedyn."""


class ModelError(ValueError):
    """A robot model (or the file it came from) breaks a rule.

    The message names the body, joint or file and the rule, for example
    ``"joint 'elbow': axis has zero length"``.  Being a ``ValueError``, it is
    caught by code that handles bad input in general.
    """


class ModelWarning(UserWarning):
    """A model was loaded although it breaks a physical rule, because the caller asked for it.

    Raised (as a warning) by ``inertia_check="warn"`` in :func:`nedyn.from_urdf`,
    :func:`nedyn.from_dh` and DH table files; the message names the body and the rule.
    """


class CacheWarning(UserWarning):
    """nedyn did not use something it found in, or could not write, its generated-kernel cache.

    Warned by :func:`nedyn.specialize` when the cache folder is not the user's own (another user
    owns it, or others may write to it), cannot be written (no permission, a read-only or full
    disk, a file where the folder should be), or holds a module nedyn did not write whole (planted,
    damaged, a link).  The message names the folder or file and the rule; the kernels are generated
    again (into a private temporary folder when the cache cannot be used), so the results are the same.
    """


class DataFileError(ValueError):
    """A data file (CSV log, table) is malformed; the message gives file, line and column."""


class OutputExistsError(FileExistsError):
    """An output file exists and ``force`` was not given."""


def excerpt(text: str, limit: int = 60) -> str:
    """``repr(text)``, or for a longer text its first ``limit`` characters quoted and how long it is.

    Messages quote what they refuse, but never a whole file: a 4 MB line read by mistake (``@/etc/passwd``,
    a binary file) becomes ``'root:x:0:0:...' (4,194,304 characters)``, still one short line."""
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}... ({len(text):,} characters)"
