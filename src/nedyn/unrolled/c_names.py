"""The names of the generated C (light: the command line's parser reads them without loading the kernels)."""

from __future__ import annotations

from nedyn.literals import is_c_identifier

LANGUAGES = ("c",)
FUNCTIONS = ("inverse_dynamics", "joint_loads", "mass_matrix", "gravity_torques", "nonlinear_effects",
             "forward_dynamics")


def check_prefix(prefix: str) -> str:
    """``prefix`` when it is a C identifier that is not a keyword; ValueError otherwise."""
    if not is_c_identifier(prefix):
        raise ValueError(f"prefix: expected a C identifier (letters, digits and _, not starting with a digit, "
                         f"not a C keyword), got {prefix!r}")
    return prefix
