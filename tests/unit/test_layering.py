"""The layers: nothing outside ``mjfriction.papers`` imports it (the papers are plugins, reached through
:mod:`mjfriction.registry` and the entry-point group ``mjfriction.plugins``), and no import circle, deferred
imports inside functions included (they hid two: ``loop`` and ``disturbance``, ``friction.base`` and
``friction.stick``)."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[2] / "src" / "mjfriction"


def _imports(path: Path, root: Path = PKG) -> list[str]:
    """Every module a file of the package at ``root`` imports, relative imports resolved against its package
    (module level or not)."""
    package = list(path.relative_to(root.parent).parts[:-1])
    out = []
    for node in _executed(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            mod = ".".join([*base, node.module] if node.module else base)
            out.append(mod)
            out += [f"{mod}.{a.name}" for a in node.names]  # from . import papers
    return out


def _executed(tree: ast.AST):
    """Every node of ``tree`` except those under ``if TYPE_CHECKING:`` (imports for annotations only)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if (
                isinstance(child, ast.If)
                and getattr(child.test, "id", getattr(child.test, "attr", "")) == "TYPE_CHECKING"
            ):
                stack.extend(child.orelse)
                continue
            stack.append(child)


def _modules(root: Path = PKG) -> dict[str, Path]:
    out = {}
    for path in root.rglob("*.py"):
        rel = path.relative_to(root.parent).with_suffix("")
        out[".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)] = path
    return out


def _circles(root: Path = PKG) -> list[list[str]]:
    """The package's import circles (strongly connected groups of modules), module and function level."""
    mods = _modules(root)
    graph = {m: {t for t in _imports(p, root) if t in mods and t != m} for m, p in mods.items()}
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):  # Tarjan's algorithm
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
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circle():
    """Mutation caught: a deferred import that closes a circle (the registry importing a part it registers,
    ``disturbance`` importing ``loop`` for a helper)."""
    assert _circles() == []


def test_no_import_circle_even_for_annotations():
    """Imports for annotations only (``if TYPE_CHECKING:``) close no circle either: the stick solve types its
    laws by a protocol (``friction.modes.StickLaw``), not by importing the base class that calls it. Mutation
    caught: ``friction/stick.py`` importing ``friction.base`` under TYPE_CHECKING again."""
    global _executed
    saved = _executed
    _executed = ast.walk
    try:
        assert _circles() == []
    finally:
        _executed = saved


def test_the_circle_finder_sees_a_deferred_import(tmp_path):
    pkg = tmp_path / "mjfriction"
    pkg.mkdir()
    (pkg / "a.py").write_text("from . import b\n")
    (pkg / "b.py").write_text("def f():\n    from .a import x\n")
    (pkg / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import y\n")
    assert _circles(pkg) == [["mjfriction.a", "mjfriction.b"]]


def test_no_module_outside_papers_imports_papers():
    """Mutation caught: a generic module importing a paper's package or its registry (as runner.py, the
    sweeps, the CLI, the report and the computed-torque controller did)."""
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        if "papers" in path.relative_to(PKG).parts:
            continue
        for mod in _imports(path):
            if mod == "mjfriction.papers" or mod.startswith("mjfriction.papers."):
                bad.append(f"{path.relative_to(PKG)} imports {mod}")
    assert not bad, bad


def test_the_checker_sees_relative_and_absolute_imports(tmp_path):
    """The parser itself: ``from .papers import registry``, ``from ..papers.p4 import x`` and
    ``import mjfriction.papers.p1`` are all seen (so the test above can fail)."""
    pkg = tmp_path / "mjfriction"
    (pkg / "sweep").mkdir(parents=True)
    samples = {pkg / "a.py": "from .papers import registry\n", pkg / "sweep" / "b.py": "from ..papers.p4 import x\n",
               pkg / "c.py": "import mjfriction.papers.p1\n"}
    for f, text in samples.items():
        f.write_text(text)
        assert any(m.startswith("mjfriction.papers") for m in _imports(f, pkg)), (f, _imports(f, pkg))


def test_a_module_added_to_a_parts_package_registers_itself(tmp_path, monkeypatch):
    """Adding a controller (or law, observer, plant) is adding its module: the package imports every module
    it holds (registry.import_package_modules), so the module's decorator runs. Mutation caught: the
    packages importing only the modules their __init__ names (a new part silently unknown)."""
    import sys

    from mjfriction import registry

    pkg = tmp_path / "labparts"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from mjfriction.registry import import_package_modules\n"
                                     "import_package_modules(__name__, __path__)\n")
    (pkg / "my_pd.py").write_text(
        "from mjfriction.controllers.base import Controller\n"
        "from mjfriction.registry import register_controller\n"
        "@register_controller()\nclass LabPD(Controller):\n    name = 'lab_pd_for_the_layering_test'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        __import__("labparts")
        assert registry.CONTROLLERS["lab_pd_for_the_layering_test"][0].__name__ == "LabPD"
    finally:
        registry.CONTROLLERS.pop("lab_pd_for_the_layering_test", None)
        for m in [m for m in sys.modules if m == "labparts" or m.startswith("labparts.")]:
            del sys.modules[m]
