"""Exception types shared by every part of nedyn."""


class ModelError(ValueError):
    """A robot model (or the file it came from) breaks a rule.

    The message names the body, joint or file and the rule, for example
    ``"joint 'elbow': axis has zero length"``.  Being a ``ValueError``, it is
    caught by code that handles bad input in general.
    """
