"""Single calls beside Pinocchio's, small calls in every input form, and a computed-torque step (UR5).

Run: python benchmarks/bench_core.py
Targets (issue "Ready in seconds"): inverse_dynamics <= 1.2x pinocchio.rnea, mass_matrix <= 1.2x
crba, forward_dynamics <= 1.2x aba, coriolis_matrix <= 1.5x computeCoriolisMatrix, joint_loads
<= 2x rnea; any other single-sample input form <= 3 us above the plain float64 vector; a
ComputedTorque controller step <= 8 us.  The UR5's URDF friction is set to zero so both libraries
compute the same thing.  Medians of 7 runs, with the range of the ratio over the runs.
"""

import numpy as np
import pinocchio as pin
from common import FIGURES, ratio_row, spread, ur5_pair, value
from results import write_results

import nedyn

N = 20000


def single_calls(robot, model, data, q, qd, qdd):
    print(f"single calls (UR5, {robot.n} joints; medians of 7 x {N} calls)")
    pin_rnea = spread(lambda: pin.rnea(model, data, q, qd, qdd), N)
    ratio_row("inverse_dynamics vs rnea", spread(lambda: nedyn.inverse_dynamics(robot, q, qd, qdd), N),
              pin_rnea, 1.2)
    ratio_row("mass_matrix vs crba", spread(lambda: nedyn.mass_matrix(robot, q), N),
              spread(lambda: pin.crba(model, data, q), N), 1.2)
    ratio_row("forward_dynamics vs aba", spread(lambda: nedyn.forward_dynamics(robot, q, qd, qdd), N),
              spread(lambda: pin.aba(model, data, q, qd, qdd), N), 1.2)
    ratio_row("coriolis_matrix vs computeCoriolisMatrix", spread(lambda: nedyn.coriolis_matrix(robot, q, qd), N),
              spread(lambda: pin.computeCoriolisMatrix(model, data, q, qd), N), 1.5)
    ratio_row("joint_loads (tau and every joint wrench) vs rnea",
              spread(lambda: nedyn.joint_loads(robot, q, qd, qdd), N), pin_rnea, 2.0)


def small_calls(robot, q, qd, qdd):
    print("small calls: extra time over the plain float64 vector (inverse_dynamics, us; target <= 3)")
    base = spread(lambda: nedyn.inverse_dynamics(robot, q, qd, qdd), N)[0]
    strided = np.zeros(2 * robot.n)
    strided[::2] = q
    forms = {"list": (list(q), list(qd), list(qdd)), "tuple": (tuple(q), tuple(qd), tuple(qdd)),
             "ints": ([0, 1, 0, 1, 0, 1], [0] * 6, [1] * 6),
             "float32": tuple(x.astype(np.float32) for x in (q, qd, qdd)),
             "non-contiguous": (strided[::2], qd, qdd), "Fortran (1, n)": (np.asfortranarray(q[None]), qd, qdd),
             "(1, n) batch": (q[None], qd[None], qdd[None])}
    for name, (a, b, c) in forms.items():
        extra = value(f"inverse_dynamics, one sample as {name}: time over the float64 vector",
                      spread(lambda a=a, b=b, c=c: nedyn.inverse_dynamics(robot, a, b, c), N // 4)[0] - base, "s", 3e-6)
        verdict = "ok" if extra <= 3e-6 else "MISSED (target <= 3 us)"
        print(f"  {name:<16} +{extra * 1e6:6.2f} us  {verdict}")
    loads_base = spread(lambda: nedyn.mass_matrix(robot, q), N)[0]
    extra = value("mass_matrix, one sample as list: time over the float64 vector",
                  spread(lambda: nedyn.mass_matrix(robot, list(q)), N // 4)[0] - loads_base, "s", 3e-6)
    print(f"  mass_matrix list +{extra * 1e6:6.2f} us  {'ok' if extra <= 3e-6 else 'MISSED (target <= 3 us)'}")


def controller_step(robot, q, qd):
    ctrl = nedyn.ComputedTorque(robot, kp=100.0, kd=20.0)
    ref = (q + 0.01, qd, np.zeros(robot.n))
    median = value("ComputedTorque step (PD law + inverse dynamics)", spread(lambda: ctrl(0.0, q, qd, ref), N)[0],
                   "s", 8e-6)
    verdict = "ok" if median <= 8e-6 else "MISSED (target <= 8 us)"
    print(f"ComputedTorque step (PD law + inverse dynamics)    {median * 1e6:6.2f} us  {verdict}")


def main():
    robot, model, data, q, qd, qdd = ur5_pair()
    # compile (or load the cache) and check both libraries agree before timing them
    np.testing.assert_allclose(nedyn.inverse_dynamics(robot, q, qd, qdd), pin.rnea(model, data, q, qd, qdd),
                               rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(nedyn.forward_dynamics(robot, q, qd, qdd), pin.aba(model, data, q, qd, qdd),
                               rtol=1e-8, atol=1e-8)
    single_calls(robot, model, data, q, qd, qdd)
    small_calls(robot, q, qd, qdd)
    controller_step(robot, q, qd)
    write_results("core", FIGURES)


if __name__ == "__main__":
    main()
