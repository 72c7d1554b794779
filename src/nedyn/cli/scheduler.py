"""The Dask side of ``nedyn envelope``: a scheduler address checked at once, a client bounded by ``--timeout``
whatever answers, and no more local workers than this machine holds."""

from __future__ import annotations

import re
import threading

from nedyn.cli.common import CLIError
from nedyn.errors import excerpt


def check_workers(workers: int) -> None:
    """--workers: at least 1, and no more than the CPUs and the memory here hold (a LocalCluster of them)."""
    from nedyn.design.envelope_dask import largest_local_cluster

    if workers < 1:
        raise CLIError(f"--workers: expected at least 1, got {workers}")
    fit, why = largest_local_cluster()
    if workers > fit:
        most = f"at most {fit}" if fit else "not even one fits"
        raise CLIError(f"--workers: {workers} local workers do not fit here: {most} ({why})")


# tcp://HOST:PORT (the scheme may be left out: tcp), HOST a name, an IPv4 address or an [IPv6] one
_ADDRESS = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})")


def check_address(address: str) -> None:
    """CLIError at once for text that is no scheduler address (rather than a wait and "no scheduler answered")."""
    match = _ADDRESS.fullmatch(address)
    if match is None or not 0 < int(match.group(1)) < 65536:
        raise CLIError(f"--scheduler {excerpt(address)}: not a scheduler address; expected tcp://HOST:PORT "
                       "(tls://, ws://, wss:// or ucx:// likewise; without a scheme, tcp)")


def client(distributed, address, timeout):
    """A distributed.Client of the scheduler at ``address``, or a CLIError within ``timeout`` s, whatever answers.

    distributed waits without end on a server that accepts and never replies, and fails with any exception
    on one that replies with something else (an HTTP server: a MemoryError for a 3 EiB frame; a bad frame
    header: struct.error); the client is made in a thread that is abandoned when it does not finish."""
    box = {}

    def connect():
        try:
            box["client"] = distributed.Client(address, timeout=timeout)
        except BaseException as exc:       # reported below, in the command's thread
            box["error"] = exc

    thread = threading.Thread(target=connect, name="nedyn-connect", daemon=True)
    thread.start()
    thread.join(timeout + 1.0)             # distributed's own timeout, then a second for its error to arrive
    if "client" in box:
        return box["client"]
    exc = box.get("error")
    if exc is None or isinstance(exc, OSError):     # refused, timed out, closed: nothing answered
        raise CLIError(f"--scheduler {address}: no Dask scheduler answered within {timeout:g} s"
                       + (f" ({type(exc).__name__})" if exc is not None else ""))
    detail = (str(exc).splitlines() or [""])[0]
    raise CLIError(f"--scheduler {address}: something answered, but not as a Dask scheduler does "
                   f"({type(exc).__name__}: {detail[:80]}{'...' if len(detail) > 80 else ''})")
