"""Derivatives and the Christoffel C beside Pinocchio's (UR5): single calls, batches, and the first compile.

Run: python benchmarks/bench_derivatives.py [--samples 100000] [--repeat 3] [--skip-compile]
Targets (issue 19), ratios measured in the same run: single calls inverse_dynamics_derivatives <= 1.5x
computeRNEADerivatives, forward_dynamics_derivatives <= 1.5x computeABADerivatives, coriolis_matrix
<= 1.5x computeCoriolisMatrix; batches of 10^5 samples at one thread <= 0.5x a Python loop over the same
Pinocchio call; each entry's first call on an empty kernel cache <= 2x the first inverse_dynamics
call, in fresh processes (CPU seconds, so that other processes on the machine count less).
joint_loads_derivatives has no Pinocchio counterpart: its rows compare it with computeRNEADerivatives
for scale.  Friction set to zero so both libraries compute the same thing.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin
from common import FIGURES, ratio_row, spread, ur5_pair, ur5_path, value
from results import write_results

import nedyn

N = 5000

# One child process per entry: CPU and wall seconds of its first call on an empty cache.
CHILD = r"""
import json, sys, time
import numpy as np
import nedyn
robot = nedyn.from_urdf(sys.argv[2])
x = np.full(robot.n, 0.3)
call = {"inverse_dynamics": lambda: nedyn.inverse_dynamics(robot, x, x, x),
        "inverse_dynamics_derivatives": lambda: nedyn.inverse_dynamics_derivatives(robot, x, x, x),
        "forward_dynamics_derivatives": lambda: nedyn.forward_dynamics_derivatives(robot, x, x, x),
        "coriolis_matrix": lambda: nedyn.coriolis_matrix(robot, x, x),
        "joint_loads_derivatives": lambda: nedyn.joint_loads_derivatives(robot, x, x, x),
        "payload_sensitivity": lambda: nedyn.payload_sensitivity(robot, x, x, x)}[sys.argv[1]]
