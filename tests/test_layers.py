"""The package's layers: lower layers never import higher ones, and no module imports itself in a circle.

Every ``import`` counts, also those inside functions (a deferred import still ties the modules together).
"""

import ast
from pathlib import Path


SRC = Path(__file__).resolve().parents[1] / "src" / "planargait"
# Each level may import only the levels before it; evaluate and report are peers.
LEVELS = {"gait": 0, "sim": 1, "learn": 2, "evaluate": 3, "report": 3, "pipelines": 4, "sweep": 5, "cli": 6}


def _module_name(path: Path) -> str:
    parts = ["planargait", *path.relative_to(SRC).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _graph() -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in SRC.rglob("*.py")}
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            graph[name] |= {t for t in targets if t in modules and t != name}
    return graph


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LEVELS.get(parts[1]) if len(parts) > 1 else None


def test_lower_layers_never_import_higher_ones():
    bad = [(a, b) for a, targets in _graph().items() for b in targets
           if _layer(a) is not None and _layer(b) is not None and _layer(b) > _layer(a)]
    assert not bad, bad


def _cycles(graph: dict[str, set[str]]) -> list[set[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = set()
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.add(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(component)

    for node in graph:
        if node not in index:
            visit(node)
    return found


def test_no_import_cycles_between_modules():
    graph = _graph()
    packages = {name for name in graph if (SRC / Path(*name.split(".")[1:]) / "__init__.py").is_file()}
    # A package's __init__ only re-exports its modules; cycles through it are not between modules.
    modules_only = {a: {b for b in targets if b not in packages} for a, targets in graph.items() if a not in packages}
    assert _cycles(modules_only) == []
