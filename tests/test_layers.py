"""The layers of ROAD, read off every module's imports (ast, no import is executed).

From the bottom: ``msgs_json`` (contracts) -> ``road_runtime`` (ROS plumbing, executor choice,
atomic files, child processes) -> the cores and node packages -> ``road`` (CLI, launcher, benches,
demo, the graphs that commands assemble). Nothing below ``road`` imports it, and the top-level
packages import each other without a cycle. Lazy imports inside functions count like any other.
"""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CLI_PACKAGE = "road"
PACKAGE_FOLDERS = {
    "msgs_json": "msgs_json",
    "road_runtime": "ros_ws/road_runtime",
    "kg": "kg",
    "road_sim_node": "road_sim_node",
    "road_judge_node": "road_judge_node",
    "road_policy_node": "road_policy_node",
    CLI_PACKAGE: "ros_ws/road",
}
"""Top-level package -> its folder in the repository."""
MAY_IMPORT = {"msgs_json": set(), "road_runtime": {"msgs_json"}}
"""The two bottom layers, and the only ROAD packages each of them may import."""


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in one file; a relative import is skipped,
    since it cannot leave its own package."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
    return sorted(found)


def package_imports(repo: Path = REPO) -> dict[str, dict[str, list[str]]]:
    """package -> {other ROAD package it imports -> ['file:line', ...]}."""
    graph: dict[str, dict[str, list[str]]] = {}
    for package, folder in PACKAGE_FOLDERS.items():
        edges = graph.setdefault(package, {})
        for path in sorted((repo / folder).rglob("*.py")):
            for line, module in imported_modules(path):
                top = module.split(".")[0]
                if top in PACKAGE_FOLDERS and top != package:
                    edges.setdefault(top, []).append(f"{path.relative_to(repo)}:{line}")
    return graph


def layer_violations(repo: Path = REPO) -> list[str]:
    """Every import that points up: the CLI package imported from below it, or a bottom layer
    importing more than it may."""
    problems = []
    for package, edges in package_imports(repo).items():
        for target, places in sorted(edges.items()):
            if package != CLI_PACKAGE and target == CLI_PACKAGE:
                problems += [f"{place} imports the CLI package {CLI_PACKAGE!r} from {package}" for place in places]
            elif package in MAY_IMPORT and target not in MAY_IMPORT[package]:
                problems += [f"{place}: {package} may import only {sorted(MAY_IMPORT[package]) or 'no ROAD package'}, "
                             f"not {target}" for place in places]
    return problems


def import_cycle(graph: dict[str, dict[str, list[str]]]) -> list[str] | None:
    """One cycle of packages (first package repeated at the end) with the import that closes each
    step, or None when the package graph is acyclic."""
    state: dict[str, str] = {}  # package -> "open" while on the path, "done" once all its paths are seen
    path: list[str] = []

    def visit(package: str) -> list[str] | None:
        state[package] = "open"
        path.append(package)
        for target in sorted(graph.get(package, {})):
            if state.get(target) == "open":
                loop = path[path.index(target):] + [target]
                return [f"{a} -> {b} ({graph[a][b][0]})" for a, b in zip(loop, loop[1:])]
            if target not in state:
                found = visit(target)
                if found:
                    return found
        path.pop()
        state[package] = "done"
        return None

    for package in sorted(graph):
        if package not in state:
            found = visit(package)
            if found:
                return found
    return None


def test_nothing_below_the_cli_imports_it_and_the_bottom_layers_stay_at_the_bottom():
    problems = layer_violations()
    assert not problems, "imports that point up:\n  " + "\n  ".join(problems)


def test_the_top_level_packages_import_each_other_without_a_cycle():
    cycle = import_cycle(package_imports())
    assert cycle is None, "import cycle between top-level packages:\n  " + "\n  ".join(cycle)


def test_the_checks_see_an_upward_import_and_a_cycle(tmp_path):
    """The two checks above on a small tree with one of each: they must name both, lazy imports
    inside functions included."""
    for folder in PACKAGE_FOLDERS.values():
        (tmp_path / folder).mkdir(parents=True, exist_ok=True)
    (tmp_path / "road_judge_node" / "dataset.py").write_text(
        "def drivers():\n    from road_policy_node.scripted import ScriptedDriver\n")
    (tmp_path / "road_policy_node" / "train.py").write_text("import numpy\nfrom road import atomic\n"
                                                            "from road_judge_node.node import JudgeNode\n")
    (tmp_path / "ros_ws" / "road_runtime" / "atomic.py").write_text("from kg import model\n")
    (tmp_path / "ros_ws" / "road" / "cli.py").write_text("from . import launch\n")

    problems = layer_violations(tmp_path)
    assert problems == ["ros_ws/road_runtime/atomic.py:1: road_runtime may import only ['msgs_json'], not kg",
                        "road_policy_node/train.py:2 imports the CLI package 'road' from road_policy_node"]
    assert import_cycle(package_imports(tmp_path)) == [
        "road_judge_node -> road_policy_node (road_judge_node/dataset.py:2)",
        "road_policy_node -> road_judge_node (road_policy_node/train.py:3)"]
