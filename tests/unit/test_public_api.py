"""The public API is documented: every public function, class and method of its modules has a docstring in
numpydoc's form (ruff's D rules on those files, numpy convention), and every parameter of the entry points a
user calls is in its docstring's numpydoc ``Parameters`` section. Mutation caught: a parameter added to an entry
point without its line in the docstring, a public method without a docstring."""

import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

MODULES = ["run/runner.py", "run/scenario.py", "registry.py", "plugins.py", "engine/__init__.py", "plants/base.py",
           "controllers/base.py", "observers/base.py", "friction/base.py", "identification/logs.py",
           "identification/model.py", "identification/evaluate.py", "identification/fit.py",
           "identification/crossval.py", "sweep/driver.py", "sweep/spec.py", "reporting/reproduction.py",
           "analysis/metrics.py", "plants/attachment.py", "commands/docs.py", "export/robot.py", "export/scenario.py"]
"""The modules of the public API (docs/api.md, docs/extend.md, docs/identification.md)."""

ENTRY_POINTS = [
    "mjfriction.run.runner:run_scenario", "mjfriction.run.runner:read_run", "mjfriction.run.scenario:load_scenario",
    "mjfriction.registry:Kind.register",
    "mjfriction.engine:load_plugin", "mjfriction.controllers.base:Controller.step",
    "mjfriction.observers.base:Observer.update", "mjfriction.friction.base:FrictionLaw.step",
    "mjfriction.friction.base:StaticFrictionLaw.slip_force", "mjfriction.friction.base:StaticFrictionLaw.breakaway",
    "mjfriction.sweep.spec:load_sweep", "mjfriction.sweep.driver:run_sweep",
    "mjfriction.identification.logs:read_logs", "mjfriction.identification.model:read_model",
    "mjfriction.identification.evaluate:Evaluator", "mjfriction.identification.fit:fit",
    "mjfriction.identification.crossval:crossvalidate", "mjfriction.plants.base:Plant",
]
"""What a user calls or overrides: each parameter documented in a ``Parameters`` section."""


RUFF_D_IGNORED = {
    "D401": "summaries are descriptions ('The scenario's plant ...'), the house style, not imperatives",
    "D205": "a summary may wrap over two lines before the blank line",
    "D209": "the closing quotes close the last line of text",
}
"""Ruff's pydocstyle rules left out (numpy convention), each with why: every other D rule holds on the API."""


def test_the_api_modules_pass_ruffs_docstring_rules_in_the_numpy_convention():
    """Every public function, class and method of the API modules has a docstring (D1), and the docstrings keep
    numpydoc's form (section names, underlines, blank lines, capitalised summaries ending with a period: D2-D4,
    but the three house-style rules of :data:`RUFF_D_IGNORED`). Mutations caught: a public method without a
    docstring; a ``Parameters`` section without its underline; a summary without its period."""
    files = [str(ROOT / "src" / "mjfriction" / m) for m in MODULES]
    r = subprocess.run([sys.executable, "-m", "ruff", "check", "--select", "D", "--ignore", ",".join(RUFF_D_IGNORED),
                        "--config", "lint.pydocstyle.convention='numpy'", "--output-format", "concise", *files],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def _documented(doc: str) -> set[str]:
    """The names of a numpydoc ``Parameters`` section (``a, b : type`` lines at the section's indent)."""
    m = re.search(r"(?:^|\n)([ \t]*)Parameters\n[ \t]*-+\n(.*?)(?:\n[ \t]*\n[ \t]*[A-Z][a-z]+\n[ \t]*-+\n|\Z)", doc,
                  flags=re.S)
    if not m:
        return set()
    indent = len(m.group(1))
    names = set()
    for line in m.group(2).split("\n"):
        if line.strip() and len(line) - len(line.lstrip()) == indent:
            names.update(n.strip().lstrip("*") for n in line.split(":")[0].split(","))
    return names


@pytest.mark.parametrize("target", ENTRY_POINTS)
def test_every_parameter_of_an_entry_point_is_documented(target):
    module, _, qual = target.partition(":")
    obj = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    fn = obj.__init__ if inspect.isclass(obj) else obj
    doc = inspect.getdoc(obj) if inspect.isclass(obj) else inspect.getdoc(fn)
    if inspect.isclass(obj) and fn.__doc__ and "Parameters" in fn.__doc__:
        doc = inspect.getdoc(fn)
    params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    missing = [p for p in params if p not in _documented(doc or "")]
    assert not missing, f"{target}: parameters without a line in the docstring's Parameters section: {missing}"


def _undocumented(root: Path) -> list[str]:
    """Every public function or method with parameters under ``root`` that has no docstring of its own (an
    override says what it does beyond its base: the formula, the paper's equation)."""
    import ast

    out = []
    for path in sorted(root.rglob("*.py")):

        def visit(node, cls=None, private=False, path=path):
            for n in ast.iter_child_nodes(node):
                if isinstance(n, ast.ClassDef):
                    visit(n, n.name, private or n.name.startswith("_"))
                if not isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) or n.name.startswith("_") or private:
                    continue
                a = n.args
                if not [x for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self", "cls")] \
                        and not a.vararg and not a.kwarg:
                    continue
                if ast.get_docstring(n) is not None:
                    continue
                out.append(f"{path.relative_to(root.parent)}:{n.lineno} {cls + '.' if cls else ''}{n.name}")
        visit(ast.parse(path.read_text(encoding="utf-8")))
    return out


def test_every_public_function_with_parameters_is_documented():
    """The whole package, not only the API modules: a public function or method that takes parameters says
    what it does with them (99 had no docstring of their own: the laws' forces without their equations, the
    controllers' and observers' steps, the validate methods, the CLI entry points). Mutation caught: a new
    public function, or an override, without its docstring."""
    assert _undocumented(ROOT / "src" / "mjfriction") == []


def test_the_docstring_check_sees_a_missing_one(tmp_path):
    pkg = tmp_path / "docprobe_pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "m.py").write_text('class Base:\n    def f(self, x):\n        """Doc."""\n\n'
                              'class Child(Base):\n    def f(self, x):\n        return x\n\n'
                              '    def g(self):\n        return 1\n\n'
                              'def h(z):\n    return z\n\ndef _private(z):\n    return z\n')
    assert _undocumented(pkg) == ["docprobe_pkg/m.py:6 Child.f", "docprobe_pkg/m.py:12 h"]
