"""The tracer: a comparison of traced values is an error unless made inside ``with assuming(...)`` (then an
assumption with that block's status), and the generated kernels' cache key hashes every file that tracing
runs (spatial.py included), so a change to any of them is a new key."""

import dataclasses
import inspect
import os

import numpy as np
import pytest
from conftest import urdf_path
from numba import njit

import nedyn
from nedyn.kernels import crba
from nedyn.kernels.assuming import assuming
from nedyn.kernels.common import NONFINITE, SINGULAR
from nedyn.unrolled import generated, tracing
from nedyn.unrolled.program import Program, TracingError
from nedyn.unrolled.python_source import python_function, read_function


@njit
def _planted_mass(model, q, mass):
    """A kernel of crba_single's signature whose source clips a traced value with min()."""
    mass[0, 0] = min(q[0], 0.0)
    return 0


@njit
def _assumed_mass(model, q, mass):
    with assuming(NONFINITE):
        above = q[0] > 0.5
    if above:
        mass[0, 0] = q[0]
    return 0


def _line_of(function, text):
    lines, first = inspect.getsourcelines(function.py_func)
    return first + next(k for k, line in enumerate(lines) if text in line)


def test_a_planted_min_fails_at_generation_naming_the_kernel_and_line(monkeypatch):
    monkeypatch.setattr(crba, "MASS_MATRIX", dataclasses.replace(crba.MASS_MATRIX, single=_planted_mass))
    model = nedyn.planar_2r().compiled.array
    with pytest.raises(TracingError) as caught:
        tracing.mass_matrix(model)
    message = str(caught.value)
    where = f"{os.path.basename(__file__)}:{_line_of(_planted_mass, 'min(q')} (_planted_mass)"
    assert message.startswith("mass_matrix: ") and where in message and "assuming" in message, message


@pytest.mark.parametrize("compare", [lambda x: x > 0.0, lambda x: x < 1.0, lambda x: x >= 0.0, lambda x: x <= 0.0,
                                     lambda x: x == 0.0, lambda x: x != 0.0, lambda x: x])
def test_every_comparison_or_truth_value_outside_an_assuming_block_is_an_error(compare):
    program = Program("planted")
    (x,) = program.input("q", 1)
    with pytest.raises(TracingError, match=r"^planted: .*test_tracing\.py:\d+"):
        bool(compare(x))
    assert program.assumptions == []


def test_inside_an_assuming_block_a_comparison_is_an_assumption_with_its_status(monkeypatch):
    monkeypatch.setattr(crba, "MASS_MATRIX", dataclasses.replace(crba.MASS_MATRIX, single=_assumed_mass))
    listing = tracing.mass_matrix(nedyn.planar_2r().compiled.array)
    assert len(listing.assumptions) == 1 and listing.assumptions[0][2] == NONFINITE
    assert f"        return {NONFINITE}" in python_function(listing)
    assert read_function(python_function(listing)).assumptions == listing.assumptions
    # >= cannot be assumed: the generated test is a > b
    program = Program("planted")
    (x,) = program.input("q", 1)
    with tracing.assuming(SINGULAR), pytest.raises(TracingError, match="only > and <"):
        bool(x >= 0.0)


def test_the_generic_kernel_runs_the_assuming_block_in_place():
    # compiled by numba (the with statement removed) and as plain Python, the block's body runs
    q = np.array([0.7])
    for run in (_assumed_mass, _assumed_mass.py_func):
        mass = np.zeros((1, 1))
        assert run(None, q, mass) == 0 and mass[0, 0] == 0.7


def test_the_pivot_test_is_the_forward_dynamics_only_assumption():
    ur5 = nedyn.from_urdf(urdf_path("ur5"))
    listings = tracing.kernel_programs(tracing.snapped(ur5.compiled.array, 1e-12))
    counts = {listing.name: len(listing.assumptions) for listing in listings}
    assert counts.pop("forward_dynamics") == ur5.n and set(counts.values()) == {0}
    assert {s for *_, s in next(x for x in listings if x.name == "forward_dynamics").assumptions} == {SINGULAR}


def _every_joint_kind():
    """A UR5 with a prismatic joint and joints about x, y and z and a general axis, on a branch (a tree)."""
    ur5 = nedyn.from_urdf(urdf_path("ur5"))
    bodies = list(ur5.bodies)
    axes = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.3, 0.4, np.sqrt(0.75)))
    for i, axis in enumerate(axes):
        bodies[i + 1] = bodies[i + 1].replace(axis=axis)
    bodies[5] = bodies[5].replace(joint_type="prismatic", parent=2)
    return ur5.replace(bodies=tuple(bodies)).with_joint_params(viscous=0.2, coulomb=0.1, armature=0.01)


def test_tracing_a_real_robot_runs_no_file_outside_the_generators():
    robot = _every_joint_kind()
    files = set(generated.generator_files())
    model = tracing.snapped(robot.compiled.array, 1e-12)       # compiled outside the recording
    _, ran = tracing.executed_files(lambda: tracing.kernel_programs(model))
    assert ran and ran <= files, sorted(ran - files)
    assert generated.traced_programs(robot.compiled.array, 1e-12)       # the generation's own check passes


def test_changing_any_file_tracing_runs_changes_the_key(monkeypatch):
    model = nedyn.planar_2r().compiled.array
    files = generated.generator_files()
    names = {os.path.relpath(f, tracing.PACKAGE).replace(os.sep, "/") for f in files}
    assert {"kernels/spatial.py", "kernels/rne.py", "kernels/crba.py", "kernels/vec3.py", "unrolled/llvm.py",
            "unrolled/template.py", "unrolled/cache_files.py", "kernels/spec.py"} <= names, names
    original = generated._file_bytes
    generated.generator_digest.cache_clear()
    base = generated.content_key(model, 1e-12)
    keys = set()
    try:
        for changed in files:
            monkeypatch.setattr(generated, "_file_bytes",
                                lambda path, changed=changed: original(path) + (b"#" if path == changed else b""))
            generated.generator_digest.cache_clear()
            keys.add(generated.content_key(model, 1e-12))
    finally:
        monkeypatch.setattr(generated, "_file_bytes", original)
        generated.generator_digest.cache_clear()
    assert base not in keys and len(keys) == len(files)
    assert generated.content_key(model, 1e-12) == base


def test_the_key_hashes_nedyns_numbas_and_llvmlites_versions(monkeypatch):
    import llvmlite
    import numba

    model = nedyn.planar_2r().compiled.array
    generated.generator_digest.cache_clear()
    base = generated.content_key(model, 1e-12)
    keys = set()
    for module in (nedyn, numba, llvmlite):
        with monkeypatch.context() as patch:
            patch.setattr(module, "__version__", module.__version__ + ".1")
            generated.generator_digest.cache_clear()
            keys.add(generated.content_key(model, 1e-12))
    generated.generator_digest.cache_clear()
    assert base not in keys and len(keys) == 3
