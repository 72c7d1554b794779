"""Reading a large table: wall time and peak memory of `read_table` on a generated 10^6-row log.

Run: python benchmarks/bench_tables.py [--rows N] [--columns t,q1,q2] [--exact]
The file is written to a temporary folder (t in s every 2 ms, joint angles with nine decimals: about
29 bytes a row for t,q1,q2, as the log of issue 16); each read runs in a fresh process, whose peak
resident memory is what ``/usr/bin/time -v`` reports as "Maximum resident set size" (the kernel's
``ru_maxrss`` of the child).  The child's own footprint before the read (Python, numpy, nedyn's table
module) is printed beside it, so the reader's share shows.  Targets (issue 16): peak memory <= 3x
the file, 10^6 rows in <= 3 s.  ``--exact`` times the row-by-row reader (the one a file that is not
plain goes to) instead of numpy's.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile

import numpy as np
from common import FIGURES, value
from results import write_results

CHILD = r"""
import json, resource, sys, time
from nedyn.logs import tables
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
start = time.perf_counter()
if sys.argv[2] == "exact":
    with open(sys.argv[1], "rb") as fh:
        header, data, lines = tables._exact(sys.argv[1], fh, None)
else:
    header, data, lines = tables.read_table(sys.argv[1])
seconds = time.perf_counter() - start
print(json.dumps({"seconds": seconds, "before_kib": before, "shape": list(data.shape), "sum": float(data.sum())}))
"""


def write_log(path, rows, columns, seed=0):
    """A log of ``rows`` samples: t every 2 ms, then joint angles in rad (nine decimals)."""
    rng = np.random.default_rng(seed)
    with open(path, "w") as fh:
        fh.write(",".join(columns) + "\n")
        for start in range(0, rows, 100_000):
            count = min(100_000, rows - start)
            t = (start + np.arange(count)) * 0.002
            q = rng.uniform(-3.0, 3.0, (count, len(columns) - 1))
            np.savetxt(fh, np.column_stack([t, q]), fmt=["%.3f"] + ["%.9f"] * (len(columns) - 1), delimiter=",")


def measure(path, mode):
    """(seconds, peak RSS in bytes, RSS before the read in bytes, shape) of one read in a fresh process."""
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([src, os.environ.get("PYTHONPATH", "")]))
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    out = subprocess.run([sys.executable, "-c", CHILD, path, mode], env=env, capture_output=True, text=True,
                         check=True)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if peak <= before:
        raise SystemExit("this child's peak was not above an earlier child's: run each mode in its own invocation")
    result = json.loads(out.stdout)
    return result["seconds"], peak * 1024, result["before_kib"] * 1024, result["shape"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--columns", default="t,q1,q2", help="the header (default t,q1,q2)")
    parser.add_argument("--exact", action="store_true", help="time the row-by-row reader instead")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="nedyn-bench-") as tmp:
        path = os.path.join(tmp, "log.csv")
        write_log(path, args.rows, args.columns.split(","))
        size = os.path.getsize(path)
        seconds, peak, before, shape = measure(path, "exact" if args.exact else "fast")
    reader = "row-by-row reader" if args.exact else "read_table"
    time_ok = "ok" if seconds <= 3.0 * args.rows / 1e6 else "MISSED"
    value(f"{reader}, {shape[0]:,} rows x {shape[1]} columns: time", seconds, "s", 3.0 * args.rows / 1e6)
    value(f"{reader}: peak memory / the file's size", peak / size, "x", 3.0)
    write_results("tables", FIGURES)
    memory_ok = "ok" if peak <= 3 * size else "MISSED"
    print(f"{reader}: {shape[0]:,} rows x {shape[1]} columns, file {size / 1e6:.1f} MB")
    print(f"  time         {seconds:6.2f} s    target <= 3 s per 10^6 rows: {time_ok}")
    print(f"  peak memory  {peak / 1e6:6.1f} MB   = {peak / size:.2f}x the file, target <= 3x: {memory_ok} "
          f"(the process before the read: {before / 1e6:.1f} MB; the read added {(peak - before) / 1e6:.1f} MB "
          f"= {(peak - before) / size:.2f}x)")
    return 0 if time_ok == memory_ok == "ok" else 1


if __name__ == "__main__":
    raise SystemExit(main())
