"""``mjfriction export``: a scenario's model, or a servo on a model, as engine-plugin MJCF."""

from __future__ import annotations

import argparse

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
    p.add_argument("--joint", help="with --params: the hinge or slide joint the servo drives")
    p.add_argument("--kp", type=float, help="with --params: the firmware gain the servo runs at")
    p.add_argument("--period", type=float, help="with --params: the firmware's sample period (s; a whole number "
                    "of the model's steps)")
    p.add_argument("--vin", type=float, help="with --params: the supply (V; default: the description's)")
    p.add_argument("--actuator", metavar="NAME|FILE", help="with --params: the servo's description, in place of "
                    "the one the file names")
    p.add_argument("--out", required=True, help="the MJCF file to write")


@registry.command("export", help="write a scenario's model with its friction as MuJoCo engine-plugin elements",
                  description=("Write the scenario's model (MJCF) with each friction actuator a "
                               "`mjfriction.friction` engine-plugin actuator configured with the scenario's law "
                               "and parameters: the file runs in any MuJoCo program that loaded the library "
                               "(mjfriction.load_plugin(); docs/engine-plugin.md)."),
                  configure=configure_export)
def cmd_export(args) -> int:
    """Write a scenario's model, or a servo put on a model, as engine-plugin MJCF."""
    from ..engine import BuildError
    from ..engine.files import export_scenario, export_servo

    servo = (args.params, args.model, args.joint)
    if args.params is not None:
        if args.scenario or args.set or args.native:
            raise ConfigError("--params", "either a scenario (with --set, --native) or --params with --model and "
                              "--joint, not both")
        if None in servo or args.kp is None or args.period is None:
            raise ConfigError("--params", "--model MODEL.xml, --joint NAME, --kp and --period with it")
    elif not args.scenario:
        raise ConfigError("scenario", "a scenario to export (a TOML file or a shipped name), or --params")
    elif any(x is not None for x in (args.model, args.joint, args.kp, args.period, args.vin, args.actuator)):
        raise ConfigError("--model", "--params with --model, --joint, --kp, --period, --vin and --actuator (a "
                          "scenario's export takes none of them)")
    try:
        if args.params is not None:
            from ..actuators import find

            _, notes = export_servo(args.params, args.model, args.joint, kp=args.kp, period=args.period,
                                    vin=args.vin, actuator=find(args.actuator) if args.actuator else None,
                                    out=args.out)
            what = f"{args.model} with the servo of {args.params} on joint {args.joint}"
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
