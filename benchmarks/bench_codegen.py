"""The robot's own kernels (nedyn.specialize, nedyn codegen) beside Pinocchio and beside today's generic kernels.

Run: python benchmarks/bench_codegen.py [--skip-talos]
Targets (issue "The robot's own kernel"), on the UR5 and the Panda (URDF friction set to zero, so both
libraries compute the same thing):
- single calls from Python: inverse_dynamics <= 1.0x rnea, mass_matrix <= 1.3x crba, forward_dynamics
  <= 0.9x aba, joint_loads <= 1.3x rnea; the generated kernel's own time per call (a compiled loop,
  no Python) beside the call's overhead;
- batches of 10^5 at one thread: inverse dynamics <= 0.10x rneaInParallel, forward dynamics <= 0.30x
  abaInParallel, joint loads <= 1.3x batched inverse dynamics; the time per sample beside an estimate
  of the machine's limit (its assumptions printed);
- the generated C at -O2 (benchmarks/bench_codegen_driver.c): one UR5 inverse-dynamics call <= 0.3x a
  pinocchio.rnea call measured in the same run, joint loads <= 0.5x;
- generation plus compilation <= 3x, 8x, 30x today's cold first inverse_dynamics compile (UR5, Panda,
  a 32-joint Talos: talos_reduced), in fresh caches; a second process loads the cached kernels in <= 0.5 s.
Medians of 7 runs (5 for batches), with the ratio's range over the runs.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin
from common import FIGURES, ratio_row, robots_dir, spread, value
from numba import njit
from results import write_results

import nedyn
from nedyn.unrolled import tracing

URDFS = {"ur5": "ur_description/urdf/ur5_robot.urdf", "panda": "panda_description/urdf/panda.urdf",
         "talos": "talos_data/robots/talos_reduced.urdf"}
CALLS, SAMPLES, STATES = 20000, 100_000, 64
HERE = os.path.dirname(os.path.abspath(__file__))


def load(name):
    path = os.path.join(robots_dir(), URDFS[name])
    robot = nedyn.from_urdf(path).with_joint_params(viscous=0.0, coulomb=0.0)
    model = pin.buildModelFromUrdf(path)
    assert model.nq == robot.n, "the benchmark robots have no continuous joints"
    return robot, nedyn.specialize(robot), model, model.createData()


@njit
def _loop4(kernel, model, a, b, c, out, count):
    status = 0
    for i in range(count):
        status += kernel(model, a[i % a.shape[0]], b[i % b.shape[0]], c[i % c.shape[0]], out)
    return status


@njit
def _loop_mass(kernel, model, a, out, count):
    status = 0
    for i in range(count):
        status += kernel(model, a[i % a.shape[0]], out)
    return status


@njit
def _loop_loads(kernel, model, a, b, c, tau, loads, count):
    status = 0
    for i in range(count):
        status += kernel(model, a[i % a.shape[0]], b[i % b.shape[0]], c[i % c.shape[0]], tau, loads, True)
    return status


def own_times(fast, q, qd, qdd):
    """Seconds per call of each generated single-sample kernel, from a compiled loop over STATES states."""
    m, model, n = fast.generated.module, fast.compiled.array, fast.n
    tau, mass, loads = np.empty(n), np.empty((n, n)), np.empty((n, 6))
    runs = {"inverse_dynamics": lambda k: _loop4(m.tau_single, model, q, qd, qdd, tau, k),
            "forward_dynamics": lambda k: _loop4(m.forward_single, model, q, qd, qdd, tau, k),
            "mass_matrix": lambda k: _loop_mass(m.crba_single, model, q, mass, k),
            "joint_loads": lambda k: _loop_loads(m.loads_single, model, q, qd, qdd, tau, loads, k)}
    return {name: spread(lambda run=run: run(CALLS), 1)[0] / CALLS for name, run in runs.items()}


def single_calls(name, robot, fast, model, data, rng):
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, robot.n) for _ in range(3))
    rnea = spread(lambda: pin.rnea(model, data, q, qd, qdd), CALLS)
    anchors = {"inverse_dynamics": ("rnea", rnea, 1.0),
               "mass_matrix": ("crba", spread(lambda: pin.crba(model, data, q), CALLS), 1.3),
               "forward_dynamics": ("aba", spread(lambda: pin.aba(model, data, q, qd, qdd), CALLS), 0.9),
               "joint_loads": ("rnea", rnea, 1.3)}
    calls = {"inverse_dynamics": lambda r: nedyn.inverse_dynamics(r, q, qd, qdd),
             "mass_matrix": lambda r: nedyn.mass_matrix(r, q),
             "forward_dynamics": lambda r: nedyn.forward_dynamics(r, q, qd, qdd),
             "joint_loads": lambda r: nedyn.joint_loads(r, q, qd, qdd)}
    own = own_times(fast, *(rng.uniform(-np.pi, np.pi, (STATES, robot.n)) for _ in range(3)))
    print(f"single calls ({name}, {robot.n} joints; medians of 7 x {CALLS} calls)")
    for function, call in calls.items():
        anchor, theirs, target = anchors[function]
        ours = spread(lambda call=call: call(fast), CALLS)
        ratio_row(f"{name}: {function} specialised vs {anchor}", ours, theirs, target)
        ratio_row(f"{name}: {function} generic vs {anchor}", spread(lambda call=call: call(robot), CALLS), theirs)
        value(f"{name}: {function} generated kernel alone (compiled loop)", own[function], "s")
        print(f"    generated kernel alone {own[function] * 1e6:7.3f} us/call (compiled loop); "
              f"the Python call's overhead {(ours[0] - own[function]) * 1e6:6.3f} us")
    return rnea[0]


def machine_limit(name, fast, seconds):
    """Print the per-sample time beside the time of its flops at the machine's peak and of its memory traffic."""
    listing = tracing.inverse_dynamics(tracing.snapped(fast.compiled.array, fast.generated.snap))
    ops = [op for op, _ in listing.statements if op != "in"]
    calls = sum(op in ("sin", "cos", "sqrt", "div") for op in ops)
    flops = len(ops) - calls + 20 * calls
    ghz = _clock_ghz()
    peak = 16 * ghz * 1e9                       # 2 FMA pipes x 4 doubles (AVX2) x 2 flops, per cycle, one core
    traffic = 8 * 4 * fast.n * 2                # q, qd, qdd read, tau written (and its line read first)
    bandwidth = 10e9                            # one core's streaming bandwidth, assumed
    limit = max(flops / peak, traffic / bandwidth)
    value(f"{name}: batched specialised inverse_dynamics / the machine's limit (flops at peak, bytes at 10 GB/s)",
          seconds / limit, "x")
    print(f"    machine limit (inverse dynamics): {flops} flops/sample ({calls} sin/cos/sqrt/div counted as 20) at "
          f"{peak / 1e9:.0f} GFLOP/s peak ({ghz:.2f} GHz x 16) = {flops / peak * 1e9:.1f} ns; {traffic} B at "
          f"{bandwidth / 1e9:.0f} GB/s = {traffic / bandwidth * 1e9:.1f} ns; measured {seconds * 1e9:.1f} ns = "
          f"{seconds / limit:.1f}x the limit")


