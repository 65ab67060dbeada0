"""Microseconds per step of the environments (issue 13's speed goal), against run_trial and,
when they are importable, the peers a user would pick instead, all in one run, interleaved:

- ``PursuitEnv.step`` (the class itself, no wrappers) with a random action every step, per
  task; the same through ``gymnasium.make`` (its order-enforcing and passive-checker
  wrappers); with ``hold_actions=True`` (per world step); ``PursuitParallelEnv.step`` with
  both agents acting (``ea="agent"``);
- ``sim.TrialStepper.step`` (the trial kernel driven one step a call: what an environment's
  step is built on) with the same actions, task b;
- ``run_trial`` with a random CA policy (it selects when the paper's rule asks), per task,
  with ``segments=False`` (the step-by-step loop: every step sensed in Python, as an env's
  step is) and with its default segment stepping (runs of steps without Python in between);
- mpe2's ``simple_tag`` (1 adversary, 1 good agent, no obstacles) and PettingZoo's SISL
  ``pursuit`` (1 pursuer, 1 evader, ``n_catch=1``), random discrete actions.

Actions are drawn before the timing (Python ints), so ``action_space.sample()`` (a few µs)
is not counted; resets are not counted. Each repeat runs every measurement once, in a
rotating order; the table shows the median over repeats and the ratios of the medians.

    python benchmarks/env_speed.py [--steps N] [--repeats R]
    python benchmarks/env_speed.py --baseline REV [--steps N] [--repeats R] [--chunks C]

``--baseline REV`` checks out REV (any git revision) into a temporary worktree and times
``PursuitEnv.step`` per task and with ``hold_actions=True`` (per world step, task b) there and
here, one subprocess per tree (``PYTHONPATH`` at it, both pinned to one CPU), interleaved in
short chunks with alternating order; each repeat starts fresh processes and its ratio is the
median of its chunks' paired ratios. It prints the median ratio current / REV over the
repeats and their spread (min..max). Both trees play one world, whatever their defaults:
``--layout`` (default ``split``, the layout of every commit before ``other16`` became the
default) is given to both as ``sim.sensor_layout``, and before timing each tree plays the
same episodes (``digest``: observations, rewards and infos, both modes, every task); the
comparison stops if they differ.

The goal (issue 13): ``PursuitEnv.step`` within 3x of run_trial's step, compared with the
step-by-step loop (the like-for-like figure: segment stepping skips Python for most steps,
which no per-step API can), and at least 5x faster than ``simple_tag``'s step.

mpe2 comes with the ``bench`` extra (``pip install -e '.[bench]'``: mpe2 1.1.1 or newer,
which runs on pygame-ce); SISL's pursuit comes with PettingZoo.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
# This checkout first; a baseline's server gets its tree from PYTHONPATH instead.
if "--serve" not in sys.argv:
    sys.path.insert(0, str(ROOT))

from sim import RandomPolicy, WorldParams, make_escape_strategy, run_trial  # noqa: E402

TASKS = {"a": "static", "b": "flee", "c": "random"}
#: The peers get this fraction of the steps (they are ~50x slower).
PEER_SHARE = 20

Measure = Callable[[int, int], float]


def _actions(n: int, k: int, seed: int) -> list[int]:
    rng = random.Random(seed)
    return [rng.randrange(k) for _ in range(n)]


def env_us(task: str, *, make: bool = False, hold: bool = False,
           layout: str | None = None) -> Measure:
    """PursuitEnv.step with a random action every step (per world step with ``hold``), in
    sensor layout ``layout`` (None: the default)."""
    import gymnasium

    from experiments.envs import ENV_ID, PursuitEnv

    config = None if layout is None else {"sim.sensor_layout": layout}
    env: Any = (gymnasium.make(ENV_ID, config, task=task, hold_actions=hold) if make
                else PursuitEnv(config, task=task, hold_actions=hold))

    def measure(steps: int, seed: int) -> float:
        actions = _actions(steps, 17, seed)
        env.reset(seed=seed)
        step, elapsed, world, i = env.step, 0.0, 0, 0
        while i < steps:
            start = time.perf_counter()
            while i < steps:
                _, _, terminated, truncated, info = step(actions[i])
                i += 1
                world += info["world_steps"] if hold else 1
                if terminated or truncated:
                    break
            elapsed += time.perf_counter() - start
            env.reset()
        return elapsed / world * 1e6

    return measure


def parallel_us(task: str) -> Measure:
    """PursuitParallelEnv.step, both agents acting."""
    from experiments.envs.parallel import PursuitParallelEnv

    env = PursuitParallelEnv(task=task, ea="agent")
    return _parallel_measure(env, 17)


def _parallel_measure(env: Any, n_actions: int) -> Measure:
    """Time ``env.step`` (a PettingZoo ParallelEnv) with random discrete actions."""

    def measure(steps: int, seed: int) -> float:
        env.reset(seed=seed)
        agents = list(env.agents)
        moves = [dict(zip(agents, a, strict=True)) for a in
                 zip(*(_actions(steps, n_actions, seed + j) for j in range(len(agents))),
                     strict=True)]
        step, elapsed, i = env.step, 0.0, 0
        while i < steps:
            start = time.perf_counter()
            while i < steps:
                step(moves[i])
                i += 1
                if not env.agents:
                    break
            elapsed += time.perf_counter() - start
            env.reset()
        return elapsed / steps * 1e6

    return measure


def trial_us(task: str) -> Measure:
    """TrialStepper.step with a random action every step."""
    from sim import TrialStepper

    params = WorldParams()
    trial = TrialStepper(params, make_escape_strategy(TASKS[task], params), random.Random(0))

    def measure(steps: int, seed: int) -> float:
        actions = _actions(steps, 17, seed)
        trial.reset(ea_rng=random.Random(seed))
        step, elapsed, i = trial.step, 0.0, 0
        while i < steps:
            start = time.perf_counter()
            while i < steps and not trial.done:
                step(actions[i])
                i += 1
            elapsed += time.perf_counter() - start
            trial.reset()
        return elapsed / steps * 1e6

    return measure


def run_trial_us(task: str, *, segments: bool) -> Measure:
    """run_trial's time per step, a random CA policy."""
    params = WorldParams()
    escape = make_escape_strategy(TASKS[task], params)

    def measure(steps: int, seed: int) -> float:
        ea_rng, done, elapsed, trial = random.Random(seed), 0, 0.0, 0
        while done < steps:
            policy = RandomPolicy(random.Random(seed * 1000 + trial))
            start = time.perf_counter()
            result = run_trial(params, policy, escape, ea_rng, segments=segments)
            elapsed += time.perf_counter() - start
            done += result.steps
            trial += 1
        return elapsed / done * 1e6

    return measure


