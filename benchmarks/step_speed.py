"""Microseconds per time step of a whole trial (both agents sensing and acting, a random CA
policy), per EA, for the segment loop (``run_trial``'s default) and the step-by-step loop
(``segments=False``), against a bare pymunk loop over the same two bodies (two velocity writes
and ``space.step`` a step), measured in one run, interleaved; and the whole loop per step
with each built-in learner (ps, q, sarsa) beside the random policy.

    python benchmarks/step_speed.py [--steps N] [--repeats R]
    python benchmarks/step_speed.py --readings [--steps N] [--repeats R]
    python benchmarks/step_speed.py --obstacles [--steps N] [--repeats R]
    python benchmarks/step_speed.py --baseline REV [--steps N] [--repeats R] [--chunks C]

``--readings`` times issue 15's readings (``sim.sensor_layout``, ``sim.flee_mode``,
``sim.random_redraw``, the literal flee speed) against round 1's, interleaved repeat by
repeat: the segment loop and the step-by-step loop with a random CA, and the segment loop
with the profit-sharing learner.

``--obstacles`` times the segment loop against the step-by-step loop per EA in worlds with
obstacles (issue 27; ``OBSTACLE_WORLDS``: four rooms, and a cluttered square), every trial
from random starts (``sim.starts.trial_starts``), and prints the ratio step-by-step / segments.

``--baseline REV`` checks out REV (any git revision) into a temporary worktree and times the
same measurements there and here, in one subprocess per tree (``PYTHONPATH`` pointing at it),
interleaved in short chunks, and prints the median of each and the ratio current / REV per
EA. Run it with ``PYTHONPATH`` at this checkout (the installed package may
point at another one). Both trees play one world, whatever their defaults: ``--layout``
(default ``split``, the layout of every commit before ``other16`` became the default) is
given to both as ``sim.sensor_layout``, and before timing each tree plays the same trials
(``digest``); the comparison stops if their results differ (the trees would do other work).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from sim import Policy, RandomPolicy, WorldParams, make_escape_strategy, run_trial
from sim.sensing import SENSOR_LAYOUTS
from sim.world import World

ROOT = Path(__file__).resolve().parents[1]
TASKS = ("static", "flee", "random")
#: The built-in learners timed beside the random policy (``learning.make_learner`` names).
LEARNERS = ("ps", "q", "sarsa")


def trial_us_per_step(
    params: WorldParams, task: str, min_steps: int, seed: int, learner: str | None = None,
    **options: Any,
) -> float:
    """Per-step time of whole trials with a random CA policy, or with a learner (``ps``,
    ``q``, ``sarsa``: ``learning.make_learner``'s names; kept across trials, as in a run);
    ``options`` go to ``run_trial`` (``segments=False``: the step-by-step loop)."""
    steps = 0
    elapsed = 0.0
    trial = 0
    escape = make_escape_strategy(task, params)
    ea_rng = random.Random(seed + 1)
    ps = None
    if learner:
        from learning import LearningParams, make_learner

        ps = make_learner(learner, LearningParams(), random.Random(seed))
    while steps < min_steps:
        policy: Policy = ps if ps is not None else RandomPolicy(random.Random(seed * 1000 + trial))
        start = time.perf_counter()
        if ps is not None:
            ps.begin_trial()
        if getattr(params, "starts", "fixed") != "fixed":  # (a baseline may predate the key)
            from sim.starts import trial_starts

            options["starts"] = trial_starts(params, seed, trial + 1)
        result = run_trial(params, policy, escape, ea_rng, **options)
        if ps is not None:
            ps.end_trial(result.success)
        elapsed += time.perf_counter() - start
        steps += result.steps
        trial += 1
    return elapsed / steps * 1e6


def bare_us_per_step(params: WorldParams, steps: int) -> float:
    """Set both velocities and step, nothing else (the floor any trial loop pays)."""
    world = World(params)
    ca, ea, space = world.ca, world.ea, world.space
    start = time.perf_counter()
    for i in range(steps):
        v = 0.5 if i % 400 < 200 else -0.5
        ca.velocity = (v, 0.0)
        ea.velocity = (0.0, v)
        space.step(1.0)
    return (time.perf_counter() - start) / steps * 1e6


def raw_us_per_step(params: WorldParams, steps: int) -> float:
    """Chipmunk's step alone, as the segment loop calls it (the floor of a segment)."""
    world = World(params)
    world.ca.velocity = (0.5, 0.0)
    world.ea.velocity = (0.0, 0.25)
    world.space.step(1.0)
    raw = world.raw()
    step, handle = raw.step, raw.space
    start = time.perf_counter()
    for _ in range(steps):
        step(handle, 1.0)
    return (time.perf_counter() - start) / steps * 1e6


def measure(what: str, steps: int, seed: int, layout: str) -> float:
    """One measurement with the ``sim`` that is on the path: ``bare`` or an EA's name
    (``run_trial`` with a random CA policy), in sensor layout ``layout``."""
    params = WorldParams(sensor_layout=layout)
    if what == "bare":
        return bare_us_per_step(params, steps)
    return trial_us_per_step(params, what, steps, seed)


def digest(layout: str, trials: int = 20) -> str:
    """What the ``sim`` on the path plays: ``trials`` trials per EA with a seeded random CA
    policy, their steps, energies, events and final centres (``repr``: every bit)."""
    params = WorldParams(sensor_layout=layout)
    played = []
    for task in TASKS:
        escape, ea_rng = make_escape_strategy(task, params), random.Random(7)
        for trial in range(trials):
            result = run_trial(params, RandomPolicy(random.Random(trial)), escape, ea_rng,
                               record=True)
            traj = result.trajectory
            assert traj is not None
            played.append(repr((result.steps, result.energy_left, result.events,
                                traj.ca_x[-1], traj.ca_y[-1], traj.ea_x[-1], traj.ea_y[-1])))
    return hashlib.sha256("\n".join(played).encode()).hexdigest()


def serve() -> None:
    """Answer measurement requests, one JSON line in and one out, until stdin closes (the
    process a baseline comparison keeps open in each tree)."""
    for line in sys.stdin:
        request = json.loads(line)
        if request["what"] == "digest":
            print(json.dumps(digest(request["layout"])), flush=True)
            continue
        print(json.dumps(measure(request["what"], request["steps"], request["seed"],
                                 request["layout"])), flush=True)


class _Server:
    """A ``serve`` subprocess running with ``PYTHONPATH`` at one tree."""

    def __init__(self, tree: Path, cpu: int | None) -> None:
        env = {**os.environ, "PYTHONPATH": str(tree)}
        self.proc = subprocess.Popen(
            [sys.executable, str(Path(__file__).resolve()), "--serve"],
            env=env, cwd=tree, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
            # Both trees on one CPU: a process on a busier core would bias the ratio.
            preexec_fn=None if cpu is None else lambda: os.sched_setaffinity(0, {cpu}),
        )

    def ask(self, request: dict[str, Any]) -> Any:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def measure(self, what: str, steps: int, seed: int, layout: str) -> float:
        return float(self.ask({"what": what, "steps": steps, "seed": seed, "layout": layout}))

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


def compare_with(rev: str, steps: int, repeats: int, chunks: int, layout: str) -> None:
    """Time this checkout against ``rev`` (a temporary worktree) and print the medians and
    their ratio.

    The machine's speed drifts by tens of per cent within a second (a shared machine), so
    each repeat splits its ``steps`` into ``chunks`` short measurements, the two trees taking
    turns chunk by chunk, with which one goes first alternating; a repeat's ratio is the
    median of its chunks' paired ratios, and the result is the median over repeats. Each
    repeat starts fresh processes, in alternating order, both pinned to one CPU: a process's
    memory layout, start order and core alone can shift its speed by a few per cent. Both
    trees run in sensor layout ``layout`` and must play the same trials (``digest``).
    """
    keys = ("bare", *TASKS)
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    cpu = cpus[-1] if cpus else None
    with tempfile.TemporaryDirectory(prefix="step-speed-") as tmp:
        old = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet",
                        str(old), rev], check=True)
        servers: dict[str, _Server] = {}
        try:
            label = subprocess.run(["git", "-C", str(old), "rev-parse", "--short", "HEAD"],
                                   capture_output=True, text=True, check=True).stdout.strip()
            trees = {"current": ROOT, label: old}
            servers = {name: _Server(trees[name], cpu) for name in trees}
            played = {name: s.ask({"what": "digest", "layout": layout})
                      for name, s in servers.items()}
            for server in servers.values():
                server.close()
            servers = {}
            if len(set(played.values())) != 1:
                raise SystemExit(f"the trees play other trials in layout {layout!r}: "
                                 f"{played} (their defaults differ: pin them with --layout)")
            print(f"same trials in both trees (sensor layout {layout}): {played['current']}",
                  file=sys.stderr, flush=True)
            ratios: dict[str, list[float]] = {k: [] for k in keys}
            times: dict[str, dict[str, list[float]]] = {
                name: {k: [] for k in keys} for name in trees}
            for r in range(repeats):
                names = list(trees) if r % 2 == 0 else list(reversed(trees))
                servers = {name: _Server(trees[name], cpu) for name in names}
                chunk_ratios: dict[str, list[float]] = {k: [] for k in keys}
                chunk_times: dict[str, dict[str, list[float]]] = {
                    name: {k: [] for k in keys} for name in trees}
                for c in range(chunks):
                    order = names if c % 2 == 0 else names[::-1]
                    for k in keys:
                        got = {name: servers[name].measure(k, steps // chunks, r * chunks + c,
                                                                 layout)
                               for name in order}
                        chunk_ratios[k].append(got["current"] / got[label])
                        for name in trees:
                            chunk_times[name][k].append(got[name])
                for server in servers.values():
                    server.close()
                servers = {}
                for k in keys:
                    ratios[k].append(statistics.median(chunk_ratios[k]))
                    for name in trees:
                        times[name][k].append(statistics.median(chunk_times[name][k]))
                print(f"  repeat {r + 1}/{repeats} done", file=sys.stderr, flush=True)
        finally:
            for server in servers.values():
                server.close()
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=False)
    print(f"us/step, median of {repeats} repeats, each of {chunks} interleaved chunks of "
          f"{steps // chunks} steps; random CA policy; sensor layout {layout}; 'bare' = 2 "
          "velocity writes + space.step")
    print(f"{'':<8}{'current':>9}{label:>9}{'ratio':>8}   ratio per repeat")
    for k in keys:
        each = " ".join(f"{x:.3f}" for x in ratios[k])
        print(f"{k:<8}{statistics.median(times['current'][k]):>9.3f}"
              f"{statistics.median(times[label][k]):>9.3f}"
              f"{statistics.median(ratios[k]):>8.3f}   {each}")


