"""The envelope's chunks as tasks on a Dask cluster (``distributed``, an optional dependency).

Chunks are submitted a window at a time and reduced as they complete, so neither the client
nor the scheduler holds more than a window of results.  Each task is a pure function of its
arguments (robot, box, seed, chunk index): when a worker is lost the scheduler reruns only
the chunks it held, with the same result, and the reduction does not depend on the order of
arrival.  Workers should run one thread each (``threads_per_worker=1``): the compiled
kernels already use the cores a worker process is given (NUMBA_NUM_THREADS).
"""

from __future__ import annotations

import itertools
import os
import uuid

TASKS_PER_THREAD = 2       # chunks in flight per worker thread: enough to hide the round trip
WORKER_MEMORY = 300e6      # bytes one local worker process takes (measured: about 300 MB with the kernels loaded)


def available_memory() -> float | None:
    """Bytes of memory still available to this process (the system's, within its cgroup's limit); None if unknown."""
    found = []
    try:
        with open("/proc/meminfo") as fh:
            found += [float(line.split()[1]) * 1024 for line in fh if line.startswith("MemAvailable:")]
    except OSError:
        pass
    try:
        with open("/sys/fs/cgroup/memory.max") as fh, open("/sys/fs/cgroup/memory.current") as used:
            limit = fh.read().strip()
            if limit != "max":
                found.append(float(limit) - float(used.read()))
    except (OSError, ValueError):
        pass
    return min(found) if found else None


def largest_local_cluster() -> tuple[int, str]:
    """(the most local worker processes that fit, why that many): one per CPU this process may use at most,
    and no more than the available memory holds at WORKER_MEMORY each."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:      # not on Linux
        cpus = os.cpu_count() or 1
    memory = available_memory()
    fit = cpus if memory is None else min(cpus, int(memory // WORKER_MEMORY))
    why = f"{cpus} CPUs this process may use"
    if memory is not None:
        why += f", {memory / 1e9:.3g} GB of memory available at about {WORKER_MEMORY / 1e6:.0f} MB a worker"
    return fit, why


def run_on_cluster(client, run_chunk, task, chunks, reduction, step):
    """Run ``chunks`` [(stream, index)] of ``task`` on ``client``, adding each result to ``reduction``.

    ``run_chunk(task, stream, index, count)`` computes one chunk; the search, which imports this module,
    hands it in, so the two import no circle."""
    from distributed import as_completed

    threads = sum(client.nthreads().values()) or 1
    window = max(2, TASKS_PER_THREAD * threads)
    run = uuid.uuid4().hex
    pending = iter(chunks)

    where = {}

    def submit(chunk):
        stream, index = chunk
        future = client.submit(run_chunk, task, stream, index, task.chunk_size,
                               key=f"nedyn-envelope-{run}-{stream}-{index}")
        where[future.key] = chunk
        return future

    in_flight = {submit(c) for c in itertools.islice(pending, window)}
    arrivals = as_completed(list(in_flight))
    try:
        for future in arrivals:
            reduction.add(*where.pop(future.key), future.result())
            in_flight.discard(future)
            future.release()
            step()
            following = next(pending, None)
            if following is not None:
                future = submit(following)
                in_flight.add(future)
                arrivals.add(future)
    except BaseException:
        client.cancel(list(in_flight))
        raise
