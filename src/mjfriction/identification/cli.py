"""``mjfriction identify fit | evaluate | compare | compensate | crossval | actuators``: friction identification
from measured logs (docs/identification.md, docs/your-own-servo.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import ConfigError

__all__ = ["configure", "run"]


def configure(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction identify`` and its subcommands (``p``: the subcommand's parser)."""
    sub = p.add_subparsers(dest="identify_command", required=True)
    sub.add_parser("actuators", help="list the actuator descriptions (firmware and motor as data) with their sources",
                   description="List the shipped actuator descriptions (models/servo_pendulum/actuators/*.toml): "
                   "name, aliases, firmware mode, constants with units, search ranges and where each value comes "
                   "from. A servo in no table is a description file of your own (docs/your-own-servo.md).")
    ev = sub.add_parser("evaluate", help="replay logs on the bench with a model and score it",
                        description="Replay every log on the simulated bench with the model of --params (a "
                        "params.json of `identify fit`, or one of BAM's published m1.json ... m6.json as it is); "
                        "write <log>.csv (timestamp,measured,simulated in rad) per log, summary.json (mae, "
                        "mae_by_trajectory, mae_by_log) and summary.md.")
    _common(ev)
    ev.add_argument("--params", required=True, help="params.json, or a BAM parameter file")
    ev.add_argument("--physics-dt", type=float, help="physics step in s (default: the logs' dt, as BAM)")
    ft = sub.add_parser("fit", help="fit a friction model and the servo's constants to logs (CMA-ES)",
                        description="Minimise the mean position MAE over the logs with CMA-ES (the cma package) "
                        "over the model's friction parameters and the servo's kt, R, armature and q_offset, each "
                        "in documented bounds; write params.json, history.csv and report.md. Rerunning the same "
                        "command into the same folder resumes.")
    cp = sub.add_parser("compare", help="score several models on the same logs, in one table",
                        description="Evaluate every --params file (params.json or BAM files) on the logs and write "
                        "compare.csv and compare.md: the MAE (rad) of each model overall and per trajectory type.")
    _common(cp)
    cp.add_argument("--params", required=True, nargs="+", help="parameter files (the first is the baseline row)")
    cp.add_argument("--exclude-mass", type=float, action="append", default=[], metavar="KG",
                    help="leave the logs of this mass out; repeatable")
    cp.add_argument("--only-mass", type=float, action="append", default=[], metavar="KG",
                    help="only the logs of this mass (held-out scoring); repeatable")
    cp.add_argument("--only-trajectory", action="append", default=[], metavar="NAME",
                    help="only the logs of this trajectory type (held-out scoring); repeatable")
    cm = sub.add_parser("compensate", help="a friction feed-forward in the servo's loop, on the identified bench",
                        description="Simulate the logs' goal trajectories on the bench of --params with the "
                        "firmware's P loop alone and with the identified Coulomb-viscous friction fed forward on "
                        "the voltage (gains 0, 0.5, 1); write compensation.csv and compensation.md (tracking MAE).")
    _common(cm)
    cm.add_argument("--params", required=True, help="the identified params.json (or a BAM file)")
    cv = sub.add_parser("crossval", help="fit without each mass (or trajectory type), score on it",
                        description="Cross-validation: for every value of --by (each mass, or each trajectory type), "
                        "fit every --model on the other logs and score it on the held-out ones beside each "
                        "--baseline file; write crossval.csv, crossval.md and crossval.json, and each fit's folder "
                        "<out>/<model>/<fold>/ (resumable: the same command goes on).")
    _common(cv)
    cv.add_argument("--model", required=True, nargs="+", help="models to fit (m1 ... m6, or registered laws)")
    cv.add_argument("--by", default="mass", choices=("mass", "trajectory", "kp"),
                    help="what a fold holds out (mass; kp: a firmware gain, as BAM validates)")
    cv.add_argument("--folds", type=int, default=None, metavar="N",
                    help="deal the --by values into N folds in turn (--by kp --folds 2: fit on half the gains, "
                    "score on the other half, both ways; default: one fold per value)")
    cv.add_argument("--free", nargs="*", default=[], metavar="NAME",
                    help="firmware constants to fit beside the description's (e.g. error_gain_ratio goal_rate)")
    cv.add_argument("--baseline", nargs="*", default=[], help="fixed parameter files scored on the same folds")
    cv.add_argument("--budget", type=int, default=1000, help="evaluations per CMA-ES run of a fit (default 1000)")
    cv.add_argument("--restarts", type=int, default=None, help="CMA-ES runs after the first in each fit, the "
                    "population doubled each time (IPOP; default 2, fit.RESTARTS)")
    cv.add_argument("--seed", type=int, default=1, help="CMA-ES seed (default 1)")
    cv.add_argument("--chain", action="store_true",
                    help="start each model from the one before it in the same fold (BAM's M1 -> M3 -> M6)")
    cv.add_argument("--no-progress", action="store_true", help="no progress bar")
    _common(ft)
    ft.add_argument("--model", required=True, help="m1 ... m6 (BAM's models), or a registered law's name")
    ft.add_argument("--budget", type=int, default=1000, help="evaluations of all the logs per CMA-ES run (default "
                    "1000)")
    ft.add_argument("--restarts", type=int, default=None, help="CMA-ES runs after the first, from the same start "
                    "with the population doubled each time and the next seed (IPOP; default 2, fit.RESTARTS): "
                    "budget x (1 + restarts) evaluations in all")
    ft.add_argument("--seed", type=int, default=1, help="CMA-ES seed (default 1)")
    ft.add_argument("--start", help="a params.json (or BAM file) to start from: every constant it gives, fixed or "
                    "free, is the start (default: the middle of the search ranges, the description's values)")
    ft.add_argument("--free", nargs="*", default=[], metavar="NAME",
                    help="firmware constants to fit beside the description's [fit] free (e.g. error_gain_ratio "
                    "goal_rate: BAM frees them on the STS3215)")
    ft.add_argument("--exclude-mass", type=float, action="append", default=[], metavar="KG",
                    help="leave the logs of this mass out (cross-validation); repeatable")
    ft.add_argument("--exclude-trajectory", action="append", default=[], metavar="NAME",
                    help="leave the logs of this trajectory type out; repeatable")
    ft.add_argument("--no-progress", action="store_true", help="no progress bar")


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--logs", required=True, help="a folder of logs (.json, .json.gz, .csv, run folders) or one log")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--workers", type=int, default=1, help="parallel processes or Ray actors (default 1)")
    p.add_argument("--executor", default="local", help="local (worker processes, default) or ray")
    p.add_argument("--address", help="a Ray cluster's address (with --executor ray; default: a local instance)")
    p.add_argument("--actuator", metavar="NAME|FILE",
                   help="the servo's description (a shipped name or a FILE.toml), in place of the one the logs' "
                   "motor field and the parameter files name")


