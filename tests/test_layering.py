"""The layers: nothing outside ``mjfriction.papers`` imports it (the papers are plugins, reached through
:mod:`mjfriction.registry` and the entry-point group ``mjfriction.plugins``)."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "src" / "mjfriction"


def _imports(path: Path, root: Path = PKG) -> list[str]:
    """Every module a file of the package at ``root`` imports, relative imports resolved against its package
    (module level or not)."""
    package = list(path.relative_to(root.parent).parts[:-1])
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            mod = ".".join([*base, node.module] if node.module else base)
            out.append(mod)
            out += [f"{mod}.{a.name}" for a in node.names]  # from . import papers
    return out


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
