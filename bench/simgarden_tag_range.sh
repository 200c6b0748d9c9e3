#!/usr/bin/env bash
# Tag detection range of the simulator (see bench/simgarden_tag_range.cpp).
# Usage: bench/simgarden_tag_range.sh [build-dir]   -> docs/results/simgarden_tag_range.md
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-bench}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSLOWMARK_BUILD_BENCH=ON >/dev/null
cmake --build "$build" -j"$(nproc)" --target simgarden_tag_range >/dev/null
out=docs/results/simgarden_tag_range.md
tmp=$(mktemp)
{
  echo "# Simulator: AprilTag detection range"
  echo
  echo "Command: \`bench/simgarden_tag_range.sh\`, run $(date -u +%Y-%m-%d) on $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores)."
  echo "Scene sim18, condition sunny, slowmark's AprilTag detector (tag36h11, 2x upsample)."
  echo
  "$build/bin/simgarden_tag_range"
} > "$tmp"
mv "$tmp" "$out"
echo "wrote $out"
