"""Prepared calls (nedyn.prepare) on a generic and a specialised UR5 beside Pinocchio, in one process.

Run: python benchmarks/bench_prepared.py  (writes benchmarks/results/prepared.json)
Targets (issue 25): specialised <= 0.7x rnea (inverse dynamics), <= 0.8x crba, <= 0.6x aba, <= 0.9x rnea
(joint loads, tau and every joint wrench); generic inverse dynamics <= 1.0x rnea.  The UR5's URDF
friction is set to zero so both libraries compute the same thing.  Each ratio is the median over 7
rounds of the two timings taken back to back (so a loaded machine slows both alike), in CPU time
of the process (time spent waiting for a core left out).
"""

import statistics
import time
import timeit

import numpy as np
import pinocchio as pin
from common import FIGURES, record, ur5_pair
from results import write_results

import nedyn

N = 20000
ROUNDS = 7
TARGETS = {("specialised", "inverse_dynamics"): 0.7, ("specialised", "mass_matrix"): 0.8,
           ("specialised", "forward_dynamics"): 0.6, ("specialised", "joint_loads"): 0.9,
           ("generic", "inverse_dynamics"): 1.0}


def paired(ours, theirs, number=N, rounds=ROUNDS):
    """(median ratio, median seconds per call of ours, of theirs) over ``rounds`` back-to-back timings."""
    ours(), theirs()
    ratios, mine, other = [], [], []
    for _ in range(rounds):
        a = timeit.timeit(ours, number=number, timer=time.process_time) / number
        b = timeit.timeit(theirs, number=number, timer=time.process_time) / number
        ratios.append(a / b)
        mine.append(a)
        other.append(b)
    return statistics.median(ratios), statistics.median(mine), statistics.median(other)


def main():
    robot, model, data, q, qd, qdd = ur5_pair()
    tau, mass, wrench = np.empty(robot.n), np.empty((robot.n, robot.n)), np.empty((robot.n, 6))
    print(f"prepared calls (UR5, {robot.n} joints; median ratio of {ROUNDS} rounds x {N} calls, out= given)")
    for kind, arm in (("generic", nedyn.prepare(robot)), ("specialised", nedyn.prepare(nedyn.specialize(robot)))):
        # both libraries agree before they are timed
        np.testing.assert_allclose(arm.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, q, qd, qdd),
                                   rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(arm.forward_dynamics(q, qd, qdd), pin.aba(model, data, q, qd, qdd),
                                   rtol=1e-8, atol=1e-8)
        rows = {
            "inverse_dynamics": ("rnea", lambda a=arm: a.inverse_dynamics(q, qd, qdd, tau),
                                 lambda: pin.rnea(model, data, q, qd, qdd)),
            "mass_matrix": ("crba", lambda a=arm: a.mass_matrix(q, mass), lambda: pin.crba(model, data, q)),
            "forward_dynamics": ("aba", lambda a=arm: a.forward_dynamics(q, qd, qdd, tau),
                                 lambda: pin.aba(model, data, q, qd, qdd)),
            "joint_loads": ("rnea", lambda a=arm: a.joint_loads(q, qd, qdd, (tau, wrench)),
                            lambda: pin.rnea(model, data, q, qd, qdd)),
        }
        for name, (theirs_name, ours, theirs) in rows.items():
            ratio, mine, other = paired(ours, theirs)
            target = TARGETS.get((kind, name))
            verdict = "" if target is None else ("  ok" if ratio <= target else f"  MISSED (target <= {target}x)")
            print(f"  {kind:<12} {name:<17} {mine * 1e6:7.3f} us   {theirs_name:<5} {other * 1e6:7.3f} us   "
                  f"ratio {ratio:5.2f}x{verdict}")
            record(f"{kind} {name} vs {theirs_name}", nedyn=mine, other=other, ratio=ratio, range=None,
                   target=target)
    print(f"wrote {write_results('prepared', FIGURES)}")


if __name__ == "__main__":
    main()
