"""Shared helpers for the benchmark scripts: robot paths, a robust timer, and the printed rows, each also
recorded in ``FIGURES`` for ``results.write_results`` (the README's tables are rendered from those files)."""

import os
import statistics
import sys
import timeit

import numpy as np

# every row printed, by its label, in the form results.py documents
FIGURES = {}


def robots_dir():
    for entry in sys.path:
        candidate = os.path.join(entry, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(candidate):
            return candidate
    raise SystemExit("example-robot-data is not installed: pip install -e '.[test]'")


def ur5_path():
    return os.path.join(robots_dir(), "ur_description", "urdf", "ur5_robot.urdf")


def ur5_pair(samples=None):
    """The UR5 in nedyn (friction zero: Pinocchio's model has none) and in Pinocchio (model, data), and random
    states q, qd, qdd in [-pi, pi], ``(n,)`` each or ``(samples, n)``: (robot, model, data, q, qd, qdd)."""
    import pinocchio as pin

    import nedyn

    robot = nedyn.from_urdf(ur5_path()).with_joint_params(viscous=0.0, coulomb=0.0)
    model = pin.buildModelFromUrdf(ur5_path())
    rng = np.random.default_rng(0)
    shape = robot.n if samples is None else (samples, robot.n)
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, shape) for _ in range(3))
    return robot, model, model.createData(), q, qd, qdd


def per_call(fn, number=2000, repeat=7):
    """Median seconds per call of ``fn()`` over ``repeat`` runs of ``number`` calls."""
    fn()
    times = timeit.repeat(fn, number=number, repeat=repeat)
    return float(np.median(times)) / number


def spread(fn, number, repeat=7):
    """(median, min, max) seconds per call over ``repeat`` runs of ``number`` calls each."""
    fn()
    times = [t / number for t in timeit.repeat(fn, number=number, repeat=repeat)]
    return statistics.median(times), min(times), max(times)


def record(label, **figure):
    """Keep ``figure`` under ``label`` for the results file (a label met twice is a bug in the script)."""
    label = label.strip()
    if label in FIGURES:
        raise ValueError(f"two figures named {label!r}")
    FIGURES[label] = figure


def value(label, amount, unit, target=None, at_least=False):
    """Record one measured value (seconds when ``unit`` is "s") beside its target; return it."""
    record(label, value=float(amount), unit=unit, target=target, at_least=at_least)
    return amount


def row(name, ours, theirs, target=None):
    ratio = ours / theirs
    record(name, nedyn=ours, other=theirs, ratio=ratio, range=None, target=target)
    verdict = "" if target is None else ("  ok" if ratio <= target else f"  MISSED (target <= {target}x)")
    print(f"{name:<46} nedyn {ours * 1e6:10.3f} us   other {theirs * 1e6:10.3f} us   ratio {ratio:6.3f}x{verdict}")
    return ratio


def ratio_row(name, ours, theirs, target=None, unit=1e6, suffix="us"):
    """A row from two (median, min, max) spreads: the median ratio and the ratio's range over repeats
    (ours/theirs of the fastest and slowest runs)."""
    ratio = ours[0] / theirs[0]
    low, high = ours[1] / theirs[2], ours[2] / theirs[1]
    record(name, nedyn=ours[0], other=theirs[0], ratio=ratio, range=[low, high], target=target)
    verdict = "" if target is None else ("  ok" if ratio <= target else f"  MISSED (target <= {target}x)")
    print(f"{name:<52} nedyn {ours[0] * unit:9.3f} {suffix}   other {theirs[0] * unit:9.3f} {suffix}   "
          f"ratio {ratio:6.3f}x  ({low:.2f}-{high:.2f}){verdict}")
    return ratio
