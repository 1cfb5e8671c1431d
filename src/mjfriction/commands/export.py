"""``mjfriction export``: a scenario's model, or a servo on a model, as engine-plugin MJCF."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import registry
from ..errors import ConfigError
from ._common import err


def configure_export(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction export``."""
    p.add_argument("scenario", nargs="?", help="scenario TOML file, or the name of a shipped one")
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                    help="override a scenario value (TOML literal), validated like the file; repeatable")
    p.add_argument("--plugin", action="append", default=[], metavar="FILE.py",
                    help="a Python file that registers laws, controllers or observers; repeatable")
    p.add_argument("--native", action="store_true", help="MuJoCo's own equivalents instead of the plugin, where a "
                    "law has one (lugre: dcmotor's LuGre; Coulomb-viscous: frictionloss and damping); no library "
                    "needed to open the file, at the cost docs/engine-plugin.md measures")
    p.add_argument("--params", help="an identified params.json (or a BAM file): put its servo (firmware and "
                    "friction) on --joint of --model")
    p.add_argument("--model", help="with --params: your MJCF model")
    p.add_argument("--joint", action="append", default=[], metavar="NAME[=PARAMS.json]",
                   help="with --params: a hinge or slide joint a servo drives (NAME=FILE: with the fit FILE instead "
                   "of --params); repeat it for every joint")
    p.add_argument("--replace", action="store_true", help="with --params: remove the model's own actuators on "
                   "those joints and their frictionloss and damping (otherwise a joint that has them is refused)")
    p.add_argument("--kp", type=float, help="with --params: the firmware gain the servo runs at")
    p.add_argument("--period", type=float, help="with --params: the firmware's sample period (s; a whole number "
                    "of the model's steps)")
    p.add_argument("--vin", type=float, help="with --params: the supply (V; default: the description's)")
    p.add_argument("--actuator", metavar="NAME|FILE", help="with --params: the servo's description, in place of "
                    "the one the file names")
    p.add_argument("--out", required=True, help="the MJCF file to write")


@registry.commands.register(
    name="export", help="write a scenario's model with its friction as MuJoCo engine-plugin elements",
                  description=("Write the scenario's model (MJCF) with each friction actuator a "
                               "`mjfriction.friction` engine-plugin actuator configured with the scenario's law "
                               "and parameters: the file runs in any MuJoCo program that loaded the library "
                               "(mjfriction.load_plugin(); docs/engine-plugin.md)."),
                  configure=configure_export)
def cmd_export(args) -> int:
    """Write a scenario's model, or a servo put on a model, as engine-plugin MJCF."""
    from ..engine import BuildError
    from ..export.scenario import export_scenario

    if args.params is not None:
        if args.scenario or args.set or args.native:
            raise ConfigError("--params", "either a scenario (with --set, --native) or --params with --model and "
                              "--joint, not both")
        if args.model is None or not args.joint or args.kp is None or args.period is None:
            raise ConfigError("--params", "--model MODEL.xml, --joint NAME (one or more), --kp and --period with "
                              "it")
    elif not args.scenario:
        raise ConfigError("scenario", "a scenario to export (a TOML file or a shipped name), or --params")
    elif any(x is not None for x in (args.model, args.kp, args.period, args.vin, args.actuator)) or args.joint \
            or args.replace:
        raise ConfigError("--model", "--params with --model, --joint, --kp, --period, --vin, --actuator and "
                          "--replace (a scenario's export takes none of them)")
    try:
        if args.params is not None:
            from ..actuators import find
            from ..export.robot import export_robot

            joints = _joints(args.joint, args.params)
            _, notes = export_robot(args.model, joints, kp=args.kp, period=args.period, vin=args.vin,
                                    actuator=find(args.actuator) if args.actuator else None, replace=args.replace,
                                    out=args.out)
            what = f"{args.model} with servos on {len(joints)} joint{'s' if len(joints) > 1 else ''} (" + \
                ", ".join(f"{j}: {Path(f).name}" for j, f in joints.items()) + ")"
        else:
            _, notes = export_scenario(args.scenario, args.set, out=args.out, plugins=args.plugin,
                                       native=args.native)
            what = "the model with its friction" + (" (MuJoCo's native equivalents)" if args.native else "")
    except BuildError as e:
        err(f"the engine plugin is not available: {e}")
        return 2
    print(f"wrote {args.out}: {what} as mjfriction engine-plugin actuators (load the library first: "
          "mjfriction.load_plugin(), or mj_loadPluginLibrary on its path)")
    for n in notes:
        print(f"note: {n}")
    return 0


def _joints(options: list[str], params: str) -> dict[str, str]:
    """``--joint NAME`` and ``--joint NAME=FILE`` as joint -> params file, in the order given; a joint named twice
    or a comma list is refused."""
    out: dict[str, str] = {}
    for text in options:
        name, _, other = text.partition("=")
        name = name.strip()
        if not name or "," in name or (_ and not other.strip()):
            raise ConfigError("--joint", "one joint per --joint, NAME or NAME=PARAMS.json (repeat --joint for each)",
                              got=text, has_got=True)
        if name in out:
            raise ConfigError("--joint", f"each joint once ('{name}' is named twice)", got=text, has_got=True)
        out[name] = other.strip() or params
    return out
