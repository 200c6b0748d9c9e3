#!/bin/sh
# Detection time per frame on one core (issue 4 target: <= 50 ms for 3 landmarks at
# 1440 x 240), JPEG decoding included: `slowmark landmarks detect --threads 1` pinned to one
# core with taskset, RUNS times per binary, the binaries alternating (this VM's speed drifts
# from minute to minute: compare binaries run in the same minutes). Prints each binary's user
# CPU seconds, sorted, and the best run per frame.
#
#   bench/detect_speed.sh RECORDING DETECTOR RUNS SLOWMARK [SLOWMARK ...]
#
# Example with the demo's outputs: bench/detect_speed.sh demo/test demo/detector 5 build/bin/slowmark
set -eu
REC=$1; DET=$2; RUNS=$3; shift 3
FRAMES=$(($(wc -l < "$REC/frames.csv") - 1))
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
CORE=$(($(nproc) - 1))
echo "$(lscpu | sed -n 's/^Model name: *//p' | head -1), nproc $(nproc), load $(cut -d' ' -f1-3 /proc/loadavg); $FRAMES frames, core $CORE"
i=1
while [ "$i" -le "$RUNS" ]; do
  n=0
  for bin in "$@"; do
    n=$((n + 1))
    /usr/bin/time -a -o "$OUT/t$n" -f "%U" taskset -c "$CORE" "$bin" -q landmarks detect --recording "$REC" \
      --detector "$DET" --out "$OUT/det.csv" --force --threads 1 >/dev/null 2>&1
  done
  i=$((i + 1))
done
n=0
for bin in "$@"; do
  n=$((n + 1))
  best=$(sort -n "$OUT/t$n" | head -1)
  echo "$bin: $(sort -n "$OUT/t$n" | tr '\n' ' ')s; best $(awk -v b="$best" -v f="$FRAMES" 'BEGIN { printf "%.0f", 1000 * b / f }') ms per frame"
done
