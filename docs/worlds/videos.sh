#!/usr/bin/env bash
# The sample videos of docs/worlds.md: per scenario, the last successful trial (else the last
# trial) of the ladder's ps run of task b, seed 0, replayed from its run folder.
#   LADDER=/work/ladder bash docs/worlds/videos.sh [scenario ...]
set -euo pipefail
cd "$(dirname "$0")/../.."
LADDER=${LADDER:-ladder}
scenarios=("$@")
[[ ${#scenarios[@]} -gt 0 ]] || scenarios=(paper literal-flee short-sight low-energy
                                           random-starts corridor cluttered rooms shared-room)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in "${scenarios[@]}"; do
    run=$(ls -d "$LADDER/$s"/b-ps-s0-* | head -1)
    trials=last-success
    awk -F, 'NR > 1 && $2 == 1 { found = 1 } END { exit !found }' "$run/trials.csv" || trials=2000
    pursuit-bn record "$run" --trials "$trials" --scale 0.5 --frame-skip 2 --out "$tmp/$s" --quiet
    video=$(ls "$tmp/$s"/*.mp4)
    trial=${video##*-t}
    mv "$video" "docs/worlds/videos/$s-b-ps-s0-t$trial"
done
