"""Mass matrix, Coriolis matrix and forward dynamics speed beside Pinocchio, UR5 URDF, one run; prints ratios.

Run: python benchmarks/bench_dynamics.py
Targets (issue "Dynamics terms, forward dynamics, simulation"): single call mass_matrix <= 1.5x
pinocchio.crba, forward_dynamics <= 1.5x pinocchio.aba, coriolis_matrix <= 3x
pinocchio.computeCoriolisMatrix; forward dynamics of 100,000 samples <= 0.2x a Python loop
over pinocchio.aba.  The UR5's URDF friction is set to zero so both libraries compute the same thing.
"""

import time

import numpy as np
import pinocchio as pin

import nedyn
from common import per_call, row, ur5_path

SAMPLES = 100_000


def timeit_once(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main():
    robot = nedyn.from_urdf(ur5_path()).with_joint_params(viscous=0.0, coulomb=0.0)
    model = pin.buildModelFromUrdf(ur5_path())
    data = model.createData()
    rng = np.random.default_rng(0)
    q, qd, tau = (rng.uniform(-np.pi, np.pi, (SAMPLES, robot.n)) for _ in range(3))
    # compile (or load the cache) and check both libraries agree before timing them
    np.testing.assert_allclose(nedyn.forward_dynamics(robot, q[0], qd[0], tau[0]),
                               pin.aba(model, data, q[0], qd[0], tau[0]), rtol=1e-8, atol=1e-8)
    nedyn.forward_dynamics(robot, q[:10], qd[:10], tau[:10])
    nedyn.mass_matrix(robot, q[:2])
    nedyn.coriolis_matrix(robot, q[:2], qd[:2])
    print(f"UR5, {robot.n} joints; batch of {SAMPLES} samples")
    q0, qd0, tau0 = q[0].copy(), qd[0].copy(), tau[0].copy()
    row("mass matrix, one call (crba)", per_call(lambda: nedyn.mass_matrix(robot, q0), number=20000),
        per_call(lambda: pin.crba(model, data, q0), number=20000), 1.5)
    row("forward dynamics, one call (aba)",
        per_call(lambda: nedyn.forward_dynamics(robot, q0, qd0, tau0), number=20000),
        per_call(lambda: pin.aba(model, data, q0, qd0, tau0), number=20000), 1.5)
    row("Coriolis matrix, one call", per_call(lambda: nedyn.coriolis_matrix(robot, q0, qd0), number=20000),
        per_call(lambda: pin.computeCoriolisMatrix(model, data, q0, qd0), number=20000), 3.0)

    def loop_pin():
        for k in range(SAMPLES):
            pin.aba(model, data, q[k], qd[k], tau[k])

    t_loop = min(timeit_once(loop_pin) for _ in range(3))
    t_batch = min(timeit_once(lambda: nedyn.forward_dynamics(robot, q, qd, tau)) for _ in range(5))
    row(f"forward dynamics, {SAMPLES} samples (per sample)", t_batch / SAMPLES, t_loop / SAMPLES, 0.2)
    t_mm = min(timeit_once(lambda: nedyn.mass_matrix(robot, q)) for _ in range(3))

    def loop_crba():
        for k in range(SAMPLES):
            pin.crba(model, data, q[k])

    row(f"mass matrix, {SAMPLES} samples (per sample)", t_mm / SAMPLES, min(timeit_once(loop_crba)
                                                                           for _ in range(3)) / SAMPLES)


if __name__ == "__main__":
    main()
