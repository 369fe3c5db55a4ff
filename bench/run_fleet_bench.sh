#!/usr/bin/env bash
# Fleet benchmark (bench/RESULTS.md): Recognize throughput and latency
# against 1 and against 3 sightlined replicas on one PostgreSQL database, and
# how long after a learning job finishes every replica serves the new
# version.
#
#   bench/run_fleet_bench.sh [--build-dir DIR] [--seconds N] [--threads N] [--rounds N]
#
# Builds nothing (DIR defaults to /tmp/build-bench and must hold sightlined,
# sightline, bench/grpc_load and tests/support/sightline_test_postgres, the
# tests' throwaway PostgreSQL). Uploads story_1 and learns its four
# categories (star) through the first replica; grpc_load spreads --threads
# client threads over the replicas. For the version lag, --rounds times: a
# star model is learned through replica 1, and each replica is polled with
# `sightline recognize` until it answers with the new version; the lag is
# measured from the job's finished_at. Everything is stopped at the end.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir=/tmp/build-bench
seconds=10
threads=4
rounds=5
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "run_fleet_bench: unknown argument $1" >&2; exit 2 ;;
  esac
done
sightlined="$build_dir/server/sightlined"
sightline="$build_dir/clients/sightline"
grpc_load="$build_dir/bench/grpc_load"
postgres="$build_dir/tests/support/sightline_test_postgres"
for binary in "$sightlined" "$sightline" "$grpc_load" "$postgres"; do
  [[ -x "$binary" ]] || { echo "run_fleet_bench: $binary not found; build first" >&2; exit 2; }
done
data="${SIGHTLINE_DATA_DIR:-$repo/../shared/data}"
if [[ ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** run_fleet_bench: real data not found at $data; nothing was measured ***" >&2
  exit 0
fi
export SIGHTLINE_DATA_DIR="$data"

work="$(mktemp -d /tmp/sightline-fleet-bench.XXXXXX)"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  "$postgres" stop "$work/pg" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

"$postgres" start "$work/pg" >/dev/null
url="$(cat "$work/pg/url")/postgres"
echo "postgresql  $url (throwaway, fsync off)"

# Starts replica $1 and sets addresses[$1]; waits for its startup.serving line.
addresses=()
start_replica() {
  local log="$work/replica-$1.log"
  "$sightlined" --listen 127.0.0.1:0 --store "$url" --worker-id "replica-$1" --threads 4 \
    --store-pool 4 --model-refresh 60 2>"$log" &
  pids+=($!)
  local port=""
  for _ in $(seq 300); do
    port="$(grep -m1 '"event":"startup.serving"' "$log" | grep -o '"port":[0-9]*' | cut -d: -f2 || true)"
    [[ -n "$port" ]] && break
    sleep 0.1
  done
  [[ -n "$port" ]] || { echo "run_fleet_bench: replica $1 did not start:" >&2; cat "$log" >&2; exit 1; }
  addresses[$1]="127.0.0.1:$port"
}

start_replica 1
cli() { timeout 300 "$sightline" --server "${addresses[1]}" "$@"; }
cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" >/dev/null
for category in Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3; do
  cli learn "$category" --topology star >/dev/null 2>&1
done
echo "models      story_1, 4 categories, star"

load() {  # $1: comma-separated addresses
  timeout $((seconds + 120)) "$grpc_load" --server "$1" --threads "$threads" --seconds "$seconds" \
    | sed 's/^grpc_load:/load       /'
}
load "${addresses[1]}"
start_replica 2
start_replica 3
load "${addresses[1]},${addresses[2]},${addresses[3]}"

# Version lag: learn through replica 1, poll all three with the middle
# snapshot of a Gedeck_Ende demonstration.
python3 - "$data/demonstrations/story_1.json" "$work/query.json" <<'EOF'
import json, sys
for scene in json.load(open(sys.argv[1]))["scenes"]:
    if scene["category"] == "Gedeck_Ende":
        snapshot = scene["snapshots"][len(scene["snapshots"]) // 2]
        json.dump({"objects": snapshot["objects"]}, open(sys.argv[2], "w"))
        break
EOF
query="$work/query.json"
# The version replica $1 recognizes Gedeck_Ende with (0: none).
served_version() {
  timeout 10 "$sightline" --server "$1" --json recognize "$query" 2>/dev/null | python3 -c '
import json, sys
d = json.load(sys.stdin)
print(max([int(i.get("modelVersion", 0)) for i in d.get("instances", []) if i.get("category") == "Gedeck_Ende"] or [0]))' \
    2>/dev/null || echo 0
}
for round in $(seq "$rounds"); do
  job="$(cli --json learn Gedeck_Ende --topology star 2>/dev/null)"
  version="$(echo "$job" | python3 -c 'import json,sys; print(json.load(sys.stdin)["modelVersion"])')"
  finished="$(echo "$job" | python3 -c 'import json,sys
from datetime import datetime
t=json.load(sys.stdin)["finishedAt"]
print(datetime.fromisoformat(t.replace("Z","+00:00")).timestamp())')"
  lags=()
  for replica in 1 2 3; do
    until [[ "$(served_version "${addresses[$replica]}")" -ge "$version" ]]; do :; done
    lags+=("$(python3 -c "import time; print(f'{time.time() - $finished:.3f}')")")
  done
  echo "lag         round $round version $version: replicas serve it ${lags[*]} s after the job finished (CLI polling, ~30 ms a poll)"
done
