#!/usr/bin/env bash
# Regenerates everything SAKI ships that a command makes, from fixed seeds:
#   assets/demos/<task>.track.json    object tracks. For the tasks in FROM_VIDEO (default
#                                     can_disposal, wiping, pouring): recovered from a recorded
#                                     stereo demonstration (saki record-demo --task TASK --seed 1,
#                                     640x480 at 30 Hz, into out/recordings/<task> or
#                                     RECORDINGS=DIR; then saki recover): the paper's loop from
#                                     video to skill. The other (tape_placement): the scripted
#                                     generator (saki demo-track --seed 1: the true motion with
#                                     measurement noise, no perception). Why (2026-12-19,
#                                     docs/perception.md): the tape skill recovered from video
#                                     follows the demonstration's true pace, and the planner then
#                                     fails the local-tape scene from the home posture (8 mm short,
#                                     the chassis in the table: SolveTest.BundledTransportsAreSolved).
#                                     The pouring skill is from video since 2026-12-21: closed-loop
#                                     S5 89 of 120 trials against 91 for the scripted one, once the
#                                     retreat stopped knocking the set-down cup over.
#                                     FROM_VIDEO="can_disposal tape_placement wiping pouring" makes
#                                     them all. SCRIPTED=1: every track from the generator.
#   assets/skills/<task>.skill.json   their prepared skills (saki prepare, heuristic proposer)
#   docs/schemas/<format>.schema.json the published JSON Schemas (saki schema)
# About 2 minutes on 2 cores (recording and recovery).
# Usage: [SCRIPTED=1] [FROM_VIDEO="TASK ..."] scripts/regenerate-assets.sh [path/to/saki]
#        (default build/bin/saki)
set -euo pipefail
cd "$(dirname "$0")/.."
SAKI=${1:-build/bin/saki}
SEED=1
RECORDINGS=${RECORDINGS:-out/recordings}
FROM_VIDEO=${FROM_VIDEO:-can_disposal wiping pouring}
declare -A OBJECT=([can_disposal]=can_0 [tape_placement]=tape_0 [wiping]=eraser_0 [pouring]=cup_0)
for task in can_disposal tape_placement wiping pouring; do
  if [[ "${SCRIPTED:-0}" == 1 || " $FROM_VIDEO " != *" $task "* ]]; then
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
