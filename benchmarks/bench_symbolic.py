"""Symbolic equations of motion: time and size, beside the Robotics Toolbox's published figures
and, for the generated code, beside Pinocchio in the same run.

Run: python benchmarks/bench_symbolic.py
Targets (issue "Symbolic equations of motion"):
  two-link arm, Newton-Euler + Lagrange-Euler + decomposition + equals: <= 0.5 s
      (Robotics Toolbox: 3.7 s for its symbolic rne plus simplify, measured on the same kind of 2-core machine)
  Puma 560 (standard DH, numeric): Newton-Euler torques <= 5 s, <= 1,000 operations after CSE
      (SymPy count_ops of the CSE output; the toolbox's unsimplified symbolic rne: ~168,000)
Times are of a cold start (SymPy's cache cleared) and the median of 5 such runs.
"""

import os
import statistics
import sys
import time

import numpy as np
import pinocchio as pin
from sympy.core.cache import clear_cache

import nedyn
from nedyn.model.specs import load_robot
from nedyn.symbolic import derive
from nedyn.symbolic.codegen import operation_count

sys.path.insert(0, os.path.dirname(__file__))
from common import FIGURES, per_call, row, ur5_path, value
from results import write_results

PUMA = os.path.join(os.path.dirname(__file__), "..", "examples", "puma560.toml")
RUNS = 5


def cold(fn):
    times = []
    for _ in range(RUNS):
        clear_cache()
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return times[0], statistics.median(times), result


def two_link():
    robot = nedyn.planar_2r(symbolic=True)
    ne, le = derive(robot, "newton-euler"), derive(robot, "lagrange")
    for eom in (ne, le):
        eom.M, eom.centripetal, eom.coriolis, eom.gravity, eom.C  # noqa: B018 (the decomposition)
    assert ne.equals(le)
    return ne


def puma_torques():
    return derive(load_robot(PUMA))


def verdict(value, target):
    return "ok" if value <= target else f"MISSED (target <= {target})"


def main():
    first, median, _ = cold(two_link)
    value("two-link arm, Newton-Euler + Lagrange-Euler + decomposition + equals (median, cold)", median, "s", 0.5)
    print(f"two-link arm, NE + LE + decomposition + equals: first {first:.3f} s, median {median:.3f} s "
          f"(target <= 0.5 s: {verdict(median, 0.5)}); Robotics Toolbox 3.7 s -> {3.7 / median:.1f}x faster")
    first, median, eom = cold(puma_torques)
    start = time.perf_counter()
    ops = operation_count(eom)
    t_cse = time.perf_counter() - start
    value("Puma 560, Newton-Euler torques (median, cold)", median, "s", 5.0)
    value("Puma 560, operations after CSE", ops, "", 1000)
    print(f"Puma 560, Newton-Euler torques: first {first:.3f} s, median {median:.3f} s "
          f"(target <= 5 s: {verdict(median, 5)}); CSE {t_cse:.3f} s")
    print(f"Puma 560, operations after CSE: {ops} (target <= 1000: {verdict(ops, 1000)}); "
          f"Robotics Toolbox unsimplified ~168,000 -> {168000 / ops:.0f}x fewer")

    # the generated function beside the numeric recursion and Pinocchio, UR5, one call
    robot = nedyn.from_urdf(ur5_path())
    start = time.perf_counter()
    ur5 = derive(robot)
    f = ur5.to_function()
    t_build = value("UR5: derive + compile", time.perf_counter() - start, "s")
    model = pin.buildModelFromUrdf(ur5_path())
    data = model.createData()
    q, qd, qdd = np.random.default_rng(0).uniform(-1, 1, (3, robot.n))
    f(q, qd, qdd)
    nedyn.inverse_dynamics(robot, q, qd, qdd)
    print(f"UR5: derive + compile {t_build:.2f} s, {operation_count(ur5)} operations after CSE; "
          f"max |generated - rnea| = {np.max(np.abs(f(q, qd, qdd) - pin.rnea(model, data, q, qd, qdd))):.1e}")
    ref = per_call(lambda: pin.rnea(model, data, q, qd, qdd), number=20000)
    row("generated function, one call (UR5)", per_call(lambda: f(q, qd, qdd), number=20000), ref)
    row("nedyn.inverse_dynamics, one call (UR5)", per_call(lambda: nedyn.inverse_dynamics(robot, q, qd, qdd),
                                                           number=20000), ref)
    write_results("symbolic", FIGURES)


if __name__ == "__main__":
    main()