def _select(logs, masses, trajectories):
    keep = [lg for lg in logs if not any(abs(lg.mass - m) < 1e-6 for m in masses) and lg.trajectory not in trajectories]
    if not keep:
        raise ConfigError("--exclude-mass", "exclusions that leave some logs to fit on")
    return keep


def run(args: argparse.Namespace) -> int:
    """Run ``mjfriction identify <command>`` with the parsed ``args``; returns the exit status."""
    from ..actuators.description import find
    from .choice import choose_description, override_note
    from .logs import read_logs
    from .model import read_model

    if args.identify_command == "actuators":
        from .actuator_table import actuator_table

        print(actuator_table())
        return 0
    for key in ("workers",) + (("budget",) if args.identify_command in ("fit", "crossval") else ()):
        if getattr(args, key) < 1:
            raise ConfigError(f"--{key}", "a positive whole number", got=getattr(args, key), has_got=True)
    if getattr(args, "restarts", None) is not None and args.restarts < 0:
        raise ConfigError("--restarts", "a whole number of runs, 0 or more", got=args.restarts, has_got=True)
    from ..sweep.executors import check_executor_args

    check_executor_args(args.executor, args.workers, args.address)
    pool = {"workers": args.workers, "executor": args.executor, "address": args.address}
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", "a folder", got=str(out), has_got=True)
    override = find(args.actuator) if args.actuator else None
    logs = read_logs(args.logs)
    files = {"compare": lambda: args.params, "compensate": lambda: [args.params], "evaluate": lambda: [args.params],
             "crossval": lambda: args.baseline,
             "fit": lambda: [args.start] if args.start else []}[args.identify_command]()
    models = [(str(f), read_model(f, override)) for f in files]
    d = choose_description(logs, models, override)
    note = override_note(logs, models, d) if override is not None else None
    if note:
        print(note)
    if args.identify_command == "compare":
        from .compare import compare

        if args.only_mass:
            logs = [lg for lg in logs if any(abs(lg.mass - m) < 1e-6 for m in args.only_mass)]
        if args.only_trajectory:
            logs = [lg for lg in logs if lg.trajectory in args.only_trajectory]
        logs = _select(logs, args.exclude_mass, [])
        table = compare(logs, [m for _, m in models], args.params, out, **pool)
        print(table.read_text(encoding="utf-8"))
        return 0
    if args.identify_command == "compensate":
        from .compensate import compensate

        if d.mode != "voltage":
            raise ConfigError("--params", f"a voltage-mode servo (the feed-forward acts on the duty cycle; {d.name} "
                              f"runs {d.mode})", file=args.params)
        table = compensate(logs, models[0][1], out)
        print(table.read_text(encoding="utf-8"))
        return 0
    if args.identify_command == "evaluate":
        from .evaluate import Evaluator, write_evaluation

        model = models[0][1]
        _check_physics_dt(args.physics_dt, logs)
        unsupplied = [lg.name for lg in logs if lg.vin is None]
        if unsupplied and model.actuator.mode == "voltage" and model.actuator.vin is not None:
            print(f"note: {len(unsupplied)} of {len(logs)} logs give no supply: they run at the params file's "
                  f"plant.vin, {model.actuator.vin:g} V", file=sys.stderr)
        with Evaluator(logs, physics_dt=args.physics_dt, **pool) as ev:
            sims = ev.simulate(model)
        s = write_evaluation(out, logs, sims, model)
        by = ", ".join(f"{k} {v:.4f}" for k, v in s["mae_by_trajectory"].items())
        print(f"{model.model} on {d.name}: MAE {s['mae']:.4f} rad over {len(logs)} logs ({by}); wrote "
              f"{out / 'summary.json'}")
        if s["diverged"]:  # each such log scored pi rad: the MAE above is no measure of the model
            from .bench import DIVERGED_MAE

            print(f"mjfriction: the simulation diverged on {len(s['diverged'])} of {len(logs)} logs (each scored "
                  f"{DIVERGED_MAE:.4f} rad): {', '.join(s['diverged'])}", file=sys.stderr)
            return 1
        return 0
    if args.identify_command == "crossval":
        return _crossval(args, logs, out, pool, d, dict(models))
    from .fit import fit, space_for
    from .report import write_fit_report

    logs = _select(logs, args.exclude_mass, args.exclude_trajectory)
    start = models[0][1] if args.start else None
    space_for(args.model, d, tuple(args.free))  # an unknown model or constant: one line, before anything runs
    from .fit import RESTARTS

    restarts = RESTARTS if args.restarts is None else args.restarts
    bar = None if args.no_progress else _bar(args.budget * (1 + restarts), f"fit {args.model} ({d.name})")

    def progress(n, total, best):
        if bar is not None:
            bar.set(n, postfix=f"best {best:.5f} rad")
    try:
        model = fit(logs, args.model, out, description=d, budget=args.budget, seed=args.seed, start=start,
                    restarts=restarts,
                    free=tuple(args.free), progress=progress, **pool)
    finally:
        if bar is not None:
            bar.close()
    write_fit_report(out, logs, model, **pool)
    print(f"{args.model} on {d.name}: training MAE {model.training['mae']:.4f} rad on {len(logs)} logs after "
          f"{model.training['evaluations']} evaluations; wrote {out / 'params.json'}", file=sys.stdout)
    return 0


