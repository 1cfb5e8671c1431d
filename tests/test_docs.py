"""The documentation's examples run and its generated parts are current."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _python_blocks(md: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", md.read_text(encoding="utf-8"), flags=re.S)


def test_api_page_examples_run_in_order(tmp_path, monkeypatch):
    """Every ``python`` block of docs/api.md, in order, in one namespace, in a fresh folder (the page's
    assertions are part of it: a block whose claim does not hold fails here)."""
    from mjfriction.controllers import CONTROLLERS
    from mjfriction.friction import LAWS
    from mjfriction.observers import OBSERVERS

    blocks = _python_blocks(DOCS / "api.md")
    assert len(blocks) >= 6
    monkeypatch.chdir(tmp_path)
    saved = (dict(LAWS), dict(CONTROLLERS), dict(OBSERVERS))
    ns: dict = {"__name__": "docs_api"}
    try:
        for i, code in enumerate(blocks):
            try:
                exec(compile(code, f"docs/api.md block {i + 1}", "exec"), ns)
            except Exception as e:
                raise AssertionError(f"docs/api.md block {i + 1} failed: {type(e).__name__}: {e}\n{code}") from e
    finally:
        for reg, old in zip((LAWS, CONTROLLERS, OBSERVERS), saved):
            reg.clear()
            reg.update(old)
    assert (tmp_path / "runs" / "pid_short" / "run.mcap").exists() and (tmp_path / "wagon.png").exists()


def test_a_taken_plugin_name_is_refused():
    from dataclasses import dataclass
    from typing import ClassVar

    from mjfriction import register_law
    from mjfriction.friction.base import StaticFrictionLaw

    @dataclass(frozen=True)
    class Fake(StaticFrictionLaw):
        name: ClassVar[str] = "karnopp"

    with pytest.raises(ValueError, match="taken"):
        register_law(Fake)


def test_readme_is_a_front_door():
    """Under 12 KB; its minimal scenario validates and runs (exact compensation aside: the over-compensated
    servo limit-cycles, as P0 says); every shipped scenario and sweep is in its table; every relative link
    of the README and the docs pages resolves."""
    readme = ROOT / "README.md"
    assert readme.stat().st_size < 12 * 1024, readme.stat().st_size
    text = readme.read_text(encoding="utf-8")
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
