#!/usr/bin/env bash
# Regenerates everything SAKI ships that a command makes, from fixed seeds:
#   assets/demos/<task>.track.json    object tracks: for can_disposal, tape_placement and pouring
#                                     recovered from a recorded stereo demonstration (saki
#                                     record-demo, seed 1, 640x480 at 30 Hz; then saki recover);
#                                     for wiping the scripted demonstration itself (saki
#                                     demo-track, seed 1): the eraser's recovery does not meet its
#                                     accuracy yet (docs/perception.md)
#   assets/skills/<task>.skill.json   their prepared skills (saki prepare, heuristic proposer)
#   docs/schemas/<format>.schema.json the published JSON Schemas (saki schema)
# The recordings go to a temporary folder (RECORDINGS=DIR keeps them there).
# Usage: scripts/regenerate-assets.sh [path/to/saki]   (default build/bin/saki)
set -euo pipefail
cd "$(dirname "$0")/.."
SAKI=${1:-build/bin/saki}
SEED=1
RECORDINGS=${RECORDINGS:-$(mktemp -d)}
declare -A OBJECT=([can_disposal]=can_0 [tape_placement]=tape_0 [pouring]=cup_0)
for task in can_disposal tape_placement pouring; do
  "$SAKI" record-demo --task "$task" --seed "$SEED" -o "$RECORDINGS/$task"
  "$SAKI" recover "$RECORDINGS/$task" --object "${OBJECT[$task]}" \
    -o "assets/demos/$task.track.json" --truth "$RECORDINGS/$task/ground_truth.track.json"
done
"$SAKI" demo-track --task wiping --seed "$SEED" -o "assets/demos/wiping.track.json"
for task in can_disposal tape_placement wiping pouring; do
  "$SAKI" prepare --track "assets/demos/$task.track.json" --task "$task" \
    -o "assets/skills/$task.skill.json"
done
rm -f docs/schemas/*.schema.json
for format in $("$SAKI" schema --list); do
  "$SAKI" schema "$format" > "docs/schemas/$format.schema.json"
done
