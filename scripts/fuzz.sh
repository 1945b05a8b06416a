#!/usr/bin/env bash
# Runs every reader fuzzer for SECONDS seconds each, seeded from ../shared/data.
# Findings (crash-*, leak-*, timeout-*) are left in build-fuzz/findings/<format>/.
set -euo pipefail
SECONDS_EACH=${1:-60}
cd "$(dirname "$0")/.."
DATA=${QUADCRUST_DATA:-../shared/data}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DQUADCRUST_BUILD_TESTS=OFF -DQUADCRUST_BUILD_FUZZERS=ON -DQUADCRUST_SANITIZE=address,undefined >/dev/null
cmake --build build-fuzz -j "$(nproc)" --target fuzz_read_obj fuzz_read_off fuzz_read_ply fuzz_read_stl fuzz_read_xyz fuzz_read_pcd
status=0
for fmt in obj off ply stl xyz pcd; do
  corpus=build-fuzz/corpus/$fmt; findings=build-fuzz/findings/$fmt
  mkdir -p "$corpus" "$findings"
  case $fmt in xyz) pat='*.xyz' ;; *) pat="*.$fmt" ;; esac
  # Seeds: shared models up to 256 KiB (larger ones slow every iteration down).
  find "$DATA" -name "$pat" -size -256k -exec cp -n {} "$corpus/" \; 2>/dev/null || true
  echo "fuzz: $fmt for ${SECONDS_EACH}s"
  if ! build-fuzz/fuzz/fuzz_read_$fmt "$corpus" -max_total_time="$SECONDS_EACH" -max_len=65536 \
       -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$findings/" -print_final_stats=1 \
       >"build-fuzz/fuzz_$fmt.log" 2>&1; then
    echo "fuzz: $fmt FOUND A PROBLEM, see build-fuzz/fuzz_$fmt.log and $findings/"; status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "build-fuzz/fuzz_$fmt.log" | tr '\n' ' '; echo
done
exit $status
