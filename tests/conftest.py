"""Shared fixtures: real URDFs from the example-robot-data package and Pinocchio as the oracle."""

import os
import sys

import numpy as np
import pytest


def _robots_dir():
    for entry in sys.path:
        candidate = os.path.join(entry, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(candidate):
            return candidate
    return None


ROBOTS_DIR = _robots_dir()

# name -> path inside example-robot-data: a serial arm, arms with prismatic fingers, trees
URDFS = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "solo12": "solo_description/robots/solo12.urdf",
    "allegro": "allegro_hand_description/urdf/allegro_right_hand.urdf",
    "baxter": "baxter_description/urdf/baxter.urdf",
    "talos_arm": "talos_data/robots/talos_left_arm.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
}


# The generated-kernel tests (tests/kernels/test_generated.py, tests/export/test_c.py) compile each robot's own
# kernels, seconds to half a minute per robot.  By default they take the three URDFs that differ in kind -- a
# serial arm, an arm whose fixed joints and fingers are merged and mimicked, a tree of legs -- beside random
# chains, trees and DH arms; NEDYN_ALL_ROBOTS=1 takes every URDF above (the full run, before a release).
GENERATED_URDFS = sorted(URDFS) if os.environ.get("NEDYN_ALL_ROBOTS") == "1" else ["panda", "solo12", "ur5"]


def urdf_path(name):
    if ROBOTS_DIR is None:
        pytest.skip("example-robot-data is not installed (pip install -e '.[test]')")
    return os.path.join(ROBOTS_DIR, URDFS[name])


@pytest.fixture(params=sorted(URDFS))
def urdf_name(request):
    return request.param


def pin_config(pin_model, q):
    """Pinocchio configuration for joint angles q (continuous joints are stored as cos, sin)."""
    out = []
    for joint, value in zip(list(pin_model.joints)[1:], q, strict=True):
        if joint.nq == 2:
            out += [np.cos(value), np.sin(value)]
        else:
            out.append(value)
    return np.array(out)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session", autouse=True)
def generated_kernels_cache(tmp_path_factory):
    """Kernels generated for specialised robots (nedyn.specialize) go to this session's tmp folder,
    not the user's cache: every run generates and compiles them afresh, as on a clean machine."""
    folder = str(tmp_path_factory.mktemp("nedyn-generated"))
    old = os.environ.get("NEDYN_CACHE_DIR")
    os.environ["NEDYN_CACHE_DIR"] = folder
    yield folder
    if old is None:
        os.environ.pop("NEDYN_CACHE_DIR", None)
    else:
        os.environ["NEDYN_CACHE_DIR"] = old
