"""Cold start: first calls on an empty kernel cache, import time, and the command line, each in a fresh process.

Run: python benchmarks/bench_cold_start.py [--repeat N]
Every figure comes from a subprocess with its own empty NUMBA_CACHE_DIR (and MPLCONFIGDIR for
the commands, as on a fresh install), so nothing compiled earlier is reused; the warm figures
run the same process again on the filled cache.  Targets (issue "Ready in seconds"):
first call inverse_dynamics <= 3 s, joint_loads <= 3 s, mass_matrix <= 3 s, forward_dynamics
<= 4 s, each batched form <= 3 s more; first `nedyn lecture` <= 30 s; warm: import nedyn <= 0.3 s,
`nedyn --help` <= 0.5 s, `nedyn lecture` <= 3 s.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

from common import FIGURES, ur5_path, value
from results import write_results

# One child process per case: time the first single call, then the first batched call.
CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
import numpy as np
import nedyn
robot = nedyn.from_urdf(sys.argv[2])
t1 = time.perf_counter()
n = robot.n
one, many = np.full(n, 0.3), np.full((64, n), 0.3)
name = sys.argv[1]
call = {"inverse_dynamics": lambda x: nedyn.inverse_dynamics(robot, x, x, x),
        "joint_loads": lambda x: nedyn.joint_loads(robot, x, x, x),
        "mass_matrix": lambda x: nedyn.mass_matrix(robot, x),
        "forward_dynamics": lambda x: nedyn.forward_dynamics(robot, x, x, x)}[name]
call(one)
t2 = time.perf_counter()
call(many)
t3 = time.perf_counter()
print(json.dumps({"setup": t1 - t0, "single": t2 - t1, "batch": t3 - t2}))
"""

TARGETS = {"inverse_dynamics": 3.0, "joint_loads": 3.0, "mass_matrix": 3.0, "forward_dynamics": 4.0}


def fresh_env(cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, MPLCONFIGDIR=os.path.join(cache, "mpl"))
    env.pop("NEDYN_NUM_THREADS", None)
    return env


def timed(cmd, env, cwd=None):
    import time

    start = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    return time.perf_counter() - start


def verdict(value, target):
    return "ok" if value <= target else f"MISSED (target <= {target} s)"


def first_calls(repeat):
    print("first call on an empty cache (median of", repeat, "fresh processes; s)")
    for name, target in TARGETS.items():
        runs = []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as cache:
                out = subprocess.run([sys.executable, "-c", CHILD, name, ur5_path()], env=fresh_env(cache),
                                     check=True, capture_output=True, text=True).stdout
                runs.append(json.loads(out))
        single = statistics.median(r["single"] for r in runs)
        batch = statistics.median(r["batch"] for r in runs)
        setup = statistics.median(r["setup"] for r in runs)
        value(f"first {name} call (after import and the URDF)", single, "s", target)
        value(f"the first batched {name} call after it", batch, "s", 3.0)
        print(f"  {name:<18} single {single:5.2f} {verdict(single, target):<26} batched +{batch:5.2f} "
              f"{verdict(batch, 3.0):<26} (import + URDF {setup:.2f})")


def commands(repeat):
    nedyn_cmd = [sys.executable, "-m", "nedyn"]
    with tempfile.TemporaryDirectory() as work:
        cold = []
        for k in range(repeat):
            with tempfile.TemporaryDirectory() as cache:
                cold.append(timed(nedyn_cmd + ["lecture", "--out", os.path.join(work, f"cold{k}")],
                                  fresh_env(cache)))
        with tempfile.TemporaryDirectory() as cache:
            env = fresh_env(cache)
            timed(nedyn_cmd + ["lecture", "--out", os.path.join(work, "fill")], env)
            warm_lecture = statistics.median(timed(nedyn_cmd + ["lecture", "--out", os.path.join(work, f"w{k}")],
                                                   env) for k in range(repeat))
            warm_import = statistics.median(timed([sys.executable, "-c", "import nedyn"], env)
                                            for _ in range(repeat))
            warm_help = statistics.median(timed(nedyn_cmd + ["--help"], env) for _ in range(repeat))
    value("a fresh install's first `nedyn lecture` (kernels and matplotlib's font cache built)",
          statistics.median(cold), "s", 30.0)
    value("`nedyn lecture`, kernels cached", warm_lecture, "s", 3.0)
    value("`import nedyn`, whole process", warm_import, "s", 0.3)
    value("`nedyn --help`, whole process", warm_help, "s", 0.5)
    print("command line (median of", repeat, "runs; s; whole processes)")
    print(f"  first `nedyn lecture`, empty caches   {statistics.median(cold):6.2f}  "
          f"{verdict(statistics.median(cold), 30.0)}")
    print(f"  warm `nedyn lecture`                  {warm_lecture:6.2f}  {verdict(warm_lecture, 3.0)}")
    print(f"  warm `python -c 'import nedyn'`       {warm_import:6.2f}  {verdict(warm_import, 0.3)}")
    print(f"  warm `nedyn --help`                   {warm_help:6.2f}  {verdict(warm_help, 0.5)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    first_calls(args.repeat)
    commands(args.repeat)
    write_results("cold_start", FIGURES)


if __name__ == "__main__":
    main()
