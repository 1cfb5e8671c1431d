"""Where a control period of ``p1_observer`` goes, in memory: the physics (the plant's step: MuJoCo and the
compiled friction), reading the true state, holding the command, the sensors, the reference, the observer,
the controller, the recorder and the loop itself (the divergence checks, the command's check, the
bookkeeping).

Each part is timed by a wrapper (``time.perf_counter_ns`` around the call); the wrapper's own cost,
measured on an empty call, is taken off every call, and the loop's share is the run's wall time less the
parts. Run ``python benchmarks/loop_breakdown.py [DURATION]`` (prints a Markdown table, µs per period).
"""

from __future__ import annotations

import dataclasses
import sys
import time

PARTS = {
    "physics (plant.step)": ("plant", "step"),
    "the true state (plant.true_state)": ("plant", "true_state"),
    "the command held (plant.set_command)": ("plant", "set_command"),
    "sensors": ("sensors", "measure"),
    "reference": ("reference", "__call__"),
    "observer": ("observer", "update"),
    "controller": ("controller", "step"),
    "recorder": ("recorder", "sample"),
}


def _overhead() -> float:
    """ns of the wrapper around an empty call."""
    def f():
        return None
    acc = [0]

    def w():
        t0 = time.perf_counter_ns()
        f()
        acc[0] += time.perf_counter_ns() - t0
    n = 200_000
    t0 = time.perf_counter_ns()
    for _ in range(n):
        w()
    return (time.perf_counter_ns() - t0 - acc[0]) / n  # the wrapper's cost outside the timed window, per call


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    duration = float(argv[0]) if argv else 100.0
    from mjfriction.run import loop as loop_mod
    from mjfriction.run.runner import run_scenario


    run_scenario("p1_observer", ["run.duration=5.0", "analysis.tail=5.0"], write=False)  # kernels loaded
    acc = {k: 0 for k in PARTS}
    calls = {k: 0 for k in PARTS}
    original = loop_mod.run_loop

    def timed_loop(parts, recorder, *rest, **kw):
        objs = {"plant": parts.plant, "controller": parts.controller, "observer": parts.observer,
                "sensors": parts.sensors, "reference": parts.reference, "recorder": recorder}

        def wrap(part, obj, meth):
            fn = getattr(obj, meth)

            def call(*a, **k):
                t0 = time.perf_counter_ns()
                try:
                    return fn(*a, **k)
                finally:
                    acc[part] += time.perf_counter_ns() - t0
                    calls[part] += 1
            return call

        class Ref:  # a callable wrapper for the reference (a dunder is looked up on the type)
            def __init__(self, fn):
                self.fn = fn

            def __call__(self, t):
                return self.fn(t)

        for part, (name, meth) in PARTS.items():
            obj = objs[name]
            if obj is None:
                continue
            if meth == "__call__":
                objs[name] = Ref(wrap(part, obj, "__call__"))
            else:
                setattr(obj, meth, wrap(part, obj, meth))
        timed = dataclasses.replace(parts, **{k: objs[k] for k in ("plant", "controller", "observer", "sensors",
                                                                      "reference")})
        return original(timed, objs["recorder"], *rest, **kw)

    import mjfriction.run.runner as runner_mod

    runner_mod.run_loop = timed_loop  # the runner's own name for it
    try:
        t0 = time.perf_counter_ns()
        res = run_scenario("p1_observer", [f"run.duration={duration}"], write=False)
        wall = time.perf_counter_ns() - t0
    finally:
        runner_mod.run_loop = original
    loop_wall = res.summary["wall_time_s"] * 1e9
    over = _overhead()
    periods = round(duration / res.scenario.run.control_period)
    print(f"p1_observer, {duration:g} s in memory: {periods} control periods, loop {loop_wall / 1e9:.3f} s "
          f"({wall / 1e9:.3f} s in all); wrapper cost {over:.0f} ns per call, taken off\n")
    print("| part | µs per control period | share of the loop |")
    print("|---|---|---|")
    parts = {k: max(0.0, acc[k] - over * calls[k]) for k in PARTS}
    for k, v in parts.items():
        print(f"| {k} | {v / periods / 1e3:.1f} | {v / loop_wall:.0%} |")
    rest = loop_wall - sum(parts.values()) - over * sum(calls.values())
    print(f"| the loop itself (checks, bookkeeping) | {rest / periods / 1e3:.1f} | {rest / loop_wall:.0%} |")
    print(f"| **all** | {loop_wall / periods / 1e3:.1f} | 100% |")


if __name__ == "__main__":
    main()