#: The readings timed by ``--readings``: (label, task, WorldParams keys), round 1's first.
READINGS: list[tuple[str, str, dict[str, object]]] = [
    *((f"{layout} {task}", task, {"sensor_layout": layout})
      for layout in SENSOR_LAYOUTS for task in TASKS),
    ("flee all17", "flee", {"flee_mode": "all17"}),
    ("flee away3 speed 1", "flee", {"flee_speed": 1.0}),
    ("flee all17 speed 1", "flee", {"flee_mode": "all17", "flee_speed": 1.0}),
    ("random every_step", "random", {"random_redraw": "every_step"}),
]


def readings_report(steps: int, repeats: int) -> None:
    """Each reading's segment loop, step-by-step loop and segment loop with the learner,
    interleaved repeat by repeat; medians, and the ratio to round 1's reading of its EA."""
    names = ("segments", "step-by-step", "learner")
    got: dict[str, dict[str, list[float]]] = {r[0]: {n: [] for n in names} for r in READINGS}
    for seed in range(repeats):
        for label, task, keys in READINGS:
            params = WorldParams(**keys)  # type: ignore[arg-type]
            got[label]["segments"].append(trial_us_per_step(params, task, steps, seed))
            got[label]["step-by-step"].append(
                trial_us_per_step(params, task, steps, seed, segments=False))
            got[label]["learner"].append(
                trial_us_per_step(params, task, steps, seed, learner="ps"))
        print(f"  repeat {seed + 1}/{repeats} done", file=sys.stderr, flush=True)
    print(f"us/step, median of {repeats} interleaved repeats of >= {steps} steps; 'vs split': "
          "segments (and with the learner) over round 1's reading of the same EA")
    print(f"{'reading':<28}{'segments':>10}{'step-by-step':>14}{'PS learner':>12}"
          f"{'vs split':>10}{'learner vs':>12}")
    medians = {label: {n: statistics.median(v) for n, v in row.items()}
               for label, row in got.items()}
    for label, task, _ in READINGS:
        m, base = medians[label], medians[f"split {task}"]
        print(f"{label:<28}{m['segments']:>10.3f}{m['step-by-step']:>14.3f}"
              f"{m['learner']:>12.3f}{m['segments'] / base['segments']:>10.2f}"
              f"{m['learner'] / base['learner']:>12.2f}")