def _check_physics_dt(h: float | None, logs) -> None:
    """``--physics-dt``: a finite step > 0 that divides every log's sample period (one line otherwise)."""
    if h is not None:
        from .bench import substeps

        substeps(h, [lg.dt for lg in logs])


def _bar(total: int, desc: str):
    from ..run.progress import Progress
    return Progress(total, desc, unit="evaluations")


def _crossval(args: argparse.Namespace, logs, out: Path, pool: dict, d, read: dict) -> int:
    from .crossval import FOLD_KEYS, crossvalidate
    from .fit import space_for

    for name in args.model:
        space_for(name, d, tuple(args.free))  # an unknown model: one line, before any fit starts
    baselines = {}
    for p in args.baseline:  # named folder/file: published/m1, runs/fit_m1/params
        name = f"{Path(p).parent.name}/{Path(p).name.removesuffix('.json')}"
        if name in baselines or name in args.model:
            raise ConfigError("--baseline", "files of distinct names (folder/file)", got=p, has_got=True)
        baselines[name] = read[str(p)]
    folds = sorted({FOLD_KEYS[args.by](lg) for lg in logs})
    if len(folds) < 2:
        raise ConfigError("--by", f"logs of at least two {args.by} values to hold out in turn", got=folds,
                          has_got=True)
    if args.folds is not None:
        if not 2 <= args.folds <= len(folds):
            raise ConfigError("--folds", f"a number of folds from 2 to the {len(folds)} {args.by} values of the "
                              "logs", got=args.folds, has_got=True)
    state = {"bar": None, "desc": None}

    def progress(desc, n, total, best):
        if args.no_progress:
            return
        if state["desc"] != desc:
            if state["bar"] is not None:
                state["bar"].close()
            state["bar"], state["desc"] = _bar(total, desc), desc
        state["bar"].set(n, postfix=f"best {best:.5f} rad")
    try:
        doc = crossvalidate(logs, args.model, out, description=d, by=args.by, folds=args.folds,
                            baselines=baselines,
                            budget=args.budget, seed=args.seed, chain=args.chain, free=tuple(args.free),
                            **({} if args.restarts is None else {"restarts": args.restarts}),
                            progress=progress, **pool)
    finally:
        if state["bar"] is not None:
            state["bar"].close()
    print((out / "crossval.md").read_text(encoding="utf-8"))
    print("held out, all folds: " + ", ".join(f"{k} {v:.4f} rad" for k, v in doc["held_mae_all"].items()))
    return 0
