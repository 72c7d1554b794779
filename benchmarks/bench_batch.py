"""Batches of 100,000 UR5 samples beside Pinocchio's own parallel API, at one and at two threads.

Run: python benchmarks/bench_batch.py
Anchors: pinocchio.rneaInParallel / abaInParallel over a ModelPool with the same thread count;
Pinocchio has no parallel CRBA, so the mass matrix is compared with a Python loop over crba.
Targets (issue "Ready in seconds"), per sample: inverse_dynamics <= 0.2x rneaInParallel,
forward_dynamics <= 0.5x abaInParallel, mass_matrix <= 0.5x a loop over crba, joint_loads
<= 2x inverse_dynamics.  Medians of 5 runs, with the ratio's range over the runs.  On a 2-core
machine the two-thread figures need both cores free.
"""

import numpy as np
import pinocchio as pin
from common import FIGURES, ratio_row, spread, ur5_pair
from results import write_results

import nedyn

SAMPLES = 100_000


def main():
    robot, model, data, q, qd, qdd = ur5_pair(SAMPLES)
    # Pinocchio takes (nv, N) Fortran-ordered arrays: the transposes of ours, no copy
    Q, V, A = q.T, qd.T, qdd.T
    out = np.zeros((robot.n, SAMPLES), order="F")
    pool = pin.ModelPool(model, 2)
    nedyn.inverse_dynamics(robot, q[:600], qd[:600], qdd[:600])        # compile (or load the cache)
    nedyn.forward_dynamics(robot, q[:600], qd[:600], qdd[:600])
    nedyn.joint_loads(robot, q[:600], qd[:600], qdd[:600])
    nedyn.mass_matrix(robot, q[:600])
    pin.rneaInParallel(1, pool, Q, V, A, out)
    np.testing.assert_allclose(nedyn.inverse_dynamics(robot, q, qd, qdd), out.T, rtol=1e-9, atol=1e-9)
    print(f"batches of {SAMPLES} samples, UR5 (per sample; medians of 5 runs)")
    for threads in (1, 2):
        nedyn.set_num_threads(threads)
        label = f"{threads} thread{'s' if threads > 1 else ''}"
        print(f"-- {label}")
        ours_id = spread(lambda: nedyn.inverse_dynamics(robot, q, qd, qdd), 1, 5)
        pin_id = spread(lambda threads=threads: pin.rneaInParallel(threads, pool, Q, V, A, out), 1, 5)
        ratio_row(f"inverse_dynamics vs rneaInParallel, {label}", tuple(t / SAMPLES for t in ours_id),
                  tuple(t / SAMPLES for t in pin_id), 0.2)
        pin_fd = spread(lambda threads=threads: pin.abaInParallel(threads, pool, Q, V, A, out), 1, 5)
        ratio_row(f"forward_dynamics vs abaInParallel, {label}",
                  tuple(t / SAMPLES for t in spread(lambda: nedyn.forward_dynamics(robot, q, qd, qdd), 1, 5)),
                  tuple(t / SAMPLES for t in pin_fd), 0.5)
        ratio_row(f"mass_matrix vs a Python loop over crba, {label}",
                  tuple(t / SAMPLES for t in spread(lambda: nedyn.mass_matrix(robot, q), 1, 5)),
                  tuple(t / 20000 for t in spread(lambda: [pin.crba(model, data, x) for x in q[:20000]], 1, 3)),
                  0.5)
        ratio_row(f"joint_loads vs inverse_dynamics (both nedyn), {label}",
                  tuple(t / SAMPLES for t in spread(lambda: nedyn.joint_loads(robot, q, qd, qdd), 1, 5)),
                  tuple(t / SAMPLES for t in ours_id), 2.0)
    write_results("batch", FIGURES)


if __name__ == "__main__":
    main()