#: Worlds with obstacles (``--obstacles``): four rooms joined by doors (walls 6 thick), and
#: a square cluttered with eight blocks and bars; random starts at least 100 apart.
OBSTACLE_WORLDS: dict[str, list[dict[str, Any]]] = {
    "rooms": [
        {"kind": "segment", "points": [[250, 0], [250, 200]], "thickness": 6},
        {"kind": "segment", "points": [[250, 300], [250, 500]], "thickness": 6},
        {"kind": "segment", "points": [[0, 250], [100, 250]], "thickness": 6},
        {"kind": "segment", "points": [[150, 250], [350, 250]], "thickness": 6},
        {"kind": "segment", "points": [[400, 250], [500, 250]], "thickness": 6},
    ],
    "cluttered": [
        {"kind": "polygon", "points": [[80, 80], [130, 80], [130, 130], [80, 130]]},
        {"kind": "polygon", "points": [[370, 90], [420, 70], [430, 130]]},
        {"kind": "polygon", "points": [[200, 180], [260, 200], [230, 240]]},
        {"kind": "polygon", "points": [[90, 360], [140, 330], [160, 390], [110, 420]]},
        {"kind": "polygon", "points": [[330, 330], [400, 330], [400, 400], [330, 400]]},
        {"kind": "segment", "points": [[180, 440], [320, 440]], "thickness": 8},
        {"kind": "segment", "points": [[440, 200], [440, 300]], "thickness": 8},
        {"kind": "segment", "points": [[40, 220], [120, 260]], "thickness": 5},
    ],
}


