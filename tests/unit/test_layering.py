"""The layers: every import of the package (module level, inside a function, for annotations only, or by
``importlib.import_module`` of a fixed name; importing ``a.b.c`` counts as importing the package ``a.b``, whose
``__init__`` Python runs first) goes from a room to a room of a layer above it in docs/architecture.md's
table; nothing outside ``mjfriction.papers`` imports it (the papers are plugins, reached through
:mod:`mjfriction.registry`); no import circle (deferred imports hid three: ``loop`` and ``disturbance``,
``friction.base`` and ``friction.stick``, and 46 files through ``actuators/__init__``).

The package's own ``__init__`` is every module's parent and the top of the house: the one edge not counted.
"""

import ast
import re
from pathlib import Path

PKG = Path(__file__).resolve().parents[2] / "src" / "mjfriction"


def _imports(path: Path, root: Path = PKG) -> list[str]:
    """Every module a file of the package at ``root`` imports, relative imports resolved against its package
    (module level or not; ``importlib.import_module("...")`` of a fixed name too), and the packages above each
    (their ``__init__`` runs first) that do not hold the file itself (those are already running)."""
    parts = path.relative_to(root.parent).with_suffix("").parts
    package = list(parts[:-1])
    me = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
    out = []
    for node in _executed(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            mod = ".".join([*base, node.module] if node.module else base)
            out.append(mod)
            out += [f"{mod}.{a.name}" for a in node.names]  # from . import papers
        elif (isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)
              and not node.args[0].value.startswith(".")):
            out.append(node.args[0].value)
    parents = []
    for mod in out:
        pieces = mod.split(".")
        parents += [p for p in (".".join(pieces[:i]) for i in range(2, len(pieces)))
                    if not (me + ".").startswith(p + ".")]
    return [m for m in out if m != root.name] + parents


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


ARCHITECTURE = PKG.parents[1] / "docs" / "architecture.md"


def _layer_table(page: str) -> dict[str, int]:
    """Room -> layer, from the table of docs/architecture.md's section "The layers" (``mjfriction``: the
    package's own ``__init__``)."""
    section = page.split("## The layers", 1)[1].split("\n## ", 1)[0]
    out = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and cells[0].isdigit():
            for room in re.findall(r"`([^`]+)`", cells[1]):
                out[room] = int(cells[0])
    return out


def _room(module: str, root: str = "mjfriction") -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else root


def _climbs(root: Path = PKG, layers: dict[str, int] | None = None) -> list[str]:
    """Every import that does not go to a room of a higher layer (its own room excepted), as
    ``module imports target (layer a -> layer b)``; and every room the table lacks."""
    layers = _layer_table(ARCHITECTURE.read_text(encoding="utf-8")) if layers is None else layers
    mods = _modules(root)
    bad = [f"{room} has no layer in the table" for room in sorted({_room(m) for m in mods} - set(layers))]
    for m, path in sorted(mods.items()):
        for t in sorted(set(_imports(path, root))):
            if t not in mods or _room(t) == _room(m) or _room(t) not in layers or _room(m) not in layers:
                continue
            if layers[_room(t)] >= layers[_room(m)]:
                bad.append(f"{m} imports {t} (layer {layers[_room(m)]} -> {layers[_room(t)]})")
    return bad


def test_every_import_goes_up_the_layer_table():
    """docs/architecture.md's layer table is what the code does. Mutation caught: a deferred import of a
    higher layer (``actuators/description.py`` importing ``identification.bench``, the export inside
    ``engine/`` importing ``run.scenario``), a new room without a row, an import of a package's module that
    runs the package's ``__init__`` of a higher layer."""
    layers = _layer_table(ARCHITECTURE.read_text(encoding="utf-8"))
    assert {"errors", "registry", "plants", "run", "export", "mjfriction"} <= set(layers), layers
    assert _climbs(layers=layers) == []


def test_the_layer_checker_sees_a_deferred_climb_and_the_parent_package(tmp_path):
    pkg = tmp_path / "mjfriction"
    (pkg / "low").mkdir(parents=True)
    (pkg / "high").mkdir()
    (pkg / "low" / "__init__.py").write_text("")
    (pkg / "low" / "a.py").write_text("def f():\n    from ..high.b import x\n")
    (pkg / "high" / "__init__.py").write_text("")
    (pkg / "high" / "b.py").write_text("import importlib\nimportlib.import_module('mjfriction.low.a')\n")
    layers = {"low": 1, "high": 2, "mjfriction": 3}
    assert _climbs(pkg, layers) == ["mjfriction.low.a imports mjfriction.high (layer 1 -> 2)",
                                    "mjfriction.low.a imports mjfriction.high.b (layer 1 -> 2)"]
    assert _climbs(pkg, {"low": 1}) == ["high has no layer in the table"]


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
        "from mjfriction.registry import controllers\n"
        "@controllers.register()\nclass LabPD(Controller):\n    name = 'lab_pd_for_the_layering_test'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        __import__("labparts")
        assert registry.controllers["lab_pd_for_the_layering_test"][0].__name__ == "LabPD"
    finally:
        registry.controllers.entries.pop("lab_pd_for_the_layering_test", None)
        for m in [m for m in sys.modules if m == "labparts" or m.startswith("labparts.")]:
            del sys.modules[m]
