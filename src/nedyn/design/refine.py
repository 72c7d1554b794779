"""Bounded local refinement of the envelope's worst values, from every kept candidate at once.

The worst load of a joint sits on the boundary of the sampling box (the largest acceleration,
often the largest speed), where quasi-random samples come close but never land.  From each
candidate a projected quasi-Newton ascent (BFGS on the coordinates no bound stops, a
backtracking line search) climbs its quantity inside the box, in coordinates scaled to the unit
cube.  Every candidate climbs in the same batch of states, so one batched call of the loads
serves them all; a climb from a candidate depends on that candidate alone.

The gradient comes from one function, :func:`gradient` (central differences now): analytic
derivatives of the joint loads can replace it without touching the search.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nedyn.design.envelope_search import sample_values

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from nedyn.design.envelope_search import EnvelopeTask

STEP = 1e-6            # central-difference step, in units of each coordinate's range
LONGEST_STEP = 0.5     # the longest step in any coordinate, in units of its range
SMALLEST_STEP = 1e-6   # a climb ends when its step is cut below this fraction of the quasi-Newton step
MAX_ITERATIONS = 300
TOLERANCE = 1e-10      # a climb ends when a step raises the value by less than this, relatively


def evaluate(task: EnvelopeTask, states: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(5, n, m)``: every quantity of every joint at ``states`` (m, 3n) (:func:`.chunks.sample_values`)."""
    n = task.robot.n
    return sample_values(task.robot, states[:, :n], states[:, n:2 * n], states[:, 2 * n:], task.offset, task.f_ext,
                         task.f_ext_axes)


def gradient(task: EnvelopeTask, states: NDArray[np.float64], quantity: NDArray[np.int64],
             joint: NDArray[np.int64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Values (m,) and gradients (m, 3n) of quantity ``quantity[i]`` of joint ``joint[i]`` at ``states[i]``.

    Central differences over the coordinates the box lets vary (step ``STEP`` times each range),
    every state and probe in one batch; the gradient is zero along a coordinate of zero range.
    """
    free = np.flatnonzero(task.width > 0)
    m, d = states.shape[0], free.size
    h = STEP * task.width[free]
    probes = np.repeat(states[:, None, :], 2 * d + 1, axis=1)
    steps = np.arange(d)
    probes[:, 1 + steps, free] += h
    probes[:, 1 + d + steps, free] -= h
    values = evaluate(task, probes.reshape(-1, states.shape[1])).reshape(-1, task.robot.n, m, 2 * d + 1)
    picked = values[quantity, joint, np.arange(m)]
    grad = np.zeros(states.shape)
    grad[:, free] = (picked[:, 1:d + 1] - picked[:, d + 1:]) / (2.0 * h)
    return picked[:, 0], grad


def _free(z, gz):
    """(m, d) True where a coordinate may move: not at a bound that the gradient pushes it out of."""
    return ~(((z <= 0.0) & (gz < 0.0)) | ((z >= 1.0) & (gz > 0.0)))


def _bfgs_update(h, s, y, first):
    """The BFGS update of inverse-Hessian approximations h (m, d, d) of -f by steps s and gradient changes y
    (of -f), each (m, d); left as it is where the curvature s.y is not positive.  Where ``first``, h is
    first scaled to the curvature seen, (s.y / y.y) I (Nocedal and Wright, eq. 6.20)."""
    sy = np.einsum("md,md->m", s, y)
    ok = sy > 1e-12 * np.linalg.norm(s, axis=1) * np.linalg.norm(y, axis=1)
    yy = np.einsum("md,md->m", y, y)
    scale = first & ok
    h[scale] = (sy[scale] / yy[scale])[:, None, None] * np.eye(h.shape[1])
    rho = np.where(ok, 1.0 / np.where(ok, sy, 1.0), 0.0)
    hy = np.einsum("mij,mj->mi", h, y)
    yhy = np.einsum("mi,mi->m", y, hy)
    h += ((1.0 + rho * yhy) * rho)[:, None, None] * np.einsum("mi,mj->mij", s, s)
    h -= rho[:, None, None] * (np.einsum("mi,mj->mij", hy, s) + np.einsum("mi,mj->mij", s, hy))


def climb(task: EnvelopeTask, starts: NDArray[np.float64], quantity: NDArray[np.int64], joint: NDArray[np.int64]
          ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(values (m,), states (m, 3n))``: a projected quasi-Newton ascent of quantity[i], joint[i] from starts[i].

    In the unit cube of the free coordinates: the direction is H g on the coordinates a bound does
    not stop (H the BFGS approximation of the inverse of minus the Hessian), the step the longest
    of 1, 1/4, 1/16, ... that raises the value (Armijo), never longer than ``LONGEST_STEP`` in any
    coordinate.  Each value is at least the start's: a step is taken only when it raises the value.
    """
    free = task.width > 0
    x = np.array(starts, dtype=float)
    f, g = gradient(task, x, quantity, joint)
    m, d = x.shape[0], int(free.sum())
    if d == 0 or m == 0:
        return f, x
    lower, width = task.lower[free], task.width[free]
    z = np.clip((x[:, free] - lower) / width, 0.0, 1.0)
    gz = g[:, free] * width
    h = np.broadcast_to(np.eye(d), (m, d, d)).copy()
    step, fresh = np.ones(m), np.ones(m, dtype=bool)
    for _ in range(MAX_ITERATIONS):
        active = np.flatnonzero(step >= SMALLEST_STEP)
        if active.size == 0:
            break
        za, ga = z[active], gz[active]
        mask = _free(za, ga)
        direction = np.einsum("mij,mj->mi", h[active] * (mask[:, :, None] & mask[:, None, :]), np.where(mask, ga, 0.0))
        rise = np.einsum("mi,mi->m", direction, ga)
        direction[rise <= 0] = np.where(mask, ga, 0.0)[rise <= 0]      # not an ascent direction: the gradient
        longest = np.abs(direction).max(axis=1, initial=0.0)
        scale = step[active] * np.minimum(1.0, LONGEST_STEP / np.where(longest > 0, longest, 1.0))
        z_try = np.clip(za + scale[:, None] * direction, 0.0, 1.0)
        x_try = x[active].copy()
        x_try[:, free] = lower + z_try * width
        f_try, g_try = gradient(task, x_try, quantity[active], joint[active])
        up = (f_try > f[active] + 1e-4 * np.einsum("mi,mi->m", z_try - za, ga)) & (f_try > f[active])
        done = (longest <= 0) | (up & (f_try - f[active] <= TOLERANCE * np.abs(f[active])))
        better = active[up]
        g_new = g_try[up][:, free] * width
        moved = z_try[up] - za[up]
        hb = h[better]
        _bfgs_update(hb, moved, np.where(moved != 0.0, ga[up] - g_new, 0.0), fresh[better])
        h[better] = hb
        fresh[better] = False
        z[better], x[better], f[better], gz[better] = z_try[up], x_try[up], f_try[up], g_new
        step[better] = 1.0
        step[active[~up]] *= 0.25
        step[active[done]] = 0.0
    return f, x