def _clock_ghz():
    try:
        with open("/proc/cpuinfo", encoding="ascii") as info:
            mhz = [float(line.split(":")[1]) for line in info if line.startswith("cpu MHz")]
        return max(mhz) / 1000 if mhz else 2.5
    except OSError:
        return 2.5


def batches(name, robot, fast, model, rng):
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, (SAMPLES, robot.n)) for _ in range(3))
    Q, V, A = q.T, qd.T, qdd.T                 # Pinocchio takes (nv, N) Fortran-ordered arrays: our transposes
    out, pool = np.zeros((robot.n, SAMPLES), order="F"), pin.ModelPool(model, 1)
    threads = nedyn.get_num_threads()
    nedyn.set_num_threads(1)
    per = {}

    def time(key, fn):
        fn()
        per[key] = tuple(t / SAMPLES for t in spread(fn, 1, 5))
        return per[key]

    time("rnea", lambda: pin.rneaInParallel(1, pool, Q, V, A, out))
    time("aba", lambda: pin.abaInParallel(1, pool, Q, V, A, out))
    print(f"batches of {SAMPLES} samples ({name}, one thread; per sample, medians of 5 runs)")
    for who, r in (("specialised", fast), ("today (generic)", robot)):
        ratio_row(f"{name}: inverse_dynamics {who} vs rneaInParallel, per sample",
                  time(f"id {who}", lambda r=r: nedyn.inverse_dynamics(r, q, qd, qdd)), per["rnea"],
                  0.10 if r is fast else None, 1e9, "ns")
        ratio_row(f"{name}: forward_dynamics {who} vs abaInParallel, per sample",
                  time(f"fd {who}", lambda r=r: nedyn.forward_dynamics(r, q, qd, qdd)), per["aba"],
                  0.30 if r is fast else None, 1e9, "ns")
        ratio_row(f"{name}: joint_loads {who} vs its batched inverse_dynamics, per sample",
                  time(f"jl {who}", lambda r=r: nedyn.joint_loads(r, q, qd, qdd)), per[f"id {who}"],
                  1.3 if r is fast else None, 1e9, "ns")
    machine_limit(name, fast, per["id specialised"][0])
    nedyn.set_num_threads(threads)