def obstacle_report(steps: int, repeats: int) -> None:
    """Per obstacle world and EA: the segment loop and the step-by-step loop, interleaved
    repeat by repeat, medians, and their ratio (the goal: step-by-step / segments >= 2)."""
    worlds = {name: WorldParams(obstacles=tables, starts="random",  # type: ignore[arg-type]
                                start_distance=100.0)
              for name, tables in OBSTACLE_WORLDS.items()}
    got: dict[tuple[str, str], tuple[list[float], list[float]]] = {
        (w, t): ([], []) for w in worlds for t in TASKS}
    for seed in range(repeats):
        for (name, task), (seg, plain) in got.items():
            seg.append(trial_us_per_step(worlds[name], task, steps, seed))
            plain.append(trial_us_per_step(worlds[name], task, steps, seed, segments=False))
        print(f"  repeat {seed + 1}/{repeats} done", file=sys.stderr, flush=True)
    print(f"us/step, median of {repeats} interleaved repeats of >= {steps} steps; random CA "
          "policy; random starts at least 100 apart")
    print(f"{'world':<11}{'EA':<8}{'segments':>10}{'step-by-step':>14}{'step/seg':>10}"
          "   step/seg per repeat")
    for (name, task), (seg, plain) in got.items():
        each = " ".join(f"{p / s:.2f}" for s, p in zip(seg, plain, strict=True))
        print(f"{name:<11}{task:<8}{statistics.median(seg):>10.3f}"
              f"{statistics.median(plain):>14.3f}"
              f"{statistics.median(plain) / statistics.median(seg):>10.2f}   {each}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="steps per measurement")
    parser.add_argument("--repeats", type=int, default=5, help="repeats; the median is shown")
    parser.add_argument("--baseline", metavar="REV",
                        help="also time git revision REV (temporary worktree), interleaved")
    parser.add_argument("--chunks", type=int, default=20,
                        help="with --baseline: interleaved chunks per repeat")
    parser.add_argument("--layout", default="split",
                        help="with --baseline: the sim.sensor_layout both trees play (default "
                             "split: the default of every commit before other16's)")
    parser.add_argument("--readings", action="store_true",
                        help="time issue 15's readings against round 1's")
    parser.add_argument("--obstacles", action="store_true",
                        help="time the segment loop against step by step with obstacles")
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve:
        serve()
        return
    if args.readings:
        readings_report(args.steps, args.repeats)
        return
    if args.obstacles:
        obstacle_report(args.steps, args.repeats)
        return
    if args.baseline:
        compare_with(args.baseline, args.steps, args.repeats, args.chunks, args.layout)
        return
    report(args.steps, args.repeats)


def report(steps: int, repeats: int) -> None:
    """The segment loop, the step-by-step loop and the bare loop per EA, interleaved repeat
    by repeat (the machine's speed drifts), medians of ``repeats``; then each learner (its
    trials are its own, so its figure is the whole loop's per step with that learner)."""
    params = WorldParams()
    names = ("segments", "step-by-step", "bare", "raw step", *LEARNERS)
    got: dict[str, dict[str, list[float]]] = {t: {n: [] for n in names} for t in TASKS}
    for seed in range(repeats):
        for task in TASKS:
            row = got[task]
            row["segments"].append(trial_us_per_step(params, task, steps, seed))
            row["step-by-step"].append(
                trial_us_per_step(params, task, steps, seed, segments=False))
            row["bare"].append(bare_us_per_step(params, steps))
            row["raw step"].append(raw_us_per_step(params, steps))
            for name in LEARNERS:
                row[name].append(trial_us_per_step(params, task, steps, seed, learner=name))
        print(f"  repeat {seed + 1}/{repeats} done", file=sys.stderr, flush=True)
    print(f"us/step, median of {repeats} interleaved repeats of >= {steps} steps; random CA "
          "policy unless said")
    print("'bare': 2 velocity writes + space.step a step (pymunk's API); 'raw step': "
          "cpSpaceStep alone")
    print(f"{'EA':<8}{'segments':>10}{'step-by-step':>14}{'bare':>8}{'raw step':>10}"
          f"{'seg/bare':>10}{'seg/step':>10}" + "".join(f"{n:>8}{'x rand':>7}" for n in LEARNERS))
    for task in TASKS:
        m = {n: statistics.median(v) for n, v in got[task].items()}
        print(f"{task:<8}{m['segments']:>10.3f}{m['step-by-step']:>14.3f}{m['bare']:>8.3f}"
              f"{m['raw step']:>10.3f}{m['segments'] / m['bare']:>10.3f}"
              f"{m['segments'] / m['step-by-step']:>10.3f}"
              + "".join(f"{m[n]:>8.3f}{m[n] / m['segments']:>7.2f}" for n in LEARNERS))
    print("ps, q, sarsa: the segment loop with that learner, over its own trials (x rand: over "
          "the random policy's segment loop). A learner's trials are not the random policy's "
          "(more selections and contacts per step), so x rand is not its calls' cost: "
          "benchmarks/learner_calls.py replays the same trials for that.")

if __name__ == "__main__":
    main()
