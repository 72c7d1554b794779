"""The benchmarks' figures as JSON files, ``benchmarks/results/NAME.json``, from which the README's speed
tables are rendered (``benchmarks/render_readme.py``).

A file holds ``{"name", "figures", "machine": {"cpu", "cores"}, "date", "versions": {"nedyn", "numpy",
"numba", "pinocchio"}, "arguments"}``; ``arguments`` are the script's command-line arguments, so a quick
run says so.  ``figures`` maps a row's label to one of

- a ratio: ``{"nedyn": s, "other": s, "ratio": r, "range": [low, high] or null, "target": t or null}``,
  times in seconds (per call or per sample), ``other`` the anchor measured in the same run;
- a value: ``{"value": v, "unit": u, "target": t or null, "at_least": bool}``, ``unit`` ``"s"`` for
  seconds (rendered in the unit that fits), else printed as given (``"x"``, ``"%"``, ``""`` ...).
"""

import datetime
import importlib
import json
import os
import pathlib
import platform
import sys

RESULTS = pathlib.Path(__file__).resolve().parent / "results"
PACKAGES = {"nedyn": "nedyn", "numpy": "numpy", "numba": "numba", "pinocchio": "pinocchio"}


def cpu_name():
    """The CPU's model name from /proc/cpuinfo, else ``platform.processor()``."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def versions():
    """The versions of nedyn, numpy, numba and Pinocchio (None for one not installed)."""
    found = {}
    for key, module in PACKAGES.items():
        try:
            found[key] = importlib.import_module(module).__version__
        except ImportError:
            found[key] = None
    return found


def write_results(name: str, figures: dict) -> pathlib.Path:
    """Write ``figures`` with the machine, the date and the versions to ``benchmarks/results/NAME.json``.

    Parameters
    ----------
    name : str
        The file's name without ``.json`` (the script's name without ``bench_``).
    figures : dict
        The figures, keyed by the row's label (see the module's docstring for a row's form).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    record = {"name": name, "figures": figures,
              "machine": {"cpu": cpu_name(), "cores": os.cpu_count()},
              "date": datetime.date.today().isoformat(), "versions": versions(), "arguments": sys.argv[1:]}
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / f"{name}.json"
    path.write_text(json.dumps(record, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"figures written to {path}")
    return path