def c_calls(name, robot, rnea_seconds):
    """The generated C at -O2, per call, beside a pinocchio.rnea call of this run (from Python)."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        print("generated C: skipped (no C compiler: cc, gcc or $CC)")
        return
    with tempfile.TemporaryDirectory() as folder:
        for file, text in nedyn.codegen(robot, "c", prefix=name).items():
            with open(os.path.join(folder, file), "w", encoding="utf-8") as out:
                out.write(text)
        exe = os.path.join(folder, "bench")
        subprocess.run([cc, "-std=c99", "-O2", f"-DPREFIX={name}", f'-DHEADER="{name}.h"', "-I", folder, "-o", exe,
                        os.path.join(HERE, "bench_codegen_driver.c"), os.path.join(folder, f"{name}.c"), "-lm"],
                       check=True)
        lines = subprocess.run([exe, "200000"], check=True, capture_output=True, text=True).stdout.split("\n")
    seconds = dict((key, float(value)) for key, value in (line.split() for line in lines if line))
    print(f"generated C ({name}, {os.path.basename(cc)} -O2; medians of 7 x 200000 calls) vs a pinocchio.rnea call")
    for function, target in (("inverse_dynamics", 0.3), ("joint_loads", 0.5)):
        ratio = value(f"{name}: generated C {function}, one call ({os.path.basename(cc)} -O2) / a pinocchio.rnea call",
                      seconds[function] / rnea_seconds, "x", target)
        verdict = "ok" if ratio <= target else f"MISSED (target <= {target}x)"
        print(f"  {function:<18} C {seconds[function] * 1e6:7.3f} us   rnea {rnea_seconds * 1e6:7.3f} us   "
              f"ratio {ratio:6.3f}x  {verdict}")


FIRST = """
import json, sys, time
import numpy as np
t0 = time.perf_counter()
import nedyn
robot = nedyn.from_urdf(sys.argv[1])
x, xs = np.full(robot.n, 0.1), np.full((40, robot.n), 0.1)
t1 = time.perf_counter()
if sys.argv[2] == "generic":
    nedyn.inverse_dynamics(robot, x, x, x)
else:
    fast = nedyn.specialize(robot)
    for a in (x, xs):
        nedyn.inverse_dynamics(fast, a, a, a); nedyn.joint_loads(fast, a, a, a); nedyn.mass_matrix(fast, a)
        nedyn.forward_dynamics(fast, a, a, a)
print(json.dumps(time.perf_counter() - t1))
"""


def _first(path, kind, cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=os.path.join(cache, "numba"), NEDYN_CACHE_DIR=os.path.join(cache, "gen"))
    # as on a user's machine: the generated module's bytecode is cached beside it (Python recompiling the
    # 0.1-0.3 MB source took 0.7 s of a second process where PYTHONDONTWRITEBYTECODE is set)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    out = subprocess.run([sys.executable, "-c", FIRST, path, kind], env=env, check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def generation(names):
    """Generation + compilation of every specialised entry point (single and batch of inverse dynamics, joint
    loads, mass matrix, forward dynamics) in fresh caches, beside today's cold first inverse_dynamics."""
    print("generation + compilation, fresh caches (seconds; each in its own process, import excluded)")
    for name, target in names:
        path = os.path.join(robots_dir(), URDFS[name])
        with tempfile.TemporaryDirectory() as generic, tempfile.TemporaryDirectory() as own:
            today = _first(path, "generic", generic)
            first = _first(path, "specialised", own)
            again = _first(path, "specialised", own)
        ratio = value(f"{name}: specialize + all 8 entry points / the generic first inverse_dynamics, fresh caches",
                      first / today, "x", target)
        value(f"{name}: a second process loading the cached kernels", again, "s", 0.5)
        verdict = "ok" if ratio <= target else f"MISSED (target <= {target}x)"
        print(f"  {name:<10} today's first inverse_dynamics {today:6.2f} s; specialize + all 8 entry points "
              f"{first:6.2f} s = {ratio:5.2f}x  {verdict}; second process {again:5.2f} s  "
              f"{'ok' if again <= 0.5 else 'MISSED (target <= 0.5 s)'}")


def envelope(robot, fast):
    """The workspace envelope (its worst-loads block) on the generic and the specialised robot."""
    from nedyn.design import load_envelope

    samples = 2 ** 17
    for r in (robot, fast):
        load_envelope(r, samples=2 ** 12, qdd_max=10.0, refine=False)
    ours, theirs = (spread(lambda r=r: load_envelope(r, samples=samples, qdd_max=10.0, refine=False), 1, 3)
                    for r in (fast, robot))
    ratio_row(f"load_envelope, {samples} states: specialised vs generic", ours, theirs, None, 1e3, "ms")


def main():
    rng = np.random.default_rng(0)
    print(f"machine: {os.cpu_count()} CPUs; numba threads {nedyn.get_num_threads()}")
    for name in ("ur5", "panda"):
        robot, fast, model, data = load(name)
        rnea = single_calls(name, robot, fast, model, data, rng)
        batches(name, robot, fast, model, rng)
        if name == "ur5":
            c_calls(name, robot, rnea)
            envelope(robot, fast)
    generation([("ur5", 3.0), ("panda", 8.0)] + ([] if "--skip-talos" in sys.argv else [("talos", 30.0)]))
    write_results("codegen", FIGURES)


if __name__ == "__main__":
    main()
