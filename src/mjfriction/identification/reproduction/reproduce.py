"""The identification's reproduction (``mjfriction identify-report``, a section of ``mjfriction report``).

1. **Every actuator against BAM's own simulator.** The logs of ``data/bam_synthetic`` (BAM's ``Simulator`` run
   from BAM's published M1 and M6 of each actuator on five trajectory types at two gains,
   ``tools/bam_synthetic_logs.py``) replayed on the bench from the same files, no option: the mean and worst
   |q_ours - q_BAM| per actuator and model, within :data:`SYNTH_MEAN_TOL` and :data:`SYNTH_LOG_TOL` (their
   derivation: ``docs/your-own-servo.md``, "Validation").
   The same with BAM's position update made MuJoCo's (``data/bam_synthetic_euler``, M1-M6): what is left is the
   bench's point-mass inertia and, for the Stribeck laws, the stick solve's hold at the static level
   (:data:`EULER_M1_TOL`, :data:`EULER_HOLD_TOL`).
2. **The STS3215 on its 180 measured logs.** BAM's published M1-M6 on the bench against BAM's own scores
   (:data:`BAM_SCORES`, within 5 %), and the shipped fits (``models/servo_pendulum/identified``) on the bench
   and, as measured with ``tools/bam_score.py`` in BAM's simulator, :data:`OURS_IN_BAM`.

BAM's source is not part of this project, so the two numbers from BAM's simulator are constants measured with
the tools named; everything else is computed here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...paths import models_dir, repo_data_dir
from ...reporting.reproduction import Context, Part, Table, run_stages
from ..bench import log_mae, simulate_logs
from ..evaluate import Evaluator
from ..logs import read_log, read_logs
from ..model import read_model

__all__ = ["reproduce", "STAGES", "SYNTH_MEAN_TOL", "SYNTH_LOG_TOL", "EULER_M1_TOL", "EULER_HOLD_TOL", "BAM_SCORES",
           "OURS_IN_BAM", "PUBLISHED_TOL"]

SYNTH_MEAN_TOL, SYNTH_LOG_TOL = 0.01, 0.04
"""rad: the bench against BAM's simulator, a mean over an actuator's logs of one model and a single log. Measured
1.4e-3 (erob80_100) ... 5.7e-3 (mx64 M6) a mean, 0.023 the worst log (a free swing after the torque is released).
By construction BAM advances q by dq dt + a dt^2/2 after the velocity update, MuJoCo's Euler by dq dt; with
BAM's position update made MuJoCo's the means fall to 1e-12 ... 7e-7 rad (the next stage). The tolerance is 1.8x
the worst mean measured and a third of the best score on real logs; a log 0.04."""

EULER_M1_TOL, EULER_HOLD_TOL = 1e-7, 1e-3
"""rad: the bench against BAM's simulator with MuJoCo's position update, the worst sample of an actuator's logs:
M1 (Coulomb-viscous: BAM's clip is the stick solve exactly) within the 1e-10 kg·m² of the bench's point mass
(measured 7.5e-8); M2-M6 within the hold at the static level where a Stribeck drop lies between the torque and
the friction at speed (measured 5.2e-4, MX-106 M5). ``tests/system/test_bam_euler.py`` holds the same bounds."""

BAM_SCORES = {"m1": 0.0342, "m2": 0.0332, "m3": 0.0328, "m4": 0.0317, "m5": 0.0314, "m6": 0.0313}
"""rad: BAM's published STS3215 files in BAM's own simulator on the 180 logs (``tools/bam_score.py``, which
reproduces ``shared/reference/sts3215/README.md``'s numbers: M1 0.03420, M6 0.03129)."""

OURS_IN_BAM = {"m1": 0.03259, "m2": 0.03160, "m3": 0.03092, "m4": 0.03005, "m5": 0.03046, "m6": 0.02990}
"""rad: the shipped fits converted to BAM's format (``tools/to_bam.py``) and scored in BAM's own simulator on the
same logs (``tools/bam_score.py``, 2026-12-24; m1_firmware 0.03105, m3_firmware 0.02938, m4_firmware 0.02840)."""

PUBLISHED_TOL = 0.05
"""BAM's published files on the bench: within 5 % of BAM's own scores (the issue's criterion)."""

_MODELS = ("m1", "m2", "m3", "m4", "m5", "m6")
_LAWS = ("m1_firmware", "m3_firmware", "m4_firmware", "stribeck", "lugre", "classical", "dahl", "karnopp")
"""The other shipped fits: M1, M3 and M4 with the firmware's goal rate and error-gain ratio freed, the other laws."""


def _data() -> Path:
    data = repo_data_dir()
    if data is None:
        raise FileNotFoundError("the identification's report needs the checkout's data/ folder (measured and "
                                "BAM-simulated logs)")
    return data


def _replayed(data: str, what: str, progress):
    """Each (actuator folder, model, logs, model file read, our angles) of a folder of BAM-simulated logs."""
    root = _data() / data
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        for model in _MODELS:
            params = folder / "published" / f"{model}.json"
            if not params.is_file():
                continue
            progress(f"identification: {folder.name} {model} against BAM's simulator{what}")
            logs = [read_log(p) for p in sorted((folder / "logs").glob(f"{model}_*.json.gz"))]
            m = read_model(params)
            yield folder, model, logs, m, simulate_logs(logs, m.law, m.actuator)


def _synthetic(out: Path, progress) -> tuple[list[list], list[tuple], Path]:
    from ...analysis.plots import save_figure, subplots

    rows, checks, shown = [], [], []
    for folder, model, logs, m, sims in _replayed("bam_synthetic", "", progress):
        e = np.array([log_mae(lg, q) for lg, q in zip(logs, sims, strict=True)])
        worst = int(np.argmax(e))
        rows.append([folder.name, m.actuator.mode, model, len(logs), f"{e.mean():.2e}", f"{e[worst]:.2e}",
                     logs[worst].name])
        checks.append((f"{folder.name} {model}: mean |q_ours - q_BAM| over {len(logs)} logs (rad)",
                       float(e.mean()), f"< {SYNTH_MEAN_TOL} (each log < {SYNTH_LOG_TOL})",
                       e.mean() < SYNTH_MEAN_TOL and e.max() < SYNTH_LOG_TOL))
        if model == "m1":
            pick = next(i for i, lg in enumerate(logs) if lg.trajectory == "sin_time_square")
            shown.append((folder.name, logs[pick], sims[pick]))
    fig, axes = subplots(len(shown), 1, figsize=(9, 1.9 * len(shown) + 0.6), squeeze=False, sharex=True)
    for ax, (name, lg, q) in zip(axes[:, 0], shown, strict=True):
        t = lg.t - lg.t[0]
        ax.plot(t, lg.goal, color="0.6", lw=0.8, label="goal")
        ax.plot(t, lg.position, color="k", lw=1.0, label="BAM's simulator")
        ax.plot(t, q, color="C3", lw=1.0, ls="--", label="ours")
        ax.set_ylabel(f"{name}\nq (rad)", fontsize=8)
        ax.set_title(f"{lg.name} (kp {lg.kp:g}): mean |diff| {log_mae(lg, q):.1e} rad", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="upper left")
    axes[-1, 0].set_xlabel("t (s)")
    fig_path = save_figure(fig, out / "actuators_vs_bam.png",
                           "Every actuator's bench against BAM's own simulator (the chirp, BAM's M1)")
    return rows, checks, fig_path


def _euler(progress) -> tuple[list[list], list[tuple]]:
    rows, checks = [], []
    for folder, model, logs, _, sims in _replayed("bam_synthetic_euler", " with MuJoCo's integrator", progress):
        gaps = [np.abs(q - lg.position) for lg, q in zip(logs, sims, strict=True)]
        worst = max(float(g.max()) for g in gaps)
        bound = EULER_M1_TOL if model == "m1" else EULER_HOLD_TOL
        rows.append([folder.name, model, len(logs), f"{np.mean([g.mean() for g in gaps]):.1e}", f"{worst:.1e}"])
        checks.append((f"{folder.name} {model}: worst |q_ours - q_BAM| with MuJoCo's position update (rad)",
                       worst, f"< {bound:g}", worst < bound))
    return rows, checks


def _euler_part(ctx: Context) -> Part:
    """Every actuator against BAM's simulator with MuJoCo's position update."""
    rows, checks = _euler(ctx.progress)
    return Part(files={"actuators_euler": Table(
        "actuators_euler", "Every actuator against BAM's simulator with MuJoCo's position update",
        "Logs BAM's Simulator wrote with its position update made MuJoCo's semi-implicit Euler (q + dq_new dt; "
        "tools/bam_synthetic_logs.py --integrator mujoco, data/bam_synthetic_euler), replayed from the same "
        f"files. What is left: the bench's point-mass inertia (1e-10 kg·m², M1 within {EULER_M1_TOL:g} rad) and, "
        "where a Stribeck drop lies between the torque and the friction at speed, the stick solve's hold at the "
        f"static level where BAM's clip reverses for a step (within {EULER_HOLD_TOL:g} rad).",
        ["actuator", "BAM model", "logs", "mean |q_ours - q_BAM| (rad)", "worst sample (rad)"], rows)},
        checks=checks)


def _sts3215(out: Path, progress) -> tuple[list[list], list[list], list[tuple], dict, Path]:
    from ...analysis.plots import save_figure, subplots

    data = _data() / "sts3215"
    shipped = models_dir() / "servo_pendulum" / "identified"
    logs = read_logs(data / "logs")
    scores: dict[str, dict[str, float]] = {"published": {}, "ours": {}}
    with Evaluator(logs, workers=2) as ev:
        for m in _MODELS:
            progress(f"identification: STS3215 {m}, published and shipped")
            scores["published"][m] = float(np.mean(ev.maes(read_model(data / "published" / f"{m}.json"))))
            scores["ours"][m] = float(np.mean(ev.maes(read_model(shipped / f"{m}.json"))))
        laws = {law: float(np.mean(ev.maes(read_model(shipped / f"{law}.json")))) for law in _LAWS}
    rows = [[m.upper(), f"{BAM_SCORES[m]:.4f}", f"{scores['published'][m]:.4f}",
             f"{100 * (scores['published'][m] / BAM_SCORES[m] - 1):+.1f} %", f"{scores['ours'][m]:.4f}",
             f"{OURS_IN_BAM[m]:.4f}"] for m in _MODELS]
    law_rows = [[law, f"{v:.4f}"] for law, v in laws.items()]  # fit, score
    checks = [(f"BAM's published {m.upper()} on the bench, against BAM's {BAM_SCORES[m]} (rad)",
               scores["published"][m], f"within {PUBLISHED_TOL:.0%}",
               abs(scores["published"][m] / BAM_SCORES[m] - 1) < PUBLISHED_TOL) for m in _MODELS]
    checks += [(f"the shipped {m.upper()} below the published one on the bench (rad)", scores["ours"][m],
                f"< {scores['published'][m]:.4f}", scores["ours"][m] < scores["published"][m]) for m in _MODELS]
    fig, ax = subplots(1, 1, figsize=(8, 3.6))
    x = np.arange(len(_MODELS))
    for i, (label, vals) in enumerate((("published, BAM's simulator", BAM_SCORES),
                                       ("published, our bench", scores["published"]),
                                       ("shipped fit, BAM's simulator", OURS_IN_BAM),
                                       ("shipped fit, our bench", scores["ours"]))):
        ax.bar(x + (i - 1.5) * 0.2, [vals[m] for m in _MODELS], 0.2, label=label)
    ax.set_xticks(x, [m.upper() for m in _MODELS])
    ax.set_ylabel("MAE over 180 logs (rad)")
    ax.set_ylim(0.027, 0.035)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(True, axis="y", alpha=0.3)
    fig_path = save_figure(fig, out / "sts3215_fits.png", "The STS3215's 180 measured logs: BAM's fits and ours, "
                           "in both simulators")
    return rows, law_rows, checks, {**scores, "laws": laws}, fig_path


def _actuators(ctx: Context) -> Part:
    """Every actuator of BAM's table on the bench, against BAM's own simulator."""
    rows, checks, figure = _synthetic(ctx.out, ctx.progress)
    return Part(files={"actuators_figure": figure, "actuators": Table(
        "actuators", "Every actuator of BAM's table on the bench, against BAM's own simulator",
        "Logs BAM's Simulator wrote from BAM's published files (tools/bam_synthetic_logs.py: lift_and_drop, "
        "sin_time_square, up_and_down, sin_sin, steps at two gains), replayed from the same files with no option. "
        f"Tolerance {SYNTH_MEAN_TOL} rad a mean, {SYNTH_LOG_TOL} rad a log; the difference by construction is the "
        "position update (BAM's dq dt + a dt^2/2, MuJoCo's dq dt).",
        ["actuator", "firmware", "BAM model", "logs", "mean |q_ours - q_BAM| (rad)", "worst log (rad)", "worst log"],
        rows)}, checks=checks)


def _sts3215_logs(ctx: Context) -> Part:
    """The STS3215's 180 measured logs: BAM's published fits and the shipped ones."""
    sts_rows, law_rows, checks, scores, figure = _sts3215(ctx.out, ctx.progress)
    return Part(files={"sts3215_figure": figure, "sts3215": Table(
        "sts3215", "The STS3215's 180 measured logs: BAM's published fits and the shipped ones",
        "MAE in BAM's convention (each log's mean |q_sim - q_log|, averaged over logs). BAM's simulator: "
        "tools/bam_score.py (the shipped fits converted by tools/to_bam.py). The shipped fits were fitted on these "
        "logs (training scores); held-out scores: docs/identification.md.",
        ["model", "published, BAM's simulator (rad)", "published, our bench (rad)", "difference",
         "shipped fit, our bench (rad)", "shipped fit, BAM's simulator (rad)"], sts_rows),
        "laws": Table("sts3215_laws", "The STS3215's 180 logs: the other shipped fits",
                      "models/servo_pendulum/identified/<name>.json on the bench: M1, M3 and M4 with the firmware's "
                      "goal rate and error-gain ratio freed (`--free error_gain_ratio goal_rate`, each from the one "
                      "before), and the other laws.", ["shipped fit", "our bench (rad)"], law_rows)},
        checks=checks, summary=scores)


STAGES = (_actuators, _euler_part, _sts3215_logs)
"""The identification's reproduction, stage by stage (:mod:`mjfriction.reporting.reproduction`)."""


def reproduce(out: str | Path, quick: bool = False, progress=print) -> dict[str, Path]:
    """Write ``actuators.md``/``.csv``, ``actuators_euler.md``/``.csv``, ``sts3215.md``/``.csv``,
    ``sts3215_laws.md``/``.csv``, the two figures,
    ``checks.json`` and ``identification.json`` into ``out`` (``quick``: the same, it takes seconds)."""
    return run_stages(out, STAGES, quick=quick, progress=progress, summary="identification")
