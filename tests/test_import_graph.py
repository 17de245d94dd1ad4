"""Structure: the Python package ``swimkit`` has no import cycle and never imports ``studies/``, and the
stages keep their order where it matters: ``swimkit.distil`` imports neither ``swimkit.gait``,
``swimkit.runtime`` nor ``swimkit.evaluate``, and ``swimkit.gait`` never imports ``swimkit.evaluate``.

Every ``import`` / ``from ... import`` statement in ``training/swimkit/**/*.py`` (function-level ones
included) is read with ``ast`` and resolved to the package module it loads; the module graph must be
acyclic.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "training" / "swimkit"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported(path: Path, known: set[str]) -> set[str]:
    """The package modules (and foreign top-level names) that ``path`` imports."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()

    def add(target: str) -> None:
        while target and target not in known and "." in target:  # a name defined in a module
            target = target.rpartition(".")[0]
        found.add(target)

    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([base] if base else []))
            for alias in node.names:
                add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base)
    return found


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a path that starts and ends at the same node, or None."""
    state: dict[str, int] = {}  # 1 = on the current path, 2 = done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def imports_by_module() -> dict[str, set[str]]:
    """Every package module -> everything it imports (package modules and foreign names)."""
    files = sorted(PACKAGE.rglob("*.py"))
    known = {module_name(p) for p in files}
    return {module_name(p): imported(p, known) for p in files}


def package_graph() -> dict[str, set[str]]:
    every = imports_by_module()
    return {m: {d for d in deps if d in every and d != m} for m, deps in every.items()}


def test_the_cycle_finder_finds_cycles():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_the_graph_sees_relative_and_function_level_imports():
    graph = package_graph()
    assert "swimkit.gait.ppo" in graph["swimkit.gait.train"]          # from .ppo import PPO
    assert "swimkit.gait.export" in graph["swimkit.gait.train"]       # inside train()
    assert "swimkit.gait.cli" in graph["swimkit.cli"]                 # from swimkit.gait.cli import ...


def test_package_has_no_import_cycle():
    cycle = find_cycle(package_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_package_never_imports_the_studies():
    bad = sorted(m for m, deps in imports_by_module().items() if any(d == "studies" or d.startswith("studies.") for d in deps))
    assert not bad, f"modules importing studies/: {bad}"


def _reaches(module_prefix: str, stages: tuple[str, ...]) -> dict[str, list[str]]:
    """Each module under ``module_prefix`` -> the imports it makes of any of ``stages`` (function-level ones
    included), for those that make one."""
    found = {}
    for m, deps in imports_by_module().items():
        if m == module_prefix or m.startswith(module_prefix + "."):
            bad = sorted(d for d in deps if any(d == s or d.startswith(s + ".") for s in stages))
            if bad:
                found[m] = bad
    return found


def test_distil_never_imports_the_gait_stage_the_runtime_or_the_evaluation():
    """The distillation stage trains on datasets: rolling out the teacher and running the controllers in
    the runtime is the evaluation stage's (which imports distil, not the reverse)."""
    bad = _reaches("swimkit.distil", ("swimkit.gait", "swimkit.runtime", "swimkit.evaluate"))
    assert not bad, f"distil imports: {bad}"


def test_gait_never_imports_the_evaluation_stage():
    """The evaluation stage judges gait policies and imports the gait stage; gait's own commands that judge
    get the evaluations handed in (``swimkit.gait.cli.Judges``)."""
    bad = _reaches("swimkit.gait", ("swimkit.evaluate",))
    assert not bad, f"gait imports: {bad}"
