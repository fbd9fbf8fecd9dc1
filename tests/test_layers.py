"""The import contract: layers import downward only, and no module imports itself back.

Every ``import`` and ``from ... import`` of the product's modules (``fowt_mdo/``,
``components/`` installed as ``fowt_mdo.components``, ``recorders/`` as
``fowt_mdo.recorders``) is read from the source, function-level imports included, and
checked against the layers, top to bottom::

    cli  ->  study  ->  optimise  ->  components, recorders  ->  timedomain  ->  physics  ->  constants, data

A module may import its own layer and any layer below it; ``optimise`` may not import
``components`` (it gets the model from the study), ``recorders`` know nothing of
``components`` and ``optimise``; and the graph of module imports has no cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SOURCES = {"fowt_mdo": REPO / "fowt_mdo", "fowt_mdo.components": REPO / "components",
           "fowt_mdo.recorders": REPO / "recorders"}
#: layer of each top-level part of the package: a module may import parts of its rank or lower
RANK = {"fowt_mdo.cli": 6, "fowt_mdo.study": 5, "fowt_mdo.optimise": 4,
        "fowt_mdo.components": 3, "fowt_mdo.recorders": 3, "fowt_mdo.timedomain": 2,
        "fowt_mdo.physics": 1,
        "fowt_mdo.constants": 0, "fowt_mdo.data": 0, "fowt_mdo": 0}
#: imports forbidden although the ranks would allow them: (importer part, imported part)
FORBIDDEN = {("fowt_mdo.optimise", "fowt_mdo.components"),
             ("fowt_mdo.recorders", "fowt_mdo.components"),
             ("fowt_mdo.components", "fowt_mdo.recorders")}


def modules() -> dict:
    """Dotted module name -> source file, for every product module."""
    out = {}
    for package, root in SOURCES.items():
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join([package, *parts])] = path
    return out


def part_of(module: str) -> str:
    """The layer part a module belongs to (longest prefix in RANK)."""
    best = "fowt_mdo"
    for part in RANK:
        if (module == part or module.startswith(part + ".")) and len(part) > len(best):
            best = part
    return best


def imports_of(module: str, path: Path, known: dict) -> set:
    """Product modules imported anywhere in ``path`` (relative imports resolved)."""
    tree = ast.parse(path.read_text(), str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            # ``from a import b`` imports the module a.b where there is one, else a (as
            # import-linter reads it; the package a's __init__ is not counted then)
            names = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base
                     for alias in node.names]
        else:
            continue
        for name in names:
            while name and name not in known:
                name = name.rpartition(".")[0]
            if name and name.startswith("fowt_mdo") and name != module:
                found.add(name)
    return found


@pytest.fixture(scope="module")
def graph() -> dict:
    known = modules()
    return {mod: imports_of(mod, path, known) for mod, path in known.items()}


def test_every_module_belongs_to_a_layer(graph):
    top_level = {m for m in graph if m.count(".") == 1 and part_of(m) == "fowt_mdo"}
    assert top_level <= {"fowt_mdo.constants", "fowt_mdo.data"}, \
        f"modules outside the layers: {sorted(top_level - {'fowt_mdo.constants'})}"


def test_imports_point_down(graph):
    upward = []
    for mod, targets in graph.items():
        src = part_of(mod)
        for target in targets:
            dst = part_of(target)
            if dst == "fowt_mdo":  # the package itself (its __init__)
                continue
            if RANK[dst] > RANK[src] or (src, dst) in FORBIDDEN:
                upward.append(f"{mod} -> {target}")
    assert not upward, "imports against the layers:\n" + "\n".join(sorted(upward))


def test_no_import_cycles(graph):
    """Tarjan's strongly connected components of the module graph: all of size one."""
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def test_the_checker_sees_function_level_and_relative_imports(tmp_path):
    """The reader finds a function-level and a relative import (so the contract can fail)."""
    pkg = tmp_path / "fowt_mdo" / "physics"
    pkg.mkdir(parents=True)
    src = pkg / "waves.py"
    src.write_text("def f():\n    from fowt_mdo.study import spec\n    from . import dynamics\n")
    known = {"fowt_mdo.physics.waves": src, "fowt_mdo.study.spec": src,
             "fowt_mdo.physics.dynamics": src, "fowt_mdo.study": src, "fowt_mdo.physics": src}
    found = imports_of("fowt_mdo.physics.waves", src, known)
    assert found == {"fowt_mdo.study.spec", "fowt_mdo.physics.dynamics"}


def test_every_package_is_installed():
    """Every product package (a folder with ``__init__.py`` under ``fowt_mdo/``,
    ``components/``, ``recorders/``) is in ``pyproject.toml``'s package list: a missing one
    works in an editable checkout and fails a fresh ``pip install .`` (it happened to
    ``fowt_mdo.timedomain``)."""
    import tomllib

    repo = Path(__file__).resolve().parents[1]
    config = tomllib.loads((repo / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    dirs = {"fowt_mdo.components": repo / "components", "fowt_mdo.recorders": repo / "recorders"}
    found = {name for name, path in dirs.items() if (path / "__init__.py").exists()}
    for init in (repo / "fowt_mdo").rglob("__init__.py"):
        rel = init.parent.relative_to(repo)
        found.add(".".join(rel.parts))
    assert found <= listed, f"not in pyproject.toml's packages: {sorted(found - listed)}"
