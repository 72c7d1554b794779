"""The benchmarks' figures as files: ``benchmarks/results/NAME.json`` with the machine, the date and the versions.

Schema: ``{"name", "figures", "machine": {"cpu", "cores"}, "date", "versions": {"nedyn", "numpy", "numba",
"pinocchio"}}``; a package that is not installed has the version None.
"""

import datetime
import json
import os
import pathlib
import platform
from importlib.metadata import PackageNotFoundError, version

RESULTS = pathlib.Path(__file__).resolve().parent / "results"


def _cpu():
    """The CPU's model name (``platform.processor()`` is empty on many Linux systems)."""
    name = platform.processor()
    if name and name not in ("x86_64", "aarch64", "arm64", "i386"):
        return name
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return name or platform.machine()


def _version(package):
    try:
        return version(package)
    except PackageNotFoundError:
        return None


def write_results(name: str, figures: dict) -> pathlib.Path:
    """Write ``figures`` (JSON-serialisable) to ``benchmarks/results/<name>.json``; return the path."""
    import nedyn

    record = {
        "name": name,
        "figures": figures,
        "machine": {"cpu": _cpu(), "cores": os.cpu_count()},
        "date": datetime.date.today().isoformat(),
        "versions": {"nedyn": nedyn.__version__, "numpy": _version("numpy"), "numba": _version("numba"),
                     "pinocchio": _version("pin") or _version("pinocchio")},
    }
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / f"{name}.json"
    path.write_text(json.dumps(record, indent=2, sort_keys=False) + "\n", encoding="utf-8")
    return path
