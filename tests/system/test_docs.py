"""The documentation's examples run and its generated parts are current."""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def _python_blocks(md: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", md.read_text(encoding="utf-8"), flags=re.S)


def test_api_page_examples_run_in_order(tmp_path, monkeypatch):
    """Every ``python`` block of docs/api.md, in order, in one namespace, in a fresh folder (the page's
    assertions are part of it: a block whose claim does not hold fails here)."""
    from mjfriction.registry import controllers as CONTROLLERS
    from mjfriction.registry import laws as LAWS
    from mjfriction.registry import observers as OBSERVERS

    blocks = _python_blocks(DOCS / "api.md")
    assert len(blocks) >= 6
    monkeypatch.chdir(tmp_path)
    from mjfriction import registry

    registry.load_entry_points()  # the shipped parts in, so that what is restored has them
    saved = (dict(LAWS.entries), dict(CONTROLLERS.entries), dict(OBSERVERS.entries))
    ns: dict = {"__name__": "docs_api"}
    try:
        for i, code in enumerate(blocks):
            try:
                exec(compile(code, f"docs/api.md block {i + 1}", "exec"), ns)
            except Exception as e:
                raise AssertionError(f"docs/api.md block {i + 1} failed: {type(e).__name__}: {e}\n{code}") from e
    finally:
        for reg, old in zip((LAWS, CONTROLLERS, OBSERVERS), saved, strict=True):
            reg.entries.clear()
            reg.entries.update(old)
    assert (tmp_path / "runs" / "pid_short" / "run.mcap").exists() and (tmp_path / "wagon.png").exists()


def test_a_taken_plugin_name_is_refused():
    from dataclasses import dataclass
    from typing import ClassVar

    from mjfriction.friction.base import StaticFrictionLaw
    from mjfriction.plugins import laws

    @dataclass(frozen=True)
    class Fake(StaticFrictionLaw):
        name: ClassVar[str] = "karnopp"

    with pytest.raises(ValueError, match="taken"):
        laws.register(Fake)


def test_readme_is_a_front_door():
    """Under 10 KB, its first screen (up to the quick start) what the testbed is for; no timing or score in
    its prose (they live in docs/benchmarks.md and the pages they belong to, measured and dated: the README
    carried 27 of them, each figure update a README edit); every shipped scenario and sweep is in its
    table; every relative link of the README and the docs pages resolves. Mutation caught: a fit's MAE or a
    speed ratio written into the README again."""
    readme = ROOT / "README.md"
    assert readme.stat().st_size < 10 * 1024, readme.stat().st_size
    text = readme.read_text(encoding="utf-8")
    first = text.split("## Quick start", 1)[0]
    assert len(first.splitlines()) <= 25 and "MuJoCo testbed for friction" in first
    prose = re.sub(r"`[^`\n]*`", "", re.sub(r"```.*?```", "", text, flags=re.S))  # code is no figure
    figure = r"\b\d+\.\d{2,}\b|\b\d+(?:\.\d+)?\s?(?:ms|min|minutes|seconds|s)\b(?![-.\w])|\b0\.\d+ rad\b"
    figures = re.findall(figure, prose)
    assert figures == [], figures
    from mjfriction.paths import scenarios_dir

    for f in scenarios_dir().glob("*.toml"):
        assert f"`{f.stem}`" in text, f"README's table lacks {f.stem}"
    for page in [readme, *DOCS.glob("*.md")]:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            if target.startswith(("http://", "https://")):
                continue
            assert (page.parent / target).exists(), f"{page.name}: broken link {target}"


def test_readme_minimal_scenario_runs(tmp_path):
    """The README's TOML block is a valid scenario: the over-compensated servo (6 N against 4 N) settles into
    the limit cycle P0 describes (amplitude over 0.1 m in the last 3 s)."""
    import numpy as np

    from mjfriction import run_scenario

    block = re.search(r"```toml\n(.*?)```", (ROOT / "README.md").read_text(encoding="utf-8"), re.S).group(1)
    (tmp_path / "my_servo.toml").write_text(block)
    res = run_scenario(tmp_path / "my_servo.toml")
    x, t = res.signal("/state/true", "x"), res.signal("/state/true", "t")
    assert res.ok and np.ptp(x[t >= 7.0]) / 2 > 0.1


@pytest.mark.slow
def test_plugins_load_from_entry_points(tmp_path):
    """A package's entry points (an installed distribution's entry_points.txt in the groups mjfriction.laws,
    mjfriction.controllers, mjfriction.observers) register its classes the first time a scenario is
    validated, in a fresh process; a scenario then names them. Mutation caught: the groups never read."""
    import subprocess
    import sys

    pkg = tmp_path / "myplug"
    pkg.mkdir()
    (pkg / "__init__.py").write_text('''
from dataclasses import dataclass
from typing import ClassVar
from mjfriction.friction.base import StaticFrictionLaw
from mjfriction.observers.base import Observer
from mjfriction.params import param


@dataclass(frozen=True)
class Flat(StaticFrictionLaw):
    name: ClassVar[str] = "flat_plugin"
    level: float = param(2.0, unit="N", source="assumed: a test plugin", doc="level", min=0.0)

    def slip_force(self, v, s):
        return self.level * s

    def breakaway(self, s):
        return self.level


@dataclass(frozen=True)
class ZeroParams:
    pass


class Zero(Observer):
    Params = ZeroParams
    estimate_units = {"F_hat": "N"}

    def __init__(self, params, constants, period):
        pass

    def update(self, t, y, r, u_prev):
        return {"F_hat": 0.0}
''')
    dist = tmp_path / "myplug-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: myplug\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[mjfriction.laws]\nflat_plugin = myplug:Flat\n\n"
                                          "[mjfriction.observers]\nzero_plugin = myplug:Zero\n")
    code = ("from mjfriction import run_scenario\n"
            "r = run_scenario('p0_design1', set={'friction': {'law': 'flat_plugin', 'level': 3.0},"
            " 'observer': {'type': 'zero_plugin'}, 'run.duration': 2.0, 'analysis.tail': 2.0})\n"
            "import numpy as np\n"
            "f = r.signal('/friction/true', 'mass_slide'); v = r.signal('/state/true', 'v')\n"
            "m = abs(v) > 1e-3\n"
            "assert m.any() and np.allclose(f[m], 3.0 * np.sign(v[m]))\n"
            "assert (r.signal('/friction/estimate', 'F_hat') == 0).all()\n"
            "print('ok')\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                       env={**__import__("os").environ, "PYTHONPATH": str(tmp_path)})
    assert r.returncode == 0 and r.stdout.strip().endswith("ok"), r.stderr[-3000:]


def _cells_match(a: str, b: str) -> bool:
    """Two table cells agree: the same text, or numbers equal to 1e-6 relative (1e-9 absolute: round-off
    such as a 7e-13 that another BLAS makes 0)."""
    if a == b:
        return True
    try:
        x, y = float(a), float(b)
    except ValueError:
        return False
    return abs(x - y) <= max(1e-9, 1e-6 * max(abs(x), abs(y)))


SEED_MEAN, SEED_STD = re.compile(r"\(mean of (\d+) seeds\)"), re.compile(r"\(std over (\d+) seeds\)")


def _seed_cells_match(fresh: str, quoted: str, std: str | None, n: int) -> bool:
    """A cell of a row reported over ``n`` seeds (a loop that amplifies round-off: another machine draws
    another sample of the same distribution). A mean agrees within 1.5 quoted standard deviations: the
    difference of two means of n = 10 independent runs has a standard deviation of std*sqrt(2/n) = 0.45 std,
    so 1.5 std is 3.4 of those. A standard deviation (``std`` None) agrees within a factor 2 (the sample std
    of n = 10 scatters by 1/sqrt(2(n-1)) = 24 %: a factor 2 is about 3 of those)."""
    if _cells_match(fresh, quoted):
        return True
    try:
        x, y = float(fresh), float(quoted)
    except ValueError:
        return False
    if std is None:
        return 0.5 * y <= x <= 2.0 * y
    return abs(x - y) <= 1.5 * float(std)


@pytest.mark.slow
def test_docs_tables_quoting_the_reproductions_are_current(tmp_path):
    """Every ``<!-- generated: report NAME/FILE.md -->`` section of the docs pages for P1-P4 equals, cell by cell, what
    the reproduction writes now in its full form (about 35 s; P0's full form takes a minute more and its
    sections are refreshed by ``mjfriction report --update-docs``, not here), and so does every criterion
    kept in its full_checks.json. Mutation caught: a reproduced number changed without the docs (any cell)
    or without the kept criteria, a marked table losing a row."""
    from mjfriction.commands.docs import MARKER, docs_section
    from mjfriction.reporting.report import build_report

    names = ["p1-report", "p2-report", "p3-report", "p4-report"]
    build_report(tmp_path, quick=False, only=names, progress=lambda m: None)
    from mjfriction import registry
    from mjfriction.reporting.report import QUICK_SAME, full_checks_file, quick_against_full

    for name in names:  # the full numbers kept for the quick form's check (full_checks.json) are current too
        kept = json.loads(full_checks_file(registry.reproduction_index()[name][1]).read_text())
        fresh = [dict(c, quick_tolerance=QUICK_SAME) for c in json.loads((tmp_path / name / "checks.json").read_text())]
        rows = quick_against_full(fresh, kept)
        assert len(rows) == len(kept) and all(r["within"] for r in rows), (name, rows)
    seen = set()
    for page in DOCS.glob("*.md"):
        for m in MARKER.finditer(page.read_text(encoding="utf-8")):
            if not m.group("key").startswith("report "):
                continue
            src = m.group("key").split(" ", 1)[1]
            name = src.split("/")[0]
            if name not in names:
                continue
            seen.add(src)
            fresh = docs_section((tmp_path / src).read_text(encoding="utf-8")).strip().splitlines()
            quoted = m.group("body").strip().splitlines()
            assert len(fresh) == len(quoted), (page.name, src)
            rows_q = [ln.strip("|").split("|") for ln in quoted]
            for i, (lf, lq) in enumerate(zip(fresh, quoted, strict=True)):
                cf, cq = lf.strip("|").split("|"), rows_q[i]
                assert len(cf) == len(cq), (page.name, src, lq, lf)
                mean, sd = SEED_MEAN.search(cq[0]), SEED_STD.search(cq[0])
                if mean:  # its std row follows it (same compensation)
                    std_row = next(r for r in rows_q[i + 1:] if SEED_STD.search(r[0]) and r[1] == cq[1])
                    ok = all(_seed_cells_match(x.strip(), y.strip(), z.strip(), int(mean.group(1)))
                             for x, y, z in zip(cf, cq, std_row, strict=True))
                elif sd:
                    ok = all(
                        _seed_cells_match(x.strip(), y.strip(), None, int(sd.group(1)))
                        for x, y in zip(cf, cq, strict=True)
                    )
                else:
                    ok = all(_cells_match(x.strip(), y.strip()) for x, y in zip(cf, cq, strict=True))
                assert ok, (page.name, src, lq, lf)
    assert {s.split("/")[0] for s in seen} == set(names)


def test_installed_packages_are_the_pinned_ones_the_numbers_were_measured_with():
    """constraints.txt pins every package the README's set-up installs (tools/setup.sh and .ci/run install
    from it); the docs' numbers were measured with those versions, so the installed ones must be them.
    Mutation caught: a set-up that installs without the constraints (a fresh install resolves mujoco 4.1.0
    over 4.0.1, and numbers move), a pin that names a package that is not installed."""
    from importlib.metadata import PackageNotFoundError, version

    pins = [ln.split("==") for ln in (ROOT / "constraints.txt").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    assert {n.lower() for n, _ in pins} >= {"mujoco", "numpy", "scipy", "control"}
    wrong = []
    for name, want in pins:
        try:
            got = version(name)
        except PackageNotFoundError:
            got = None
        if got != want:
            wrong.append((name, want, got))
    assert not wrong, f"installed != constraints.txt (run bash tools/setup.sh --test): {wrong}"
    for script in (ROOT / "tools" / "setup.sh", ROOT / ".ci" / "run"):
        assert "constraints.txt" in script.read_text() or "tools/setup.sh" in script.read_text(), script


def test_every_subcommand_the_docs_name_exists():
    """Each `mjfriction <word>` written in the README and docs/ is a subcommand of the CLI (was: the README
    named `p4-table1`, an invalid choice). Mutation caught: a renamed or dropped subcommand still documented."""
    import re
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[2]
    helptext = subprocess.run([sys.executable, "-m", "mjfriction", "--help"], capture_output=True, text=True).stdout
    choices = set(re.search(r"\{([a-z0-9,-]+)\}", helptext).group(1).split(","))
    named = set()
    for page in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        text = page.read_text(encoding="utf-8")
        prose = re.sub(r"`[^`\n]*`", "", re.sub(r"```.*?```", "", text, flags=re.S))  # code is no figure
        code = re.findall(r"```.*?```", text, re.S) + re.findall(r"`[^`\n]+`", prose)
        for block in code:  # commands as written to be typed: in code blocks and code spans, not Python imports
            for line in block.splitlines():
                if not re.match(r"\s*(from|import) ", line):
                    named.update((m.group(1), page.name)
                                 for m in re.finditer(r"(?:^|[`\s/])mjfriction ([a-z][a-z0-9-]+)", line))
    assert len(choices) > 10
    missing = sorted((w, f) for w, f in named if w not in choices)
    assert not missing, f"subcommands named in the docs that the CLI lacks: {missing}"


@pytest.mark.slow
def test_extend_page_is_a_newcomers_first_hour_that_runs(tmp_path, monkeypatch):
    """docs/extend.md, block by block in a fresh folder: the files it shows (its own law and controller, its
    MJCF hinge, its scenario and sweep) written as named, every ``python`` block run in order in one namespace
    (a user's law on the Python path, a PI holding a step, a sweep of its gain in worker processes, Gymnasium's
    make and check_env). The page's assertions are part of it: a claim that does not hold fails here."""
    from mjfriction.registry import controllers as CONTROLLERS
    from mjfriction.registry import laws as LAWS
    from mjfriction.registry import observers as OBSERVERS

    text = (DOCS / "extend.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```(python|toml|xml)\n(.*?)```", text, flags=re.S)
    monkeypatch.chdir(tmp_path)
    from mjfriction import registry

    registry.load_entry_points()  # the shipped parts in, so that what is restored has them
    saved = (dict(LAWS.entries), dict(CONTROLLERS.entries), dict(OBSERVERS.entries))
    ns: dict = {"__name__": "docs_extend"}
    files, ran = [], 0
    try:
        for i, (lang, code) in enumerate(blocks):
            name = re.match(r"(?:# file: |<!-- file: )(\S+?)(?: -->)?\n", code)
            if name:
                (tmp_path / name.group(1)).write_text(code, encoding="utf-8")
                files.append(name.group(1))
                continue
            assert lang == "python", f"docs/extend.md block {i + 1}: a {lang} block without '# file: NAME'"
            try:
                exec(compile(code, f"docs/extend.md block {i + 1}", "exec"), ns)
            except Exception as e:
                raise AssertionError(f"docs/extend.md block {i + 1} failed: {type(e).__name__}: {e}\n{code}") from e
            ran += 1
    finally:
        for reg, old in zip((LAWS, CONTROLLERS, OBSERVERS), saved, strict=True):
            reg.entries.clear()
            reg.entries.update(old)
    assert files == ["my_parts.py", "hinge.xml", "my_hinge.toml", "my_sweep.toml"] and ran >= 4
    assert (tmp_path / "runs" / "my_sweep" / "results.csv").exists()


def test_architecture_page_is_held_to_the_tree():
    """docs/architecture.md has a row for every package (a folder of Python modules) and every root module of
    src/mjfriction, and every path it names exists. Mutation caught: a module or package added, moved or
    removed without the page (the page had drifted: identification/, live, columns, errors, progress, ...)."""
    page = (DOCS / "architecture.md").read_text(encoding="utf-8")
    src = ROOT / "src" / "mjfriction"
    named = set(re.findall(r"`((?:src|models|scenarios|benchmarks|docs)/[\w./-]*)`", page))
    for path in named:
        assert (ROOT / path.rstrip("/")).exists(), f"docs/architecture.md names {path}, which does not exist"
    rows = [ln for ln in page.splitlines() if ln.startswith("| `src/")]
    heads = {ln.split("|")[1].strip() for ln in rows}
    for d in sorted({p.parent for p in src.rglob("*.py")} - {src}):
        key = f"`src/{d.relative_to(ROOT / 'src').as_posix()}/`"
        assert key in heads, f"docs/architecture.md has no row for {key}"
    for m in sorted(src.glob("*.py")):
        assert any(m.name in h for h in heads), f"docs/architecture.md has no row naming src/mjfriction/{m.name}"
    for d in sorted({p.parent for p in src.rglob("*.py")} - {src}):
        row = next(ln for ln in rows if ln.split("|")[1].strip() == f"`src/{d.relative_to(ROOT / 'src').as_posix()}/`")
        for m in d.glob("*.py"):
            if m.name != "__init__.py" and d.name not in ("p0", "p1", "p2", "p3", "p4", "controllers", "observers",
                                                              "friction", "reproduction"):
                assert m.name in row or m.stem in row, f"docs/architecture.md's row of {d.name}/ lacks {m.name}"
