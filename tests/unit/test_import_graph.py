"""Static import graph of the package: no cycles, layers depend downward (docs/architecture.md).

Every ``import`` / ``from … import`` of a raildyn module is read from the source with
:mod:`ast` — at module level and inside functions alike (a lazy import is a dependency too),
except under ``if TYPE_CHECKING:``. Importing a submodule runs its package's ``__init__``; that
is Python's mechanics, not a dependency of the submodule's code, and is not an edge here.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGE = SRC / "raildyn"

# Layers, bottom first, as docs/architecture.md states them; a module belongs to the layer of
# its longest matching prefix.
LAYERS = (
    ("base", ("raildyn.errors", "raildyn.threads", "raildyn.progress", "raildyn.tabular",
              "raildyn.spec.schema")),
    ("laws", ("raildyn.contact", "raildyn.track.spectra", "raildyn.track.irregularities",
              "raildyn.model.laws")),
    ("description", ("raildyn.spec", "raildyn.track.spec", "raildyn.lateral.spec")),
    ("model", ("raildyn.model", "raildyn.lateral.assembly", "raildyn.track")),
    ("indicators", ("raildyn.indicators",)),
    ("results", ("raildyn.results",)),
    ("analyses", ("raildyn.linear", "raildyn.simulation", "raildyn.nonlinear_stability",
                  "raildyn.studies", "raildyn.optimisation", "raildyn.lateral")),
    ("assessment", ("raildyn.assessment",)),
    ("api", ("raildyn",)),
    ("presentation", ("raildyn.plotting", "raildyn.report", "raildyn.cli", "raildyn.demo")),
)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _scopes(tree) -> dict[int, tuple[str, bool]]:
    """Import node id → (innermost enclosing function's name, whether it is a method);
    module-level imports are absent. Imports under ``if TYPE_CHECKING:`` map to ("", False)
    and are skipped."""
    out: dict[int, tuple[str, bool]] = {}

    def walk(node, scope, in_class):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                out.update({id(n): ("", False) for n in ast.walk(child)})
                continue
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                walk(child, (child.name, in_class), False)
            elif isinstance(child, ast.ClassDef):
                walk(child, scope, True)
            else:
                if isinstance(child, (ast.Import, ast.ImportFrom)) and scope is not None:
                    out.setdefault(id(child), scope)
                walk(child, scope, in_class)

    walk(tree, None, False)
    return out


def import_edges() -> list[tuple[str, str, int, tuple[str, bool] | None]]:
    """(importer, imported module, line, enclosing (function, is method) or None at module
    level) for every raildyn import."""
    mods = _modules()
    edges = []
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        scopes = _scopes(tree)
        for node in ast.walk(tree):
            scope = scopes.get(id(node))
            if scope == ("", False):
                continue
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in mods else mod
                           for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            for target in targets:
                if not (target == "raildyn" or target.startswith("raildyn.")):
                    continue
                while target not in mods and "." in target:
                    target = target.rsplit(".", 1)[0]
                if target != name:
                    edges.append((name, target, node.lineno, scope))
    return edges


def layer_of(module: str) -> int:
    best, best_len = None, -1
    for rank, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best_len:
                best, best_len = rank, len(p)
    return best


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (a list of nodes, first repeated last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_the_scan_sees_lazy_and_relative_imports():
    """The scan is what the other tests rest on: it must see a function-level relative import
    (the nonlinear-stability methods' executor) and a module-level one."""
    edges = {(a, b, scope) for a, b, _, scope in import_edges()}
    assert ("raildyn.nonlinear_stability.methods", "raildyn.studies.executors",
            ("bifurcation_diagram", False)) in edges
    assert ("raildyn.simulation.system", "raildyn.simulation.nonlinear", None) in edges
    assert ("raildyn.results.simulation", "raildyn.plotting.simulation", ("plot", True)) in edges
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _find_cycle({"a": {"b"}, "b": set()}) is None


def test_every_module_has_a_layer():
    missing = [m for m in _modules() if layer_of(m) is None]
    assert not missing


def test_no_import_cycles_not_even_inside_functions():
    edges = import_edges()
    graph: dict[str, set[str]] = {}
    where = {}
    for a, b, line, _ in edges:
        if a == "raildyn" or b == "raildyn":
            continue            # the package's own namespace: the public API re-exports
        graph.setdefault(a, set()).add(b)
        where.setdefault((a, b), line)
    cycle = _find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(
        f"{a} (line {where[(a, b)]})" for a, b in zip(cycle, cycle[1:])) + f" -> {cycle[-1]}"


DRAWING_METHODS = ("plot", "save_figures", "write")
"""Methods through which a result or data object draws itself (``.plot()``, ``.plot_psd()``,
``.save_figures()``, ``.write()`` of data and figures): each imports the plotting layer inside
the method — the one dependency allowed upwards (docs/architecture.md)."""


def _drawing_hook(target: str, scope) -> bool:
    if scope is None or not scope[1] or not target.startswith("raildyn.plotting."):
        return False
    return scope[0] in DRAWING_METHODS or scope[0].startswith("plot_")


def test_layers_depend_downward_only():
    up = [f"{a}:{line} imports {b} ({LAYERS[layer_of(a)][0]} -> {LAYERS[layer_of(b)][0]})"
          for a, b, line, scope in import_edges()
          if layer_of(b) > layer_of(a) and not _drawing_hook(b, scope)]
    assert not up, "upward imports:\n" + "\n".join(sorted(up))
