#!/usr/bin/env bash
# Many categories in one store (bench/RESULTS.md, "Many categories"): unfiltered
# Recognize of a story_1 snapshot when the store also holds N models of
# other sites, none of whose object types the query contains, against the
# same with only story_1's four models; and the first call after a restart.
#
#   bench/run_categories_bench.sh [--build-dir DIR] [--models N] [--seconds N]
#
# Builds nothing (DIR defaults to build/rel and must hold sightlined,
# sightline, bench/grpc_load and the Python client's stubs, run by Debian's
# /usr/bin/python3 with python3-grpcio). Learns story_1's
# four categories (default learning), then imports N renamed copies of
# Gedeck_Ende whose object types are renamed too ("site<i>_<type>"), restarts
# the server on the same store and times one call, then runs grpc_load
# (one client thread). Server times are the rpc log's "ms" of Recognize.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$repo/build/rel"
models=1000
seconds=10
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --models) models="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "run_categories_bench: unknown argument $1" >&2; exit 2 ;;
  esac
done
sightlined="$build_dir/server/sightlined"
sightline="$build_dir/clients/sightline"
grpc_load="$build_dir/bench/grpc_load"
python_lib="$build_dir/clients/python/lib"
for binary in "$sightlined" "$sightline" "$grpc_load"; do
  [[ -x "$binary" ]] || { echo "run_categories_bench: $binary not found; build first" >&2; exit 2; }
done

data="${SIGHTLINE_DATA_DIR:-$repo/../shared/data}"
if [[ ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** run_categories_bench: real data not found at $data; nothing was measured (set SIGHTLINE_DATA_DIR) ***" >&2
  exit 0
fi
export SIGHTLINE_DATA_DIR="$data"

bench_name=run_categories_bench
source "$repo/bench/lib.sh"
work="$(mktemp -d /tmp/sightline-categories-bench.XXXXXX)"
cleanup() { bench_stop_server; rm -rf "$work"; }
trap cleanup EXIT
trap 'exit 130' INT TERM
cli() { timeout 600 "$sightline" --server "$address" "$@"; }

bench_start_server "$work/store.db" "$work/learn.log"
cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" >/dev/null
for category in Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3; do
  cli learn "$category" >/dev/null 2>"$work/learn.err" || { cat "$work/learn.err" >&2; exit 1; }
done
bench_stop_server  # SQLite keeps the last writes in its WAL until the server closes it
cp "$work/store.db" "$work/four.db"
bench_start_server "$work/store.db" "$work/import.log"

PYTHONPATH="$python_lib" /usr/bin/python3 - "$address" "$models" <<'EOF'
import sys, grpc
from sightline.v1 import model_pb2, model_pb2_grpc
address, count = sys.argv[1], int(sys.argv[2])
stub = model_pb2_grpc.ModelServiceStub(grpc.insecure_channel(address))
source = stub.ExportModel(model_pb2.ExportModelRequest(name="Gedeck_Ende"), timeout=60)
for i in range(count):
    copy = model_pb2.SceneModel()
    copy.CopyFrom(source)
    copy.name = f"site{i}_Gedeck_Ende"
    for o in copy.objects:
        o.type = f"site{i}_{o.type}"
    stub.ImportModel(model_pb2.ImportModelRequest(model=copy), timeout=60)
EOF
bench_stop_server

for store in four store; do
  bench_start_server "$work/$store.db" "$work/$store.log"
  loaded="$(grep -m1 '"event":"startup.models_loaded"' "$work/$store.log" | grep -o '"models":[0-9]*,"ms":[0-9]*' || true)"
  "$grpc_load" --server "$address" --threads 1 --warmup 0 --requests 1 >/dev/null
  first="$(grep '"event":"rpc"' "$work/$store.log" | grep -m1 'Recognize"' | grep -o '"ms":[0-9.]*' | cut -d: -f2)"
  timeout $((seconds + 120)) "$grpc_load" --server "$address" --threads 1 --seconds "$seconds" >"$work/load.out"
  echo "$store store ($loaded): first Recognize $first ms; $(grep -o 'p50_ms [0-9.]* p99_ms [0-9.]*' "$work/load.out") round trip; server $(bench_server_ms "$work/$store.log" Recognize)"
  bench_stop_server
done
