#!/usr/bin/env bash
# Regenerates everything SAKI ships that a command makes, from fixed seeds:
#   assets/demos/<task>.track.json    object tracks. For the tasks in FROM_VIDEO (default all four:
#                                     can_disposal, tape_placement, wiping, pouring): recovered
#                                     from a recorded stereo demonstration (saki record-demo --task
#                                     TASK --seed 1, 640x480 at 30 Hz, into out/recordings/<task>
#                                     or RECORDINGS=DIR; then saki recover): the paper's loop from
#                                     video to skill. The others: the scripted generator (saki
#                                     demo-track --seed 1: the true motion with measurement noise,
#                                     no perception). The tape skill is from video since
#                                     2026-12-23, once the planner's collision model had the finger
#                                     pads (closed loop, local tape 58 of 60 against 50 before;
#                                     docs/perception.md). SCRIPTED=1: every track from the
#                                     generator. For the tasks in KEEP_TRACKS (default
#                                     can_disposal tape_placement pouring) the committed track is
#                                     kept as it is and only its skill prepared again (byte for
#                                     byte the bundled one). The bundled pouring track is the
#                                     recovery of the seed-1 recording by the code of 97f1fc7
#                                     (2026-12-21), the can's and the tape's by that of b484646
#                                     (2026-12-24). The present code recovers those recordings a
#                                     little more accurately, but the skills prepared from them did
#                                     worse downstream: S5 seeds 0 and 60, 93 of 120 against 105;
#                                     the tape, more drops at its grasp in L1 (24 of 180 trials
#                                     against 12); the can, four of the planner's tests failed on
#                                     it (they pass since 2026-12-24's rescue in the planner, but
#                                     with the can and tape skills of the present code L1 is 39
#                                     of 60 against 45) — docs/perception.md, "From video to
#                                     skill". KEEP_TRACKS="" recovers every FROM_VIDEO task anew.
#   assets/skills/<task>.skill.json   their prepared skills (saki prepare, heuristic proposer)
#   docs/schemas/<format>.schema.json the published JSON Schemas (saki schema)
# About 2 minutes on 2 cores (recording and recovery).
# Usage: [SCRIPTED=1] [FROM_VIDEO="TASK ..."] [KEEP_TRACKS="TASK ..."] scripts/regenerate-assets.sh
#        [path/to/saki]
#        (default build/bin/saki)
set -euo pipefail
cd "$(dirname "$0")/.."
SAKI=${1:-build/bin/saki}
SEED=1
RECORDINGS=${RECORDINGS:-out/recordings}
FROM_VIDEO=${FROM_VIDEO:-can_disposal tape_placement wiping pouring}
KEEP_TRACKS=${KEEP_TRACKS-can_disposal tape_placement pouring}
declare -A OBJECT=([can_disposal]=can_0 [tape_placement]=tape_0 [wiping]=eraser_0 [pouring]=cup_0)
for task in can_disposal tape_placement wiping pouring; do
  if [[ "${SCRIPTED:-0}" != 1 && " $KEEP_TRACKS " == *" $task "* ]]; then
    echo "$task: keeping the committed assets/demos/$task.track.json (KEEP_TRACKS)"
  elif [[ "${SCRIPTED:-0}" == 1 || " $FROM_VIDEO " != *" $task "* ]]; then
    "$SAKI" demo-track --task "$task" --seed "$SEED" -o "assets/demos/$task.track.json"
  else
    "$SAKI" record-demo --task "$task" --seed "$SEED" -o "$RECORDINGS/$task"
    "$SAKI" recover "$RECORDINGS/$task" --object "${OBJECT[$task]}" \
      -o "assets/demos/$task.track.json" --truth "$RECORDINGS/$task/ground_truth.track.json"
  fi
  "$SAKI" prepare --track "assets/demos/$task.track.json" --task "$task" \
    -o "assets/skills/$task.skill.json"
done
rm -f docs/schemas/*.schema.json
for format in $("$SAKI" schema --list); do
  "$SAKI" schema "$format" > "docs/schemas/$format.schema.json"
done
