#!/bin/sh
# Localization throughput (issue 5 target: >= 20 frames/s for 3 landmarks at 1440 x 240 on 2
# cores, detection, views, SFA and fusion included; JPEG decoding too): runs `slowmark localize`
# RUNS times on a test recording with a landmark-SFA model and prints wall, CPU and frames/s.
#
#   bench/localize_speed.sh SLOWMARK TEST_RECORDING MODEL [RUNS]
#
# Example with the demo's outputs (`slowmark demo --out demo`):
#   bench/localize_speed.sh build/bin/slowmark demo/test demo/model 3
set -eu
BIN=$1; TEST=$2; MODEL=$3; RUNS=${4:-3}
FRAMES=$(($(wc -l < "$TEST/frames.csv") - 1))
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "$(lscpu | sed -n 's/^Model name: *//p' | head -1), nproc $(nproc), load $(cut -d' ' -f1-3 /proc/loadavg); $FRAMES frames"
i=1
while [ "$i" -le "$RUNS" ]; do
  /usr/bin/time -f "%e %U %S" -o "$OUT/time" "$BIN" -q localize --recording "$TEST" --model "$MODEL" --out "$OUT/est.csv" --force >/dev/null
  read -r wall user sys < "$OUT/time"
  awk -v w="$wall" -v u="$user" -v s="$sys" -v n="$FRAMES" -v i="$i" \
    'BEGIN { printf "run %d: wall %.2f s, CPU %.2f s, %.1f frames/s, %.0f ms CPU per frame\n", i, w, u + s, n / w, 1000 * (u + s) / n }'
  i=$((i + 1))
done
