"""What leaves nedyn as code: the robot's own kernels, generated from its model, as C for a controller.

:func:`codegen` returns the files' text; ``nedyn codegen ROBOT --lang c --out DIR`` writes them
(:mod:`nedyn.cli.codegen`).  The programs are the ones :func:`nedyn.specialize` runs in numba
(docs/architecture.md, "Generated kernels"); :mod:`nedyn.unrolled.c` prints them as C99.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from nedyn.unrolled.c_names import FUNCTIONS, LANGUAGES

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

__all__ = ["FUNCTIONS", "LANGUAGES", "codegen"]


def codegen(robot: Robot, language: str = "c", prefix: str | None = None, functions: Sequence[str] | str | None = None,
            snap: float = 1e-12) -> dict[str, str]:
    """Source files of the robot's dynamics, generated from its model: {file name: text}.

    Parameters
    ----------
    robot : nedyn.Robot
        A numeric robot; friction, armature and payloads are part of it (``with_payload`` first).
    language : {"c"}
        C99: ``NAME.h`` and ``NAME.c``, no allocation, fixed sizes, only ``<math.h>``; the
        header declares ``NAME_DOF`` and, with ``extern "C"``, links from C++.
    prefix : str, optional
        ``NAME``, a C identifier; default the robot's name made one (``ur5``).
    functions : sequence of str, optional
        Some of ``inverse_dynamics``, ``joint_loads``, ``mass_matrix``, ``gravity_torques``,
        ``nonlinear_effects``, ``forward_dynamics`` (default all), each ``NAME_<function>``::

            void NAME_inverse_dynamics(const double *q, const double *qd, const double *qdd, double *tau);
            void NAME_joint_loads(const double *q, const double *qd, const double *qdd, double *tau,
                                  double *force, double *moment);   /* n x 3 each, world axes */
            void NAME_mass_matrix(const double *q, double *M);     /* n x n, row-major */
            void NAME_gravity_torques(const double *q, double *g);
            void NAME_nonlinear_effects(const double *q, const double *qd, double *h);
            void NAME_forward_dynamics(const double *q, const double *qd, const double *tau, double *qdd);

        SI units (rad, m, s, N, N m), the model's joint order, vectors in world axes; ``force``
        and ``moment`` are what :func:`nedyn.joint_loads` gives in world axes.
    snap : float
        The snap tolerance of :func:`nedyn.specialize`.

    Returns
    -------
    dict of str to str
    """
    # the tracer loads the kernels (numba): not at import
    from nedyn.unrolled.c import c_sources
    from nedyn.unrolled.generated import check_snap

    if language not in LANGUAGES:
        raise ValueError(f"language: expected one of {', '.join(LANGUAGES)}, got {language!r}")
    return c_sources(robot, prefix, [functions] if isinstance(functions, str) else functions, check_snap(snap))