import numba  # noqa: F401  (numba's own start-up is not the kernel's compile)
import nedyn.dynamics.derivatives, nedyn.dynamics.sensitivity  # noqa: F401,E401
cpu, wall = time.process_time(), time.perf_counter()
call()
print(json.dumps({"cpu": time.process_time() - cpu, "wall": time.perf_counter() - wall}))
"""
ENTRIES = ("inverse_dynamics", "inverse_dynamics_derivatives", "forward_dynamics_derivatives", "coriolis_matrix",
           "joint_loads_derivatives", "payload_sensitivity")


def single_calls(robot, model, data, q, qd, qdd, tau):
    print(f"single calls (UR5, {robot.n} joints; medians of 7 x {N} calls)")
    rnea_deriv = spread(lambda: pin.computeRNEADerivatives(model, data, q, qd, qdd), N)
    ratio_row("inverse_dynamics_derivatives vs computeRNEADerivatives",
              spread(lambda: nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd), N), rnea_deriv, 1.5)
    ratio_row("forward_dynamics_derivatives vs computeABADerivatives",
              spread(lambda: nedyn.forward_dynamics_derivatives(robot, q, qd, tau), N),
              spread(lambda: pin.computeABADerivatives(model, data, q, qd, tau), N), 1.5)
    ratio_row("coriolis_matrix vs computeCoriolisMatrix", spread(lambda: nedyn.coriolis_matrix(robot, q, qd), N),
              spread(lambda: pin.computeCoriolisMatrix(model, data, q, qd), N), 1.5)
    ratio_row("joint_loads_derivatives vs computeRNEADerivatives",
              spread(lambda: nedyn.joint_loads_derivatives(robot, q, qd, qdd), N), rnea_deriv)


def _loop(function, model, data, *states):
    def run():
        for sample in zip(*states, strict=True):
            function(model, data, *sample)
    return run


def batches(robot, model, data, samples, repeat):
    nedyn.set_num_threads(1)
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, (samples, robot.n)) for _ in range(3))
    tau = nedyn.inverse_dynamics(robot, q, qd, qdd)
    print(f"batches of {samples} samples at one thread, UR5 (per sample; medians of {repeat} runs)")
    rows = [("inverse_dynamics_derivatives vs a loop of computeRNEADerivatives",
             lambda: nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd),
             _loop(pin.computeRNEADerivatives, model, data, q, qd, qdd), 0.5),
            ("forward_dynamics_derivatives vs a loop of computeABADerivatives",
             lambda: nedyn.forward_dynamics_derivatives(robot, q, qd, tau),
             _loop(pin.computeABADerivatives, model, data, q, qd, tau), 0.5),
            ("coriolis_matrix vs a loop of computeCoriolisMatrix", lambda: nedyn.coriolis_matrix(robot, q, qd),
             _loop(pin.computeCoriolisMatrix, model, data, q, qd), 0.5),
            ("joint_loads_derivatives vs a loop of computeRNEADerivatives",
             lambda: nedyn.joint_loads_derivatives(robot, q, qd, qdd),
             _loop(pin.computeRNEADerivatives, model, data, q, qd, qdd), None)]
    for name, ours, theirs, target in rows:
        ours_s, theirs_s = spread(ours, 1, repeat), spread(theirs, 1, repeat)
        ratio_row(f"{name}, per sample", tuple(t / samples for t in ours_s), tuple(t / samples for t in theirs_s),
                  target)


def first_calls(repeat):
    """Each entry's first call in fresh processes with empty caches, interleaved so that load drifts hit all."""
    runs = {entry: [] for entry in ENTRIES}
    for _ in range(repeat):
        for entry in ENTRIES:
            with tempfile.TemporaryDirectory() as cache:
                env = dict(os.environ, NUMBA_CACHE_DIR=cache)
                out = subprocess.run([sys.executable, "-c", CHILD, entry, ur5_path()], env=env, check=True,
                                     capture_output=True, text=True).stdout
                runs[entry].append(json.loads(out.strip().splitlines()[-1]))
    base = statistics.median(r["cpu"] for r in runs["inverse_dynamics"])
    print(f"first call on an empty cache (median of {repeat} fresh processes; CPU s, wall s)")
    for entry in ENTRIES:
        cpu = statistics.median(r["cpu"] for r in runs[entry])
        wall = statistics.median(r["wall"] for r in runs[entry])
        ratio = cpu / base
        value(f"first {entry} call, CPU", cpu, "s")
        if entry != "inverse_dynamics":
            value(f"first {entry} call / the first inverse_dynamics (CPU)", ratio, "x", 2.0)
        verdict = "" if entry == "inverse_dynamics" else ("  ok" if ratio <= 2.0 else "  MISSED (target <= 2x)")
        print(f"  {entry:<30} cpu {cpu:5.2f} s  wall {wall:5.2f} s  {ratio:5.2f}x the first inverse_dynamics"
              f"{verdict}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--skip-compile", action="store_true")
    args = parser.parse_args()
    robot, model, data, q, qd, qdd = ur5_pair()
    tau = pin.rnea(model, data, q, qd, qdd).copy()
    # compile (or load the cache) and check both libraries agree before timing them
    np.testing.assert_allclose(nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd).dtau_dq,
                               pin.computeRNEADerivatives(model, data, q, qd, qdd)[0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(nedyn.forward_dynamics_derivatives(robot, q, qd, tau).dqdd_dq,
                               pin.computeABADerivatives(model, data, q, qd, tau)[0], rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(nedyn.coriolis_matrix(robot, q, qd), pin.computeCoriolisMatrix(model, data, q, qd),
                               rtol=1e-9, atol=1e-9)
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at start")
    single_calls(robot, model, data, q, qd, qdd, tau)
    batches(robot, model, data, args.samples, args.repeat)
    if not args.skip_compile:
        first_calls(args.repeat)
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    write_results("derivatives", FIGURES)


if __name__ == "__main__":
    main()
