"""The structure of the code, read from its own imports (issue 35).

- The ground imports no stage: no file under ``burrow/`` imports a stage package.
- No import circle between the project's modules (every import counts, a late one
  inside a function too: it keeps Python happy, not the layering).
- No Python module over 600 lines.

The checks are functions of a folder, so the last test runs them on a small bad
tree and sees each of them fail.
"""
from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
GROUND = "burrow"
STAGE_PACKAGES = frozenset({"meshes", "discrepancy", "sample", "study", "sweep", "cycle",
                            "calibration", "postprocess"})
MAX_LINES = 600
#: folders that hold no code of the project (besides every hidden one: .venv, .git, .snakemake)
SKIP_DIRS = frozenset({"results", "__pycache__", "build", "dist"})


def python_files(root: Path) -> list[Path]:
    """The project's Python files below ``root``."""
    out = []
    for f in sorted(root.rglob("*.py")):
        parts = f.relative_to(root).parts[:-1]
        if not any(p.startswith(".") or p in SKIP_DIRS or p.endswith(".egg-info") for p in parts):
            out.append(f)
    return out


def module_name(root: Path, f: Path) -> str:
    """The dotted name of a file: its package path (folders with __init__.py), else its folder path
    (tests.test_x: tests/ is no package, pytest puts it on the path)."""
    parts = f.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _package(name: str, f: Path) -> str:
    """The package a module's relative imports start from."""
    return name if f.name == "__init__.py" else name.rpartition(".")[0]


def _resolve(target: str, modules: dict) -> str | None:
    """The project module an import of ``target`` loads (its longest known prefix), or None."""
    parts = target.split(".")
    for k in range(len(parts), 0, -1):
        cand = ".".join(parts[:k])
        if cand in modules:
            return cand
    return None


def imports_of(f: Path, name: str, modules: dict) -> set[str]:
    """The project modules that file ``f`` (module ``name``) imports, at any depth of its code."""
    pkg = _package(name, f)
    # a folder that is no package is on the path itself (tests/): its files import each other by bare name
    local = "" if (f.parent / "__init__.py").exists() else pkg
    found = set()

    def add(targets: list[str], bare: bool) -> None:
        """The first of ``targets`` that is a module, else the first known prefix of one (its package)."""
        cands = [c for t in targets for c in ([f"{local}.{t}"] if bare and local else []) + [t]]
        hit = next((c for c in cands if c in modules), None) or next(
            (h for h in (_resolve(c, modules) for c in cands) if h is not None), None)
        if hit is not None:
            found.add(hit)

    for node in ast.walk(ast.parse(f.read_text(), str(f))):
        if isinstance(node, ast.Import):
            for a in node.names:
                add([a.name], bare=True)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".") if pkg else []
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            for a in node.names:   # from pkg import submodule, or a name defined in pkg
                add([f"{mod}.{a.name}" if mod else a.name] + ([mod] if mod else []), bare=not node.level)
    found.discard(name)
    return found


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the project modules it imports."""
    files = {module_name(root, f): f for f in python_files(root)}
    return {name: imports_of(f, name, files) for name, f in files.items()}


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every import circle: one list per strongly connected set of two or more modules, as a path
    through it that returns to its start (Tarjan, then a shortest way round)."""
    index, low, on, stack, sccs = {}, {}, set(), [], []

    def visit(v):
        work = [(v, iter(sorted(graph.get(v, ()))))]
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        while work:
            node, it = work[-1]
            for w in it:
                if w not in graph:
                    continue
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on:
                    low[node] = min(low[node], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    scc = set()
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        scc.add(w)
                        if w == node:
                            break
                    if len(scc) > 1:
                        sccs.append(scc)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    cycles = []
    for scc in sccs:
        start = min(scc)
        prev, frontier = {start: None}, [start]
        path = None
        while frontier and path is None:   # breadth first, inside the circle, back to start
            nxt = []
            for v in frontier:
                for w in sorted(graph[v] & scc):
                    if w == start:
                        path = [v]
                        while prev[path[-1]] is not None:
                            path.append(prev[path[-1]])
                        path = path[::-1]
                        break
                    if w not in prev:
                        prev[w] = v
                        nxt.append(w)
                if path is not None:
                    break
            frontier = nxt
        cycles.append({"members": sorted(scc), "path": path + [start]})
    return cycles


def ground_imports_of_stages(root: Path) -> list[str]:
    """'file: module' for every import of a stage package by a file under the ground."""
    files = {module_name(root, f): f for f in python_files(root)}
    out = []
    for name in sorted(files):
        if name.split(".")[0] != GROUND:
            continue
        out += [f"{files[name].relative_to(root)}: {m}" for m in sorted(imports_of(files[name], name, files))
                if m.split(".")[0] in STAGE_PACKAGES]
    return out


def long_modules(root: Path, limit: int = MAX_LINES) -> list[str]:
    out = []
    for f in python_files(root):
        n = len(f.read_text().splitlines())
        if n > limit:
            out.append(f"{f.relative_to(root)}: {n} lines")
    return out


def _describe(cycles: list[dict]) -> str:
    return "\n".join(f"{len(c['members'])} modules: {' -> '.join(c['path'])} (members: {', '.join(c['members'])})"
                     for c in cycles)


# ------------------------------------------------------------------ the project
def test_the_ground_imports_no_stage():
    found = ground_imports_of_stages(REPO)
    assert not found, "burrow/ imports a stage:\n" + "\n".join(found)


def test_no_import_circle():
    cycles = import_cycles(import_graph(REPO))
    assert not cycles, "import circles:\n" + _describe(cycles)


def test_no_module_over_600_lines():
    found = long_modules(REPO)
    assert not found, f"modules over {MAX_LINES} lines:\n" + "\n".join(found)


def test_the_graph_sees_the_project():
    """The graph holds the stages' modules and their imports, late ones included."""
    g = import_graph(REPO)
    assert {"burrow.config", "discrepancy.workflow", "sample.prepare", "tests.test_structure"} <= set(g)
    assert "discrepancy.fits" in g["discrepancy.adaptive"]          # from .fits import fit
    assert "discrepancy.report" in g["discrepancy.workflow"]        # imported inside run_all
    assert "burrow.config" in g["tests.test_discrepancy"]           # from burrow import config
    assert "burrow.triaxial" in g["discrepancy.__main__"]           # a package: burrow/triaxial/__init__.py


# ------------------------------------------------------------------ a bad tree
def _write(root: Path, rel: str, text: str) -> None:
    p = root / rel
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)


