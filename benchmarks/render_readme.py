"""Render the README's speed tables from the benchmarks' result files (``benchmarks/results/*.json``).

Run: python benchmarks/render_readme.py [--check]
Each table sits between ``<!-- speed:NAME:begin -->`` and ``<!-- speed:NAME:end -->`` in README.md,
NAME the results file's (``bench_NAME.py`` wrote it).  Without ``--check`` the README is rewritten;
with it nothing is written and the exit status is 1 when the README differs from the rendering
(``tests/test_readme_speed.py`` runs that check).
"""

import argparse
import json
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
RESULTS = ROOT / "benchmarks" / "results"
BLOCK = re.compile(r"(<!-- speed:(?P<name>[\w-]+):begin -->\n)(?P<body>.*?)(<!-- speed:(?P=name):end -->)", re.S)


def load_results(folder=None):
    """Every results file in ``folder`` (``benchmarks/results``), by its name."""
    folder = RESULTS if folder is None else folder
    return {path.stem: json.loads(path.read_text(encoding="utf-8")) for path in sorted(folder.glob("*.json"))}


def number(value, digits=3):
    """``value`` to ``digits`` significant digits; from 1,000 up, whole and with thousands separators."""
    return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.{digits}g}"


def seconds(value, digits=3):
    """A time in the unit that fits."""
    for scale, unit in ((1.0, "s"), (1e-3, "ms"), (1e-6, "µs")):
        if abs(value) >= scale:
            return f"{number(value / scale, digits)} {unit}"
    return f"{number(value / 1e-9, digits)} ns"


def amount(value, unit, digits=3):
    if unit == "s":
        return seconds(value, digits)
    if unit == "x":
        return f"{number(value, digits)}×"
    return f"{number(value, digits)} {unit}".rstrip()


def cells(figure):
    """(measured, target) cells of one figure; a missed target makes the measured cell bold."""
    ratio = "ratio" in figure
    unit, value = ("x", figure["ratio"]) if ratio else (figure["unit"], figure["value"])
    target, at_least = figure.get("target"), figure.get("at_least", False)
    met = target is None or (value >= target if at_least else value <= target)
    # a miss that three digits would round onto the target gets more digits
    digits = 3 if met or amount(value, unit) != amount(target, unit) else 6
    measured = amount(value, unit, digits)
    if ratio:
        if figure.get("range"):
            measured += " ({}–{})".format(*(number(x) for x in figure["range"]))
        measured += f": {seconds(figure['nedyn'])} vs {seconds(figure['other'])}"
    if target is None:
        return measured, "—"
    bound = f"{'≥' if at_least else '≤'} {amount(target, unit)}"
    return (measured if met else f"**{measured}, missed**"), bound


def caption(result):
    """The run's script, arguments, date, machine and versions."""
    script = f"benchmarks/bench_{result['name']}.py"
    command = " ".join([script, *result.get("arguments", [])])
    machine = result["machine"]
    versions = ", ".join(f"{key} {value}" for key, value in result["versions"].items() if value is not None)
    return (f"`python {command}`, {result['date']}, {machine['cpu']} ({machine['cores']} cores); {versions}.  "
            "Missed targets in bold.")


def table(result):
    """The markdown of one results file: its caption and a row per figure."""
    lines = [caption(result), "", "| figure | measured | target |", "|---|---|---|"]
    for label, figure in result["figures"].items():
        measured, target = cells(figure)
        lines.append(f"| {label.replace('|', '/')} | {measured} | {target} |")
    return "\n".join(lines) + "\n"


def render(text, results):
    """``text`` with every speed block replaced by the rendering of its results file.

    Raises
    ------
    ValueError
        When a block names no results file, or a results file has no block.
    """
    names = [match.group("name") for match in BLOCK.finditer(text)]
    missing = sorted(set(names) - set(results))
    unused = sorted(set(results) - set(names))
    if missing or unused:
        raise ValueError(f"speed blocks without results: {missing}; results without a block: {unused}")
    return BLOCK.sub(lambda m: m.group(1) + table(results[m.group("name")]) + m.group(4), text)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when README.md differs from the rendering")
    args = parser.parse_args(argv)
    text = README.read_text(encoding="utf-8")
    rendered = render(text, load_results())
    if args.check:
        if rendered != text:
            print("README.md's speed tables differ from benchmarks/results: run python benchmarks/render_readme.py")
            return 1
        return 0
    README.write_text(rendered, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
