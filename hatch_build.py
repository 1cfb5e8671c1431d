"""Hatch build hook: compiles the engine plugin library (the C files of src/mjfriction/engine/) against the
MuJoCo wheel of the build environment, for ``pip install`` (the library goes into the wheel) and ``pip install
-e`` (beside the source). Without a C compiler the install goes on and says so: ``mjfriction.load_plugin()``
then builds on first use, or explains in one line why it cannot."""

from __future__ import annotations

import importlib.util
import sys
import tempfile
from pathlib import Path

from hatchling.builders.hooks.plugin.interface import BuildHookInterface

ENGINE = Path(__file__).parent / "src" / "mjfriction" / "engine"


def _build_module():
    spec = importlib.util.spec_from_file_location("_mjfriction_engine_build", ENGINE / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # stdlib and mujoco only: the package itself is not importable here
    return module


class EnginePluginHook(BuildHookInterface):
    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict) -> None:
        if self.target_name != "wheel":
            return
        build = _build_module()
        out = build.LIBRARY_DIR if version == "editable" else Path(tempfile.mkdtemp(prefix="mjfriction-engine-"))
        try:
            lib = build.build(out)
        except build.BuildError as e:
            print(f"mjfriction: the engine plugin was not built ({e}); mjfriction.load_plugin() will build it on "
                  "first use", file=sys.stderr)
            return
        if version != "editable":
            build_data["force_include"][str(lib)] = f"mjfriction/engine/lib/{lib.name}"
            stamp = lib.with_name(lib.name + ".json")
            build_data["force_include"][str(stamp)] = f"mjfriction/engine/lib/{stamp.name}"
        build_data["pure_python"] = False
        build_data["infer_tag"] = True
