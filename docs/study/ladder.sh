#!/usr/bin/env bash
# Stage 2 of docs/preregistration-study.md: the candidate rows re-measured with stage 1's
# learners (docs/study/learners.toml), baselines only (ps, q, sarsa), 2000 trials, seeds
# 910-914, at the package's defaults; one sweep folder per scenario under LADDER.
# Resumable: a rerun skips complete runs. A stage-2 variant: its `--set` in SET and its tasks
# in TASKS, into a LADDER of its own, e.g.
#   SET=sim.e_ca0=1000.0 TASKS=a,c LADDER=study-variants/harder bash docs/study/ladder.sh corridor
#   LADDER=study-ladder bash docs/study/ladder.sh [scenario ...]
# The rows stage 2 left out (paper, rooms) and later scenarios, into a LADDER of their own:
#   LADDER=ladder-extra bash docs/study/ladder.sh paper rooms shared-room
set -euo pipefail
cd "$(dirname "$0")/../.."
LADDER=${LADDER:-study-ladder}
WORKERS=${WORKERS:-2}
extra=()
[[ -n ${SET:-} ]] && extra=(--set "$SET")
scenarios=("$@")
[[ ${#scenarios[@]} -gt 0 ]] || scenarios=(literal-flee short-sight low-energy random-starts
                                           corridor cluttered)
for s in "${scenarios[@]}"; do
    # sim.flee_speed is inert outside task b (docs/worlds.md): literal-flee runs task b only.
    tasks=${TASKS:-a,b,c}
    [[ $s == literal-flee ]] && tasks=b
    # sweep needs an axis: a one-value one at the default (the runs are those of `run`).
    pursuit-bn sweep --config docs/study/learners.toml --scenario "$s" --task "$tasks" \
        --method ps,q,sarsa --seeds 5 --seed-start 910 --trials 2000 --workers "$WORKERS" \
        --sweep 'experiment.shadow_bn=[true]' "${extra[@]}" --out "$LADDER/$s" --quiet
done
