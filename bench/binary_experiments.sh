#!/bin/sh
# The binary-code prior experiments (issue 6, ICRA 2010 §IV) on simulated recordings.
# Renders the recordings once (into $DATA, default /tmp/binary_rec), runs the speed benchmark
# and the accuracy experiments, and writes docs/results/binary_prior.md and .json.
#
#   bench/binary_experiments.sh [BUILD_DIR] [DATA_DIR] [CONDITION] [dynamic]
#
# CONDITION (default overcast) is the condition of the localization and validation runs; with
# "dynamic" they also get people and moved furniture (--dynamic). Other than the default, the
# results go to docs/results/binary_prior_<condition>[_dynamic].md and .json.
#
# BUILD_DIR must be configured with -DSLOWMARK_BUILD_BENCH=ON and have the targets slowmark,
# binary_bench and binary_experiments built. About 20 minutes on 2 cores.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build-bin}
DATA=${2:-/tmp/binary_rec}
OUT=$ROOT/docs/results
COND=${3:-overcast}
DYN=${4:-}
SUFFIX=""
[ "$COND" = overcast ] && [ -z "$DYN" ] || SUFFIX="_$COND${DYN:+_dynamic}"
LOC=border_loc_$COND${DYN:+_dynamic}
VAL=border_val_$COND${DYN:+_dynamic}
mkdir -p "$DATA" "$OUT"
SIM="$BUILD/bin/slowmark simulate --scene sim18 --width 720 --height 120 --samples 1 --anchors off"
render() {  # name trajectory seed
  [ -f "$DATA/$1/frames.csv" ] || $SIM --trajectory "$2" --frames 1500 --seed "$3" --out "$DATA/$1" --force
}
render border_map border 11
# Localization and validation on another day: overcast (default) or CONDITION instead of sunny (the paper's runs
# were days apart; with identical lighting every task succeeds, see the note in the results).
SIM_LOC="$SIM --condition $COND${DYN:+ --dynamic}"
[ -f "$DATA/$LOC/frames.csv" ] || $SIM_LOC --trajectory border --frames 1500 --seed 12 --out "$DATA/$LOC" --force
[ -f "$DATA/$VAL/frames.csv" ] || $SIM_LOC --trajectory border --frames 1500 --seed 13 --out "$DATA/$VAL" --force
render random_map random 21
render random_loc random 22

"$BUILD/bin/binary_bench" --benchmark_min_time=0.2 --benchmark_format=console \
  --benchmark_out="$DATA/binary_bench.json" --benchmark_out_format=json > "$DATA/binary_bench.txt"
"$BUILD/bin/binary_experiments" --data "$DATA" --json "$OUT/binary_prior$SUFFIX.json" --markdown "$DATA/body$SUFFIX.md" \
  --loc "$LOC" --val "$VAL"

{
  echo "# Binary-code prior: ICRA 2010 experiments on simulated gardens${SUFFIX:+ (localization and validation runs: $COND${DYN:+, dynamic})}"
  echo
  echo "- Date: $(date -u +%Y-%m-%d)"
  echo "- Machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), nproc = $(nproc) (shared with other jobs)"
  echo "- Commit: $(git -C "$ROOT" rev-parse --short HEAD)"
  echo "- Commands: \`bench/binary_experiments.sh $BUILD $DATA $COND $DYN\`, i.e."
  echo "  - \`slowmark simulate --scene sim18 --width 720 --height 120 --samples 1 --anchors off --frames 1500\` with"
  echo "    \`--trajectory border --seed 11|12|13\` (border_map sunny; $LOC, $VAL with \`--condition $COND${DYN:+ --dynamic}\`) and \`--trajectory random --seed 21|22\` (random_map, random_loc)"
  echo "  - \`binary_bench --benchmark_min_time=0.2\`"
  echo "  - \`binary_experiments --data $DATA --json docs/results/binary_prior$SUFFIX.json --markdown body.md --loc $LOC --val $VAL\`"
  echo
  cat "$DATA/body$SUFFIX.md"
  echo
  echo "## Speed (Google Benchmark, one thread)"
  echo
  echo '```'
  grep -E "^(BM_|Benchmark|-)" "$DATA/binary_bench.txt"
  echo '```'
} > "$OUT/binary_prior$SUFFIX.md"
echo "wrote $OUT/binary_prior$SUFFIX.md"
