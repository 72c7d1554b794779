"""Design loads: the workspace envelope's cost beside the batched loads, the converging envelope, Dask scaling.

Run: python benchmarks/bench_design.py
Targets: envelope sampling per sample <= 1.3x batched joint_loads per sample; batched joint_loads <= 2x
batched inverse_dynamics per sample; the converging envelope on the UR5 with 5 kg (10^7 samples and the
refinement, to a 1 % gap between the two streams) <= 2.5x the time of 10^7 batched joint_loads samples,
measured in the same run (issue 17); two Dask process workers >= 1.6x the throughput of one; per-task
overhead reported.
"""

import os
import time

import numpy as np
from common import FIGURES, ur5_path, value
from results import write_results

import nedyn
from nedyn.design import load_envelope

BATCH = 2 ** 16
QDD_MAX = 10.0


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def verdict(ratio, target, above=False):
    ok = ratio >= target if above else ratio <= target
    return "  ok" if ok else f"  MISSED (target {'>=' if above else '<='} {target}x)"


def per_sample(robot):
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-3, 3, (BATCH, robot.n)) for _ in range(3))
    nedyn.joint_loads(robot, q[:8], qd[:8], qdd[:8], axes="local")
    load_envelope(robot, samples=BATCH, qdd_max=QDD_MAX, refine=False)           # compile, warm the caches
    t_id = best_of(lambda: nedyn.inverse_dynamics(robot, q, qd, qdd)) / BATCH
    t_jl = best_of(lambda: nedyn.joint_loads(robot, q, qd, qdd, axes="local")) / BATCH
    samples = 8 * BATCH
    t_env = best_of(lambda: load_envelope(robot, samples=samples, qdd_max=QDD_MAX, refine=False), 3) / samples
    value("batched inverse_dynamics, per sample", t_id, "s")
    value("batched joint_loads (local axes), per sample", t_jl, "s")
    value("batched joint_loads / batched inverse_dynamics", t_jl / t_id, "x", 2.0)
    value("load_envelope sampling + reduction / batched joint_loads (local axes), per sample", t_env / t_jl, "x",
          1.3)
    print(f"batched inverse_dynamics       {t_id * 1e9:8.1f} ns/sample")
    print(f"batched joint_loads (local)    {t_jl * 1e9:8.1f} ns/sample   / inverse_dynamics {t_jl / t_id:5.2f}x"
          + verdict(t_jl / t_id, 2.0))
    print(f"envelope sampling + reduction  {t_env * 1e9:8.1f} ns/sample   / joint_loads      {t_env / t_jl:5.2f}x"
          + verdict(t_env / t_jl, 1.3) + f"  ({samples} samples, chunks of {BATCH}, no refinement)")


def ten_million(robot):
    """The converging envelope of 10^7 samples beside 10^7 batched joint_loads (in chunks of the envelope's size)."""
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-3, 3, (BATCH, robot.n)) for _ in range(3))
    calls = -(-10 ** 7 // BATCH)
    start = time.perf_counter()
    for _ in range(calls):
        nedyn.joint_loads(robot, q, qd, qdd, axes="local")
    loads = time.perf_counter() - start
    start = time.perf_counter()
    env = load_envelope(robot, samples=10 ** 7, qdd_max=QDD_MAX)
    total = time.perf_counter() - start
    sampling = best_of(lambda: load_envelope(robot, samples=10 ** 7, qdd_max=QDD_MAX, refine=False), 1)
    gap = max(float(np.max(g)) for g in env.gap.values())
    value("10^7 batched joint_loads", loads, "s")
    value("converging load_envelope, 10^7 states refined to a 1 % gap", total, "s")
    value("converging load_envelope, 10^7 states / 10^7 batched joint_loads", total / loads, "x", 2.5)
    value("load_envelope sampling alone, 10^7 states", sampling, "s")
    print(f"10^7 batched joint_loads         {loads:8.2f} s     ({calls} calls of {BATCH})")
    print(f"converging envelope, 10^7        {total:8.2f} s     / joint_loads      {total / loads:5.2f}x"
          + verdict(total / loads, 2.5) + f"  ({env.samples} states, {env.starts} local searches, largest gap "
          f"{100 * gap:.3g} %, {'converged' if env.converged else 'NOT converged'}; sampling alone {sampling:.2f} s)")


def dask_scaling(robot):
    try:
        import distributed
    except ImportError:
        print("Dask: distributed is not installed (pip install 'nedyn[distributed]'): skipped")
        return
    samples = 2 ** 21
    rates = {}
    for workers in (1, 2):
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address=None, env={"NUMBA_NUM_THREADS": "1"}) as cluster, \
                distributed.Client(cluster) as client:
            load_envelope(robot, samples=workers * BATCH, qdd_max=QDD_MAX, refine=False, client=client)   # warm up
            seconds = best_of(lambda: load_envelope(robot, samples=samples, qdd_max=QDD_MAX, refine=False,
                                                    client=client), 2)
            rates[workers] = samples / seconds
            if workers == 2:
                client.map(abs, range(-20, 0), pure=False)
                count = 500
                start = time.perf_counter()
                client.gather(client.map(abs, range(count), pure=False))
                overhead = (time.perf_counter() - start) / count
        print(f"Dask, {workers} process worker(s)    {rates[workers] / 1e6:8.2f} M samples/s ({samples} samples)")
    ratio = value("load_envelope on 2 Dask process workers / 1 worker (throughput)", rates[2] / rates[1], "x", 1.6,
                  at_least=True)
    value("Dask per-task overhead (a no-op task)", overhead, "s")
    print(f"Dask, 2 workers / 1 worker      {ratio:8.2f}x" + verdict(ratio, 1.6, above=True))
    chunk_seconds = BATCH / rates[1]
    print(f"Dask per-task overhead          {overhead * 1e3:8.2f} ms per task (a no-op, {count} tasks; a chunk of "
          f"{BATCH} states takes {chunk_seconds * 1e3:.0f} ms on one worker)")


def main():
    robot = nedyn.from_urdf(ur5_path()).with_payload(5.0, [0, 0, 0.05], frame="tool0")
    print(f"UR5 with a 5 kg payload on tool0, {robot.n} joints; {os.cpu_count()} cores; |qdd| <= {QDD_MAX} rad/s^2")
    per_sample(robot)
    ten_million(robot)
    dask_scaling(robot)
    write_results("design", FIGURES)


if __name__ == "__main__":
    main()
