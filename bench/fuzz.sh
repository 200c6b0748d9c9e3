#!/usr/bin/env bash
# Runs every fuzz target of tests/fuzz for SECONDS each, one after another (one core), and prints
# for each its executions per second, coverage (libFuzzer's cov: and ft:), corpus size and
# whether it found something. Exit status 1 when any target crashed, leaked, hung (> 10 s),
# used more than 2 GB or threw an unexpected exception (docs/results/reliability.md, Fuzzing).
#
#   bash bench/fuzz.sh SECONDS
#
# Builds the targets with clang-14 and libFuzzer first when needed, in $FUZZ_BUILD_DIR
# (default build-fuzz/; `SLOWMARK_BUILD_FUZZ=ON ./setup.sh` installs clang and builds it).
# The corpus grows in a scratch folder outside the repository ($TMPDIR); the committed seeds in
# tests/fuzz/corpus/<target>/ are read, never written. Findings are saved in the scratch
# folder's artifacts/; copy one to tests/fuzz/crashes/<target>/ once it is fixed. The folder is
# kept when something was found and removed after a clean run, unless FUZZ_KEEP=1.
# FUZZ_TARGETS="recording tables" limits the run to those targets.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:?usage: bash bench/fuzz.sh SECONDS}
build=${FUZZ_BUILD_DIR:-build-fuzz}
all_targets="recording tables landmarks_json typed_arrays model sfa_csv colmap_text colmap_binary import"
targets=${FUZZ_TARGETS:-$all_targets}

if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSLOWMARK_FUZZ=ON -DSLOWMARK_BUILD_TESTS=OFF >/dev/null
fi
exes=()
for t in $targets; do exes+=("fuzz_$t"); done
cmake --build "$build" -j"${FUZZ_JOBS:-$(nproc)}" --target "${exes[@]}" -- --no-print-directory \
  | grep -v -E '^\[ *[0-9]+%\] (Built target|Building|Linking)' || true
for e in "${exes[@]}"; do
  [ -x "$build/bin/$e" ] || { echo "fuzz: $build/bin/$e was not built" >&2; exit 2; }
done

scratch=$(mktemp -d "${TMPDIR:-/tmp}/slowmark_fuzz.XXXXXX")
echo "fuzz: ${seconds} s per target; scratch corpus, logs and artifacts in $scratch"
printf '%-15s %10s %8s %8s %8s %9s  %s\n' target execs/s cov ft corpus seconds result
failed=0
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for t in $targets; do
  mkdir -p "$scratch/corpus/$t" "$scratch/artifacts/$t"
  log="$scratch/$t.log"
  start=$(date +%s)
  set +e
  "$build/bin/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$scratch/artifacts/$t/" \
    "$scratch/corpus/$t" "tests/fuzz/corpus/$t" >"$log" 2>&1
  status=$?
  set -e
  elapsed=$(( $(date +%s) - start ))
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$last")
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  if [ -z "$eps" ]; then
    runs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<<"$last")
    eps=$(( ${runs:-0} / (elapsed > 0 ? elapsed : 1) ))
  fi
  artifacts=$(find "$scratch/artifacts/$t" -type f | wc -l)
  if [ "$status" -eq 0 ] && [ "$artifacts" -eq 0 ]; then
    result=ok
  else
    result="FINDING (exit $status; $artifacts artifact(s); see $log)"
    failed=1
  fi
  printf '%-15s %10s %8s %8s %8s %9s  %s\n' "$t" "${eps:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$elapsed" "$result"
done
if [ "$failed" -eq 0 ] && [ "${FUZZ_KEEP:-0}" != 1 ]; then
  rm -rf "$scratch"  # nothing found: the grown corpus is not kept (FUZZ_KEEP=1 keeps it)
else
  echo "fuzz: kept $scratch (logs, corpus and any crash inputs)"
fi
exit "$failed"
