#!/usr/bin/env bash
# Perception accuracy and throughput (issue: object motion from stereo video). For each task and
# seed: `saki record-demo` (640x480, 30 Hz unless RATE is set), then `saki recover --truth`;
# prints one line per demonstration and, per task, `BENCH perception_<task>_<figure> <value>
# <unit>` with the median and worst position RMSE, the median axis / orientation RMSE, the
# measured fraction, and the recovery throughput (frames per second of depth + recovery).
# Usage: bench/perception.sh [BUILD_DIR] [SEEDS] (default build, seeds 0-9). TASKS overrides the
# task list; OUT the scratch folder (default /tmp/saki_perception_bench); REUSE=1 keeps
# recordings already there (recovery only).
set -euo pipefail
build=${1:-build}
seeds=${2:-"0 1 2 3 4 5 6 7 8 9"}
out=${OUT:-/tmp/saki_perception_bench}
mkdir -p "$out"
# A copy of the program, so that rebuilding during a long run does not pull it away.
saki=$out/saki
cp "$build/bin/saki" "$saki"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
for task in ${TASKS:-can_disposal tape_placement wiping pouring}; do
  rows=()
  for seed in $seeds; do
    dir=$out/${task}_$seed
    if [[ "${REUSE:-0}" != 1 || ! -f "$dir/ground_truth.track.json" ]]; then
      "$saki" record-demo --task "$task" --seed "$seed" -o "$dir" --rate "${RATE:-30}" >/dev/null
    fi
    object=$(sed -n 's/.*"object_id": "\([^"]*\)".*/\1/p' "$dir/ground_truth.track.json" | head -1)
    if ! report=$("$saki" recover "$dir" --object "$object" -o "$dir.track.json" \
                   --truth "$dir/ground_truth.track.json" 2>&1); then
      echo "$task seed $seed: recovery failed: $report"
      rows+=("nan nan nan nan 0")
      continue
    fi
    frames=$(echo "$report" | sed -n 's/.*: \([0-9]*\) frames (\([0-9]*\) measured.* from \([0-9]*\),.*/\2 \3/p')
    errors=$(echo "$report" | sed -n 's/.*position RMSE \([0-9.]*\) mm (max \([0-9.]*\)), axis RMSE \([0-9.]*\) deg, orientation RMSE \([0-9.]*\) deg, \([0-9]*\) observability.*/\1 \3 \4 \5/p')
    fps=$(echo "$report" | sed -n 's/.*(\([0-9.]*\) without reading).*/\1/p')
    echo "$task seed $seed: measured/frames $frames, position/axis/orientation RMSE, mismatches: $errors, $fps frames/s"
    read -r measured total <<<"$frames"
    rows+=("$errors $(awk -v m="$measured" -v t="$total" 'BEGIN{printf "%.3f", m/t}') $fps")
  done
  printf '%s\n' "${rows[@]}" | awk -v task="$task" '
    function median(a, n,   i, j, t) { for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t } return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
    { n++; p[n] = $1; ax[n] = $2; o[n] = $3; mm += $4; f[n] = $5; fps[n] = $6; if ($1 > worst) worst = $1 }
    END {
      printf "BENCH perception_%s_position_rmse_median %.1f mm\n", task, median(p, n)
      printf "BENCH perception_%s_position_rmse_worst %.1f mm\n", task, worst
      printf "BENCH perception_%s_axis_rmse_median %.2f deg\n", task, median(ax, n)
      printf "BENCH perception_%s_orientation_rmse_median %.2f deg\n", task, median(o, n)
      printf "BENCH perception_%s_observability_mismatches %d frames\n", task, mm
      printf "BENCH perception_%s_measured_fraction_median %.2f of frames\n", task, median(f, n)
      printf "BENCH perception_%s_fps_median %.1f frames/s\n", task, median(fps, n)
    }'
done
