"""Shared helpers for the benchmark scripts: robot paths and a robust timer."""

import os
import sys
import timeit

import numpy as np


def robots_dir():
    for entry in sys.path:
        candidate = os.path.join(entry, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(candidate):
            return candidate
    raise SystemExit("example-robot-data is not installed: pip install -e '.[test]'")


def ur5_path():
    return os.path.join(robots_dir(), "ur_description", "urdf", "ur5_robot.urdf")


def per_call(fn, number=2000, repeat=7):
    """Median seconds per call of ``fn()`` over ``repeat`` runs of ``number`` calls."""
    fn()
    times = timeit.repeat(fn, number=number, repeat=repeat)
    return float(np.median(times)) / number


def row(name, ours, theirs, target=None):
    ratio = ours / theirs
    verdict = "" if target is None else ("  ok" if ratio <= target else f"  MISSED (target <= {target}x)")
    print(f"{name:<46} nedyn {ours * 1e6:10.2f} us   pinocchio {theirs * 1e6:10.2f} us   ratio {ratio:6.3f}x{verdict}")
    return ratio
