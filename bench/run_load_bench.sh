#!/usr/bin/env bash
# One replica serving a fleet (bench/RESULTS.md, the sections each row
# names): runs the benchmark of each row in turn and prints its figures
# under the row's name.
#
#   bench/run_load_bench.sh [--build-dir DIR] [--rows "sessions crowds categories learning http"]
#
# Builds nothing (DIR defaults to build/rel). Rows:
#   sessions    run_session_load.sh: 1, 10 and 50 simulated robots searching
#   crowds      recognition_bench RecognizeCrowd: 100-10 000 objects without ids
#   categories  run_categories_bench.sh: unfiltered Recognize over 1 000 models
#   learning    learning_scale_bench: recordings of 500 and 5 000 snapshots
#   http        run_gateway_bench.sh: the HTTP/JSON gateway against gRPC
# Each row takes minutes (sessions learns story_1 with default learning).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$repo/build/rel"
rows="sessions crowds categories learning http"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --rows) rows="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "run_load_bench: unknown argument $1" >&2; exit 2 ;;
  esac
done
for row in $rows; do
  echo "=== $row"
  case "$row" in
    sessions) "$repo/bench/run_session_load.sh" --build-dir "$build_dir" ;;
    crowds)
      "$build_dir/bench/recognition_bench" --benchmark_filter='RecognizeCrowd/' \
        --benchmark_report_aggregates_only=true 2>&1 | grep -E '_median|^\|' ;;
    categories) "$repo/bench/run_categories_bench.sh" --build-dir "$build_dir" ;;
    learning) "$build_dir/bench/learning_scale_bench" --snapshots 500 --snapshots 5000 ;;
    http) "$repo/bench/run_gateway_bench.sh" --build-dir "$build_dir" ;;
    *) echo "run_load_bench: unknown row $row" >&2; exit 2 ;;
  esac
done
