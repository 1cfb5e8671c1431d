"""The house in figures, as the tests count them: modules, import edges (deferred ones included), import
circles, imports against docs/architecture.md's layer table, public functions with parameters and no
docstring. ``python tools/house.py [SRC]`` (default: this checkout's ``src/mjfriction``; give another
checkout's to compare)."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main(argv: list[str]) -> int:
    src = Path(argv[0]).resolve() if argv else ROOT / "src" / "mjfriction"
    layering = _load("house_layering", ROOT / "tests" / "unit" / "test_layering.py")
    mods = layering._modules(src)
    edges = sum(len({t for t in layering._imports(p, src) if t in mods and t != m}) for m, p in mods.items())
    circles = layering._circles(src)
    climbs = layering._climbs(src, layering._layer_table(layering.ARCHITECTURE.read_text(encoding="utf-8")))
    print(f"modules {len(mods)}, import edges {edges}, circles {[len(c) for c in circles]}, "
          f"imports against the layer table {len(climbs)}")
    for line in climbs:
        print(f"  {line}")
    missing = _load("house_api", ROOT / "tests" / "unit" / "test_public_api.py")._undocumented(src)
    print(f"public functions with parameters and no docstring of their own: {len(missing)}")
    for line in missing:
        print(f"  {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
