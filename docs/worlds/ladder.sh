#!/usr/bin/env bash
# The baseline ladder of docs/worlds.md: every scenario x task x learner (ps, q, sarsa, never
# with the network) x SEEDS seeds, 2000 trials, one sweep folder per scenario under LADDER.
# Resumable: a rerun skips complete runs, and more seeds extend a folder. Under round 2's
# reading (docs/round2.toml: the defaults the ladder ran at; Fidelity III has made other16
# the default since).
#   SEEDS=5 LADDER=/work/ladder bash docs/worlds/ladder.sh [scenario ...]
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=${SEEDS:-5}
LADDER=${LADDER:-ladder}
WORKERS=${WORKERS:-2}
scenarios=("$@")
[[ ${#scenarios[@]} -gt 0 ]] || scenarios=(paper literal-flee short-sight low-energy
                                           random-starts corridor cluttered rooms)
for s in "${scenarios[@]}"; do
    # sim.flee_speed is inert outside task b (docs/worlds.md): literal-flee runs task b only.
    tasks=a,b,c
    [[ $s == literal-flee ]] && tasks=b
    # sweep needs an axis: a one-value one at the default (the runs are those of `run`).
    pursuit-bn sweep --config docs/round2.toml --scenario "$s" --task "$tasks" \
        --method ps,q,sarsa --seeds "$SEEDS" --trials 2000 --workers "$WORKERS" \
        --sweep 'experiment.shadow_bn=[true]' --out "$LADDER/$s" --quiet
done
