"""The README's speed tables are the rendering of the benchmarks' result files, and nothing else."""

import importlib.util
import json
import os

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..")


def _module(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "benchmarks", f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


render_readme = _module("render_readme")

RESULT = {"name": "demo", "date": "2026-01-02", "machine": {"cpu": "Some CPU", "cores": 2},
          "versions": {"nedyn": "0.1.0", "numpy": "2.0", "numba": "0.60", "pinocchio": None}, "arguments": [],
          "figures": {"call vs rnea": {"nedyn": 1.5e-6, "other": 1e-6, "ratio": 1.5, "range": [1.4, 1.6],
                                       "target": 1.2},
                      "step": {"value": 3.3e-6, "unit": "s", "target": 8e-6, "at_least": False},
                      "speed-up": {"value": 1.08, "unit": "x", "target": 1.6, "at_least": True},
                      "just over": {"value": 1.3004, "unit": "x", "target": 1.3},
                      "operations": {"value": 848, "unit": "", "target": 1000}}}
TEXT = "intro\n<!-- speed:demo:begin -->\nstale\n<!-- speed:demo:end -->\nafter\n"


def test_readme_tables_are_the_rendering():
    assert render_readme.main(["--check"]) == 0, "run python benchmarks/render_readme.py and commit README.md"


def test_every_benchmark_has_its_results_file():
    scripts = {name[len("bench_"):-len(".py")] for name in os.listdir(os.path.join(ROOT, "benchmarks"))
               if name.startswith("bench_") and name.endswith(".py")}
    assert scripts <= set(render_readme.load_results())


def test_results_files_follow_the_schema():
    for name, result in render_readme.load_results().items():
        assert result["name"] == name and result["figures"]
        assert set(result["machine"]) == {"cpu", "cores"} and result["machine"]["cores"] >= 1
        assert set(result["versions"]) == {"nedyn", "numpy", "numba", "pinocchio"}
        for label, figure in result["figures"].items():
            assert "ratio" in figure or {"value", "unit"} <= set(figure), (name, label)


def test_rendering_replaces_the_block_and_marks_missed_targets():
    out = render_readme.render(TEXT, {"demo": RESULT})
    assert out.startswith("intro\n<!-- speed:demo:begin -->\n") and out.endswith("<!-- speed:demo:end -->\nafter\n")
    assert "stale" not in out and "Some CPU (2 cores)" in out and "pinocchio" not in out
    assert "| call vs rnea | **1.5× (1.4–1.6): 1.5 µs vs 1 µs, missed** | ≤ 1.2× |" in out
    assert "| step | 3.3 µs | ≤ 8 µs |" in out
    assert "| speed-up | **1.08×, missed** | ≥ 1.6× |" in out
    assert "| just over | **1.3004×, missed** | ≤ 1.3× |" in out
    assert "| operations | 848 | ≤ 1,000 |" in out


def test_check_fails_on_a_changed_figure(tmp_path, monkeypatch):
    folder = tmp_path / "results"
    folder.mkdir()
    (folder / "demo.json").write_text(json.dumps(RESULT))
    readme = tmp_path / "README.md"
    readme.write_text(render_readme.render(TEXT, render_readme.load_results(folder)))
    monkeypatch.setattr(render_readme, "README", readme)
    monkeypatch.setattr(render_readme, "RESULTS", folder)
    assert render_readme.main(["--check"]) == 0
    changed = json.loads(json.dumps(RESULT))
    changed["figures"]["step"]["value"] = 9e-6
    (folder / "demo.json").write_text(json.dumps(changed))
    assert render_readme.main(["--check"]) == 1


def test_a_block_without_results_and_results_without_a_block_are_refused():
    with pytest.raises(ValueError, match="without results"):
        render_readme.render(TEXT, {})
    with pytest.raises(ValueError, match="without a block"):
        render_readme.render("no blocks\n", {"demo": RESULT})
