"""The import graph of cfdyn: every import, at the top of a module or inside a function (a lazy
import too: it would hide a cycle), read from the sources with ``ast``.

Hypotheses: the modules form no cycle, and no import runs upward through the layers below
(kernels and models, then the response, the analyses, the orbit solvers, the campaigns, the
figures, the API and the command line; docs/model.md "How the code is laid out").  Both
failed on main before issue 22: ``campaign.point`` imported ``api.ModelInstance``,
``orbits.branch`` the campaign store's writer, and the orbits package held four lazy cycles.
"""

import ast
from pathlib import Path

import cfdyn

PACKAGE = Path(cfdyn.__file__).resolve().parent

# lowest first; a module may import its own layer and the ones before it
LAYERS = (
    ("cfdyn", "cfdyn.errors", "cfdyn.validate", "cfdyn.interrupts", "cfdyn.kernel_cache",
     "cfdyn.provenance", "cfdyn.geometry", "cfdyn.params", "cfdyn.excitation",
     "cfdyn.derived", "cfdyn.io"),
    ("cfdyn.integrate", "cfdyn.models"),
    ("cfdyn.response",),
    ("cfdyn.analysis",),
    ("cfdyn.orbits",),
    ("cfdyn.basins",),
    ("cfdyn.rig",),
    ("cfdyn.campaign",),
    ("cfdyn.plotting",),
    ("cfdyn.api", "cfdyn.bench", "cfdyn.studies"),
    ("cfdyn.cli",),
)


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = ("cfdyn", *path.relative_to(PACKAGE).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def import_graph() -> dict[str, set[str]]:
    """``{module: the cfdyn modules it imports}`` (a name imported from a package counts as
    its submodule where it is one)."""
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in modules else mod
                           for a in node.names]
            else:
                continue
            for t in targets:
                while t not in modules and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t in modules and t != name:
                    graph[name].add(t)
    return graph


def _layer(module: str) -> int:
    best, length = None, -1
    for i, names in enumerate(LAYERS):
        for n in names:
            if (module == n or module.startswith(n + ".")) and len(n) > length:
                best, length = i, len(n)
    assert best is not None, f"{module} is in no layer: add it to LAYERS"
    return best


def _cycles(graph) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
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
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_modules_form_no_cycle():
    graph = import_graph()
    assert len(graph) > 80  # the whole package was read
    assert _cycles(graph) == []


def test_no_import_runs_upward():
    graph = import_graph()
    upward = sorted(f"{m} -> {t}" for m, ts in graph.items() for t in ts
                    if _layer(t) > _layer(m))
    assert upward == []


def test_the_checks_see_a_cycle_and_an_upward_import():
    """The checks themselves: a made-up graph with a cycle through two layers fails both."""
    graph = {"cfdyn.orbits.a": {"cfdyn.campaign.b"}, "cfdyn.campaign.b": {"cfdyn.orbits.a"}}
    assert _cycles(graph) == [["cfdyn.campaign.b", "cfdyn.orbits.a"]]
    assert _layer("cfdyn.campaign.b") > _layer("cfdyn.orbits.a")
