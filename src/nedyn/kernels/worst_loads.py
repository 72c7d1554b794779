"""The workspace envelope's reduction: per joint, the K worst bearing loads and torques of a batch.

Done where the joint wrenches are computed, so that nothing per sample leaves the kernel.  Three
pieces, each written once:

- :func:`worst_values`, the per-sample step: a joint's wrench and torque turned into the
  envelope's quantities (:data:`QUANTITIES`), which the code generator traces too
  (:func:`nedyn.unrolled.tracing.worst_loads`);
- :func:`enters` and :func:`enter_best`, the rule of the K best: a value enters when it exceeds the last one kept,
  and an equal value goes after those kept, so ties go to the lower sample index (samples arrive
  in order within a chunk); the generated block's ``reduce_worst`` (:mod:`nedyn.unrolled.blocks`)
  keeps its values by it as well;
- :func:`worst_lanes_block`, the generic batch entry: the eight-lane pass of
  :mod:`nedyn.kernels.rne_lanes`, then every lane's values into the K best.

:data:`WORST` declares the entry's arguments, as a :class:`~nedyn.kernels.spec.KernelSpec` does
for the other kernels: the generated block (``worst_block``) and the dynamics entry
(:func:`nedyn.dynamics.worst_loads.worst_bearing_loads`) read them from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from numba import njit

from nedyn.kernels.common import HELPER, INLINE, JIT, NONFINITE, OK, PRISMATIC, joint_kind, n_bodies
from nedyn.kernels.rne import STATES, TORQUE_OVERFLOW
from nedyn.kernels.rne_lanes import LANES, NM, TAU, F, bad_lane, lane_vector, lanes_pass, lanes_workspace
from nedyn.kernels.vec3 import mv

#: the envelope's quantities, in the order of the reduction's first axis: the torque along the axis (the
#: gear's output torque), axial and radial force, tilting moment about the bearing centre, and the drive
#: torque tau (friction and armature in)
QUANTITIES = ("torque", "axial", "radial", "tilting", "drive_torque")


@njit(**HELPER)
def bearing_split(basis, prismatic, d, fk, nk):
    """(|torque|, |axial|, radial, tilting) of a joint wrench (joint frame) in the joint's basis rows (u, v, a),
    the moment taken about the bearing centre ``d`` along the axis: n - d (a x f)."""
    fu, fv, fa = mv(basis, fk)
    mu, mv_, ma = mv(basis, nk)
    mu, mv_ = mu + d * fv, mv_ - d * fu
    return abs(fa if prismatic else ma), abs(fa), math.sqrt(fu * fu + fv * fv), math.sqrt(mu * mu + mv_ * mv_)


@njit(**HELPER)
def worst_values(basis, prismatic, d, fk, nk, tau):
    """One joint's :data:`QUANTITIES` at one sample: the bearing split of its wrench (``fk``, ``nk`` in its
    frame) and |tau| (the drive torque, with the joint's friction and armature)."""
    t, a, r, m = bearing_split(basis, prismatic, d, fk, nk)
    return t, a, r, m, abs(tau)


@njit(**INLINE)
def enters(value, last_kept):
    """The rule of the K best: a value enters when it exceeds the last one kept, so of equal values the one
    kept first (the earlier sample) stays.  Tested before :func:`enter_best` is called, on scalars: the call
    passes arrays, which costs more than the test, and most values do not enter."""
    return value > last_kept


@njit(**HELPER)
def enter_best(best, where, quantity, i, value, sample):
    """``value`` of ``sample``, which :func:`enters`, into the descending list best[quantity, i, :] (and
    where[...]); an equal value goes after the ones already kept (the earlier sample first)."""
    p = best.shape[2] - 1
    while p > 0 and value > best[quantity, i, p - 1]:
        best[quantity, i, p] = best[quantity, i, p - 1]
        where[quantity, i, p] = where[quantity, i, p - 1]
        p -= 1
    best[quantity, i, p] = value
    where[quantity, i, p] = sample


@njit(**JIT)
def worst_lanes_block(model, q, qd, qdd, bases, offset, best, where, start, stop):
    """The K largest |torque|, |axial|, radial, tilting and |drive torque| of every joint over samples
    start..stop-1 into best (5, n, K), descending, and their samples into where (5, n, K); ``bases``
    (n, 3, 3) holds each joint's rows (u, v, a), ``offset`` (n,) its bearing centre along a (m).  The
    drive torque is tau, the torque is the wrench's component along the axis (tau without the joint's
    friction and armature).  Returns (status, first bad sample)."""
    n = n_bodies(model)
    ws = lanes_workspace(model)
    last = best.shape[2] - 1
    floor = best[:, :, last].copy()      # the last value kept per list, read without touching the lists
    for first in range(start, stop, LANES):
        lanes_pass(model, q, qd, qdd, first, stop, ws)
        bad = bad_lane(ws, n, first, stop)
        if bad >= 0:
            return NONFINITE, bad
        for i in range(n):
            basis = ((bases[i, 0, 0], bases[i, 0, 1], bases[i, 0, 2]), (bases[i, 1, 0], bases[i, 1, 1], bases[i, 1, 2]),
                     (bases[i, 2, 0], bases[i, 2, 1], bases[i, 2, 2]))
            prismatic = joint_kind(model, i) == PRISMATIC
            for lane in range(min(LANES, stop - first)):
                values = worst_values(basis, prismatic, offset[i], lane_vector(ws, F, i + 1, lane),
                                      lane_vector(ws, NM, i + 1, lane), ws[i + 1, TAU, lane])
                for quantity in range(len(QUANTITIES)):
                    if enters(values[quantity], floor[quantity, i]):
                        enter_best(best, where, quantity, i, values[quantity], first + lane)
                        floor[quantity, i] = best[quantity, i, last]
    return OK, 0


@dataclass(frozen=True)
class ReductionSpec:
    """The arguments of a reduction's batch entry, ``block(model, *states, *uniform, *kept, start, stop)
    -> (status, sample)``: it updates the ``kept`` arrays (values, then sample indices, each
    ``(len(quantities), n, K)``) with samples start..stop-1.

    Attributes
    ----------
    block : numba dispatcher
        The generic batch entry, run in chunks by :mod:`nedyn.kernels.runner`.
    states : tuple of str
        The per-sample inputs, ``(count, n)`` each.
    uniform : tuple of str
        The inputs the same for every sample of the batch.
    kept : tuple of str
        The arrays the block keeps its K best in: values, then sample indices.
    quantities : tuple of str
        The names along the kept arrays' first axis.
    overflow : str
        The message when a result comes out non-finite from finite inputs.
    program : str
        The generated program's name.
    summary : str
        What the program computes, for the generated code's docstrings.
    """

    block: Any
    states: tuple[str, ...]
    uniform: tuple[str, ...]
    kept: tuple[str, ...]
    quantities: tuple[str, ...]
    overflow: str
    program: str
    summary: str

    @property
    def entry(self) -> str:
        """The entry's stem, ``worst`` of ``worst_lanes_block`` (the generated one is ``worst_block``)."""
        return str(getattr(self.block, "py_func", self.block).__name__).removesuffix("_lanes_block")

    @property
    def parameters(self) -> tuple[str, ...]:
        """The block's parameter names, in order."""
        return ("model",) + self.states + self.uniform + self.kept + ("start", "stop")


WORST = ReductionSpec(worst_lanes_block, STATES, ("bases", "offset"), ("best", "where"), QUANTITIES, TORQUE_OVERFLOW,
                      program="worst_loads", summary="per joint |torque|, |axial|, radial, tilting of the joint "
                                                     "wrench, |drive torque|")
