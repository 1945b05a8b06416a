#!/usr/bin/env bash
# Runs every reader fuzzer (OBJ, OFF, PLY, STL, XYZ, PCD and the .vdb crust reader) for SECONDS
# seconds each, seeded from ../shared/data (the .vdb seeds are small crusts written by the CLI).
# Findings (crash-*, leak-*, timeout-*, oom-*) are left in $FUZZ_BUILD/findings/<format>/.
#   scripts/fuzz.sh [SECONDS] [FORMAT...]     e.g. scripts/fuzz.sh 300 vdb ply
# Format vdb-payload (not in the default list): crafted crusts, i.e. mutations given a valid
# trailer so that they get past the checksum to readCrustVdb's stream check and, if they pass
# it, to OpenVDB's stream parser (see tests/fuzz/fuzz_vdb.cpp). The run keeps going after a
# finding (-fork=1 -ignore_*) and collects them all. No leak is suppressed: the stream check
# rejects the repeated and truncated root children that made OpenVDB leak
# (tests/fuzz/lsan_openvdb.supp stays for runs of older builds: LSAN_OPTIONS=suppressions=...).
# FUZZ_BUILD (default build-fuzz) is the build folder; QUADCRUST_DATA the shared data folder;
# QUADCRUST_CLI an already built quadcrust for writing the .vdb seeds (default: build it in FUZZ_BUILD).
set -euo pipefail
SECONDS_EACH=${1:-60}
shift || true
FORMATS=${*:-obj off ply stl xyz pcd vdb}
cd "$(dirname "$0")/.."
DATA=${QUADCRUST_DATA:-../shared/data}
B=${FUZZ_BUILD:-build-fuzz}
JOBS=${JOBS:-$(nproc)}
CC=clang CXX=clang++ cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DQUADCRUST_BUILD_TESTS=OFF -DQUADCRUST_BUILD_FUZZERS=ON -DQUADCRUST_SANITIZE=address,undefined >/dev/null
targets=()
for fmt in $FORMATS; do
  case $fmt in vdb|vdb-payload) targets+=(fuzz_vdb); [ -n "${QUADCRUST_CLI:-}" ] || targets+=(quadcrust) ;;
               *) targets+=("fuzz_read_$fmt") ;; esac
done
cmake --build "$B" -j "$JOBS" --target "${targets[@]}"
status=0
for fmt in $FORMATS; do
  corpus=$B/corpus/$fmt; findings=$B/findings/$fmt
  mkdir -p "$corpus" "$findings"
  extra=()
  if [ "$fmt" = vdb ] || [ "$fmt" = vdb-payload ]; then
    # Seeds: crusts of small shared models, with and without node normals and bridge cells,
    # written by QUADCRUST_CLI or the fuzz build's own (sanitized) CLI.
    i=0
    for spec in "clean/eight.off --resolution 12" "clean/eight.off --resolution 20 --no-normals" \
                "clean/bob_small.ply --resolution 16 --close-gaps 5%" "points/pcl_bunny.pcd --resolution 10" \
                "clean/joint.off --resolution 8 --no-normals"; do
      set -- $spec
      model=$1; shift
      [ -f "$DATA/$model" ] && [ ! -f "$corpus/seed$i.vdb" ] &&
        ASAN_OPTIONS=detect_leaks=0 "${QUADCRUST_CLI:-$B/bin/quadcrust}" voxelize "$DATA/$model" "$@" -o "$corpus/seed$i.vdb" --quiet
      i=$((i + 1))
    done
    runner=$B/fuzz/fuzz_vdb
    if [ "$fmt" = vdb-payload ]; then
      export QUADCRUST_FUZZ_VDB=payload
      extra=(-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)
    else
      unset QUADCRUST_FUZZ_VDB LSAN_OPTIONS
    fi
  else
    case $fmt in xyz) pat='*.xyz' ;; *) pat="*.$fmt" ;; esac
    # Seeds: shared models up to 256 KiB (larger ones slow every iteration down).
    find "$DATA" -name "$pat" -size -256k -exec cp -n {} "$corpus/" \; 2>/dev/null || true
    runner=$B/fuzz/fuzz_read_$fmt
  fi
  echo "fuzz: $fmt for ${SECONDS_EACH}s"
  if ! "$runner" "$corpus" -max_total_time="$SECONDS_EACH" -max_len=65536 \
       -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$findings/" -print_final_stats=1 "${extra[@]}" \
       >"$B/fuzz_$fmt.log" 2>&1 || [ -n "$(ls -A "$findings")" ]; then
    echo "fuzz: $fmt FOUND A PROBLEM, see $B/fuzz_$fmt.log and $findings/"; status=1
  fi
  # -fork=1 prints no final stats; its last status line has the execs.
  { grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$B/fuzz_$fmt.log" ||
    grep -E "^#[0-9]+: " "$B/fuzz_$fmt.log" | tail -1; } | tr '\n' ' ' || true; echo
done
exit $status