def test_the_checks_fail_on_a_bad_tree(tmp_path):
    _write(tmp_path, "burrow/__init__.py", "")
    _write(tmp_path, "burrow/base.py", "import math\n")
    _write(tmp_path, "discrepancy/__init__.py", "")
    _write(tmp_path, "discrepancy/a.py", "from . import b\n")
    _write(tmp_path, "discrepancy/b.py", "def f():\n    from burrow import base\n")
    _write(tmp_path, "tests/conftest.py", "")
    _write(tmp_path, "burrow/sub/__init__.py", "from burrow.sub import c\n")
    _write(tmp_path, "burrow/sub/c.py", "from .. import base\n")
    _write(tmp_path, "tests/test_x.py", "import conftest\nfrom discrepancy.a import b\n")
    _write(tmp_path, ".venv/lib/big.py", "x = 1\n" * 700)    # not the project's
    _write(tmp_path, "results/run/big.py", "x = 1\n" * 700)
    g = import_graph(tmp_path)
    assert g["tests.test_x"] == {"tests.conftest", "discrepancy.a"}
    assert g["discrepancy.b"] == {"burrow.base"}
    assert g["burrow.sub"] == {"burrow.sub.c"} and g["burrow.sub.c"] == {"burrow.base"}
    assert not ground_imports_of_stages(tmp_path) and not import_cycles(g) and not long_modules(tmp_path)

    # the ground imports a stage, late, inside a function
    _write(tmp_path, "burrow/base.py", "import math\n\n\ndef g():\n    import discrepancy.a\n")
    assert ground_imports_of_stages(tmp_path) == ["burrow/base.py: discrepancy.a"]
    # ... which closes a circle of three: a -> b -> burrow.base -> a
    cycles = import_cycles(import_graph(tmp_path))
    assert [c["members"] for c in cycles] == [["burrow.base", "discrepancy.a", "discrepancy.b"]]
    assert cycles[0]["path"] == ["burrow.base", "discrepancy.a", "discrepancy.b", "burrow.base"]
    assert "burrow.base -> discrepancy.a -> discrepancy.b -> burrow.base" in _describe(cycles)
    # a circle of two through relative imports, beside it
    _write(tmp_path, "sweep/__init__.py", "")
    _write(tmp_path, "sweep/p.py", "from .q import h\n")
    _write(tmp_path, "sweep/q.py", "from sweep import p\n")
    assert sorted(c["members"] for c in import_cycles(import_graph(tmp_path))) == [
        ["burrow.base", "discrepancy.a", "discrepancy.b"], ["sweep.p", "sweep.q"]]
    # one line too many
    _write(tmp_path, "sweep/long.py", "x = 1\n" * (MAX_LINES + 1))
    assert long_modules(tmp_path) == [f"sweep/long.py: {MAX_LINES + 1} lines"]
    _write(tmp_path, "sweep/long.py", "x = 1\n" * MAX_LINES)
    assert not long_modules(tmp_path)
