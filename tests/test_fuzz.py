"""A sample of benchmarks/fuzz_inputs.py in the suite: generated URDFs, DH tables, CSV logs, expressions,
ratings files, payload specs, scheduler addresses and ROS 2 bags end in a result or in the reader's
documented error, nothing else, and none takes long."""

import importlib.util
import os

import pytest

_PATH = os.path.join(os.path.dirname(__file__), "..", "benchmarks", "fuzz_inputs.py")
_spec = importlib.util.spec_from_file_location("fuzz_inputs", _PATH)
fuzz_inputs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fuzz_inputs)

SAMPLE = 300
SAMPLES = {"bag": 60}      # a bag is written and opened per input: 50 ms each


@pytest.mark.parametrize("reader", sorted(fuzz_inputs.READERS))
def test_generated_inputs_end_in_a_result_or_a_documented_error(reader):
    if reader == "bag":
        pytest.importorskip("rosbags")
    count = SAMPLES.get(reader, SAMPLE)
    ok, errors, findings, slowest, slowest_input = fuzz_inputs.fuzz(reader, count, seed=1)
    assert ok + errors + len(findings) == count
    assert not findings, "\n".join(f"{type(e).__name__}: {e}\n{t[:500]!r}" for t, e in findings[:5])
    assert ok > 0 and errors > 0              # the generators reach both outcomes
    assert slowest < 2.0, f"{slowest:.2f} s for {slowest_input[:300]!r}"


def test_the_generators_are_deterministic_for_a_seed():
    import random

    generate = fuzz_inputs.READERS["urdf"][2]
    rng_a, rng_b = random.Random("s"), random.Random("s")
    a = [generate(rng_a) for _ in range(5)]
    b = [generate(rng_b) for _ in range(5)]
    assert a == b and len(set(a)) > 1
