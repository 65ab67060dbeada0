#!/usr/bin/env bash
# Stage 1 of docs/preregistration-study.md: q and sarsa on round 2's 54-point grid, scored by
# their success over trials 126-250 (tune's `success` objective on 250-trial runs) on the
# paper's world, tasks a, b, c, seeds 900-904, every point to its end. Baselines only.
#   OUT=study-hp bash docs/study/hyperparameters.sh
# then: python docs/calibration/learners_rule.py $OUT/q/points.csv $OUT/sarsa/points.csv
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-study-hp}
WORKERS=${WORKERS:-2}
for method in q sarsa; do
    pursuit-bn tune --space docs/calibration/learners.toml --method "$method" --task a,b,c \
        --seeds 5 --seed-start 900 --trials 250 --budget 54 --sampler grid --no-prune \
        --workers "$WORKERS" --quiet --out "$OUT/$method"
done