def _quiet_import(*names: str) -> Any:
    """The first of the modules (newest name first) that imports, or None; the peers'
    deprecation notices are not ours to show."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in names:
            try:
                return importlib.import_module(name)
            except ImportError:
                continue
    return None


def peers() -> dict[str, Measure]:
    """The peers that are importable here."""
    found: dict[str, Measure] = {}
    # mpe2 renames an environment when its behaviour changes (1.2.0 has simple_tag_v4 only).
    tag = _quiet_import("mpe2.simple_tag_v4", "mpe2.simple_tag_v3")
    if tag is not None:
        found["mpe2 simple_tag (1 adversary, 1 good, 0 obstacles)"] = _parallel_measure(
            tag.parallel_env(num_good=1, num_adversaries=1, num_obstacles=0,
                             max_cycles=10**9), 5)
    pursuit = _quiet_import("pettingzoo.sisl.pursuit_v6", "pettingzoo.sisl.pursuit_v4")
    if pursuit is not None:
        found["SISL pursuit (1 pursuer, 1 evader)"] = _parallel_measure(
            pursuit.parallel_env(n_pursuers=1, n_evaders=1, n_catch=1, max_cycles=10**9), 5)
    return found


def measurements() -> dict[str, tuple[Measure, bool]]:
    """Every measurement by its row label, and whether it is a peer (fewer steps)."""
    rows: dict[str, tuple[Measure, bool]] = {}
    for task in TASKS:
        rows[f"PursuitEnv.step, task {task}"] = (env_us(task), False)
        rows[f"run_trial step-by-step, task {task}"] = (run_trial_us(task, segments=False),
                                                        False)
        rows[f"run_trial segments, task {task}"] = (run_trial_us(task, segments=True), False)
    rows["gymnasium.make(...).step, task b"] = (env_us("b", make=True), False)
    rows["PursuitEnv hold_actions, per world step, task b"] = (env_us("b", hold=True), False)
    rows["PursuitParallelEnv.step, ea=agent, task b"] = (parallel_us("b"), False)
    rows["sim.TrialStepper.step, task b"] = (trial_us("b"), False)
    for label, measure in peers().items():
        rows[label] = (measure, True)
    return rows


#: What ``--baseline`` compares: a label and how to build its measurement in a layout.
BASELINE_ROWS: dict[str, Callable[[str], Measure]] = {
    **{f"PursuitEnv.step, task {t}": (lambda layout, t=t: env_us(t, layout=layout))
       for t in TASKS},
    "PursuitEnv hold_actions, per world step, task b":
        lambda layout: env_us("b", hold=True, layout=layout),
}


def digest(layout: str, steps: int = 3000) -> str:
    """What the environment on the path plays in ``layout``: ``steps`` seeded random actions
    per task and mode (per step, ``hold_actions``), every observation, reward and info
    (``repr``: every bit)."""
    from experiments.envs import PursuitEnv

    played = []
    for task in TASKS:
        for hold in (False, True):
            env = PursuitEnv({"sim.sensor_layout": layout}, task=task, hold_actions=hold)
            obs, _ = env.reset(seed=5)
            for action in _actions(steps, 17, 5):
                obs, reward, terminated, truncated, info = env.step(action)
                keys = ("events", "steps", "energy", "ca_position", "ea_position", "ea_action")
                played.append(repr((obs.tolist(), reward, terminated, truncated,
                                    [info[k] for k in keys])))
                if terminated or truncated:
                    obs, _ = env.reset()
    return hashlib.sha256("\n".join(played).encode()).hexdigest()


def serve() -> None:
    """Answer measurement requests (a JSON line in, one out) until stdin closes: the process
    ``--baseline`` keeps open in each tree."""
    built: dict[str, Measure] = {}
    for line in sys.stdin:
        request = json.loads(line)
        label = request["label"]
        if label == "digest":
            print(json.dumps(digest(request["layout"])), flush=True)
            continue
        if label not in built:
            built[label] = BASELINE_ROWS[label](request["layout"])
        print(json.dumps(built[label](request["steps"], request["seed"])), flush=True)


class _Server:
    """A ``serve`` subprocess with ``PYTHONPATH`` at one tree, pinned to ``cpu``."""

    def __init__(self, tree: Path, cpu: int | None) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, str(Path(__file__).resolve()), "--serve"],
            env={**os.environ, "PYTHONPATH": str(tree)}, cwd=tree, text=True,
            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            preexec_fn=None if cpu is None else lambda: os.sched_setaffinity(0, {cpu}))

    def ask(self, request: dict[str, Any]) -> Any:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def measure(self, label: str, steps: int, seed: int, layout: str) -> float:
        return float(self.ask({"label": label, "steps": steps, "seed": seed,
                               "layout": layout}))

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


def _one_repeat(trees: dict[str, Path], r: int, steps: int, chunks: int,
                cpu: int | None, layout: str) -> dict[str, tuple[float, float, float]]:
    """One repeat: fresh servers, chunks taking turns; per row the median chunk time of
    each tree and the median of the chunks' paired ratios (current / baseline)."""
    names = list(trees) if r % 2 == 0 else list(reversed(trees))
    servers = {name: _Server(trees[name], cpu) for name in names}
    base = next(n for n in trees if n != "current")
    got: dict[str, list[tuple[float, float]]] = {label: [] for label in BASELINE_ROWS}
    try:
        for c in range(chunks):
            order = names if c % 2 == 0 else names[::-1]
            for label in BASELINE_ROWS:
                t = {n: servers[n].measure(label, steps // chunks, r * chunks + c, layout)
                     for n in order}
                got[label].append((t["current"], t[base]))
    finally:
        for server in servers.values():
            server.close()
    return {label: (statistics.median(a for a, _ in pairs),
                    statistics.median(b for _, b in pairs),
                    statistics.median(a / b for a, b in pairs)) for label, pairs in got.items()}


def compare_with(rev: str, steps: int, repeats: int, chunks: int, layout: str) -> None:
    """Time ``BASELINE_ROWS`` here and at ``rev`` (a temporary worktree), interleaved, both
    in sensor layout ``layout``, after checking that both play the same episodes."""
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    cpu = cpus[-1] if cpus else None
    with tempfile.TemporaryDirectory(prefix="env-speed-") as tmp:
        old = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet",
                        str(old), rev], check=True)
        try:
            label = subprocess.run(["git", "-C", str(old), "rev-parse", "--short", "HEAD"],
                                   capture_output=True, text=True, check=True).stdout.strip()
            trees = {"current": ROOT, label: old}
            servers = {name: _Server(tree, cpu) for name, tree in trees.items()}
            played = {name: s.ask({"label": "digest", "layout": layout})
                      for name, s in servers.items()}
            for server in servers.values():
                server.close()
            if len(set(played.values())) != 1:
                raise SystemExit(f"the trees play other episodes in layout {layout!r}: "
                                 f"{played} (their defaults differ: pin them with --layout)")
            print(f"same episodes in both trees (sensor layout {layout}): "
                  f"{played['current']}", file=sys.stderr, flush=True)
            results = []
            for r in range(repeats):
                results.append(_one_repeat(trees, r, steps, chunks, cpu, layout))
                print(f"  repeat {r + 1}/{repeats} done", file=sys.stderr, flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=False)
    print(f"us per world step, median of {repeats} repeats, each of {chunks} interleaved "
          f"chunks of {steps // chunks} steps; random actions; sensor layout {layout}")
    print(f"{'':<50}{'current':>9}{label:>9}{'ratio':>8}  spread")
    for row in BASELINE_ROWS:
        ratios = [res[row][2] for res in results]
        print(f"{row:<50}{statistics.median(res[row][0] for res in results):>9.3f}"
              f"{statistics.median(res[row][1] for res in results):>9.3f}"
              f"{statistics.median(ratios):>8.3f}  {min(ratios):.3f}..{max(ratios):.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000,
                        help="steps per measurement (the peers get 1/20 of them)")
    parser.add_argument("--repeats", type=int, default=7, help="repeats; medians are shown")
    parser.add_argument("--baseline", metavar="REV",
                        help="time PursuitEnv here against git revision REV, interleaved")
    parser.add_argument("--chunks", type=int, default=10,
                        help="with --baseline: interleaved chunks per repeat")
    parser.add_argument("--layout", default="split",
                        help="with --baseline: the sim.sensor_layout both trees play (default "
                             "split: the default of every commit before other16's)")
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve:
        serve()
        return
    if args.baseline:
        compare_with(args.baseline, args.steps, args.repeats, args.chunks, args.layout)
        return
    rows = measurements()
    times: dict[str, list[float]] = {label: [] for label in rows}
    labels = list(rows)
    for r in range(args.repeats):
        order = labels[r % len(labels):] + labels[: r % len(labels)]
        for label in order:
            measure, peer = rows[label]
            steps = max(100, args.steps // PEER_SHARE) if peer else args.steps
            times[label].append(measure(steps, r))
        print(f"  repeat {r + 1}/{args.repeats} done", file=sys.stderr, flush=True)
    median = {label: statistics.median(values) for label, values in times.items()}
    print(f"us/step, median of {args.repeats} repeats of {args.steps} steps "
          f"(peers {max(100, args.steps // PEER_SHARE)}); random actions")
    for label in labels:
        print(f"  {label:<52}{median[label]:>9.2f}")
    report_goals(median)


def report_goals(median: dict[str, float]) -> None:
    """The ratios issue 13's goal is stated in."""
    print("goal 1: PursuitEnv.step within 3x of run_trial's step (step-by-step loop)")
    for task in TASKS:
        env = median[f"PursuitEnv.step, task {task}"]
        loop = median[f"run_trial step-by-step, task {task}"]
        segs = median[f"run_trial segments, task {task}"]
        print(f"  task {task}: {env / loop:.2f}x the step-by-step loop "
              f"({'met' if env <= 3 * loop else 'NOT met'}); {env / segs:.2f}x the segments")
    tag = next((v for k, v in median.items() if k.startswith("mpe2")), None)
    if tag is None:
        print("goal 2: simple_tag not importable (pip install --no-deps mpe2)")
        return
    print("goal 2: PursuitEnv.step at least 5x faster than simple_tag's")
    for task in TASKS:
        speedup = tag / median[f"PursuitEnv.step, task {task}"]
        print(f"  task {task}: {speedup:.1f}x faster ({'met' if speedup >= 5 else 'NOT met'})")


if __name__ == "__main__":
    main()
