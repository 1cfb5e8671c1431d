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
