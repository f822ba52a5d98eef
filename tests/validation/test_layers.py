"""The package's layers (docs/architecture.md): an import graph of the whole tree from the code's own import
statements, held to the layer order; no circle, no import upward, nothing in validation imports reports, and
a function-local import only of an optional heavy package, each with its reason."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("rft_model", "fmu", "validation", "reports")
#: The layers, lowest first: a module may import its own layer and those below it, never above.
LAYERS = ("rft_model", "fmu", "validation.paths", "validation.spec", "validation.analysis", "validation.records",
          "validation.run", "validation.studies", "validation.job", "validation.__main__")
#: reports renders what the job and the studies wrote: it reads through these, and nothing imports it.
REPORTS_MAY_IMPORT = ("rft_model", "fmu", "validation.paths", "validation.spec", "validation.analysis",
                      "validation.records", "reports")
#: Packages that may be imported inside a function, and why (each is optional or heavy at start-up).
LOCAL_IMPORTS_ALLOWED = {
    "distributed": "only a --dask run needs a scheduler's client (validation.job.execute)",
    "matplotlib": "the figures' backend is chosen before pyplot is imported",
    "libcosimpy": "an importer of the FMU tests, optional on machines without its wheel",
    "ecospy": "an importer of the FMU tests, optional on machines without its wheel",
    "fmpy": "the FMU's importer: loaded where an FMU runs, not at every start of the CLI",
}


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in (REPO / pkg).rglob("*.py"):
            parts = list(p.relative_to(REPO).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
    return out


MODULES = _modules()


def _resolve(mod: str, path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _edges():
    """(importer, imported project module, line, inside a function) for every import statement."""
    out = []
    for mod, path in MODULES.items():
        tree = ast.parse(path.read_text(), str(path))
        local = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
                 for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(mod, path, node)
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]
            else:
                continue
            for t in targets:
                out.append((mod, t, node.lineno, id(node) in local))
    return out


EDGES = _edges()


def _layer(mod: str) -> int:
    return max(i for i, name in enumerate(LAYERS) if mod == name or mod.startswith(name + "."))


def test_no_import_circle():
    graph = {m: set() for m in MODULES}
    for a, b, _, _ in EDGES:
        if b in MODULES and b != a:
            graph[a].add(b)
    index, low, stack, on, circles = {}, {}, [], set(), []

    def visit(v):                                  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert circles == []


def test_imports_follow_the_layer_order():
    upward = []
    for a, b, line, _ in EDGES:
        if b not in MODULES or a.startswith("reports"):
            continue
        if b.startswith("reports"):
            upward.append(f"{a}:{line} imports {b} (nothing in validation imports reports)")
        elif _layer(b) > _layer(a):
            upward.append(f"{a}:{line} imports {b}, a higher layer")
    assert upward == []


def test_reports_read_only_the_records():
    bad = [f"{a}:{line} imports {b}" for a, b, line, _ in EDGES
           if a.startswith("reports") and b in MODULES and not b.startswith(REPORTS_MAY_IMPORT)]
    assert bad == []


def test_function_local_imports_only_for_optional_heavy_packages():
    bad = [f"{a}:{line} imports {b} inside a function" for a, b, line, local in EDGES
           if local and b.split(".")[0] not in LOCAL_IMPORTS_ALLOWED]
    assert bad == []


@pytest.mark.parametrize("pkg", ["rft_model"])
def test_the_model_names_no_reference_data(pkg):
    hits = [str(p.relative_to(REPO)) for p in (REPO / pkg).rglob("*.py") if "reference-data" in p.read_text()]
    assert hits == []


def test_tests_import_no_command_line_module():
    bad = []
    for p in (REPO / "tests").rglob("*.py"):
        for node in ast.walk(ast.parse(p.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            bad += [f"{p.relative_to(REPO)}: {n}" for n in names if n.endswith("__main__")]
    assert bad == []
