#!/usr/bin/env bash
# HTTP/JSON gateway benchmark (bench/RESULTS.md, "HTTP/JSON gateway"): the
# same Recognize over gRPC and over the gateway.
#
#   bench/run_gateway_bench.sh [--build-dir DIR] [--sightlined BINARY] [--seconds N] [--rounds N]
#
# Builds nothing. Starts one plaintext sightlined (gRPC + HTTP) on a fresh
# SQLite store, uploads story_1 and learns its four categories as stars.
# Then, --rounds times, interleaved: grpc_load --objects 5000 over grpc and
# over http, and one 8-object snapshot (grpc_load's default request) over
# grpc and over http, one thread each; and ten POSTs of a 10 001-object
# Recognize body, refused under the default --max-objects. Prints per case
# the median over rounds of the p50 wall time, of the server's median time
# per call (its rpc log; an over-limit body the gateway refuses never
# reaches it), and the gateway's cost (http - grpc, http / grpc).
# --sightlined runs another server binary (an older build, for a before).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir=/tmp/build-bench
sightlined=""
seconds=5
rounds=3
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --sightlined) sightlined="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "run_gateway_bench: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$sightlined" ]] || sightlined="$build_dir/server/sightlined"
sightline="$build_dir/clients/sightline"
grpc_load="$build_dir/bench/grpc_load"
for binary in "$sightlined" "$sightline" "$grpc_load"; do
  [[ -x "$binary" ]] || { echo "run_gateway_bench: $binary not found; build first" >&2; exit 2; }
done
data="${SIGHTLINE_DATA_DIR:-$repo/../shared/data}"
if [[ ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** run_gateway_bench: real data not found at $data; nothing was measured (set SIGHTLINE_DATA_DIR) ***" >&2
  exit 0
fi
export SIGHTLINE_DATA_DIR="$data"

bench_name=run_gateway_bench
source "$repo/bench/lib.sh"
work="$(mktemp -d /tmp/sightline-gateway.XXXXXX)"
cleanup() { bench_stop_server; rm -rf "$work"; }
trap cleanup EXIT
trap 'exit 130' INT TERM

bench_start_server "$work/store.db" "$work/server.log" --http-listen 127.0.0.1:0
cli() { timeout 300 "$sightline" --server "127.0.0.1:$grpc_port" "$@"; }
cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" >/dev/null
for category in Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3; do
  cli learn "$category" --topology star >/dev/null 2>"$work/learn.err" || { cat "$work/learn.err" >&2; exit 1; }
done
echo "server      $sightlined grpc :$grpc_port http :$http_port; story_1 learned (4 categories, star)"

# The over-limit body: 10 001 objects, copies of the bundled Recognize example's.
python3 - "$repo/examples/http/recognize_breakfast_partial.json" "$work/over.json" <<'EOF'
import json, sys
objects = json.load(open(sys.argv[1]))["objects"]
crowd = [dict(objects[i % len(objects)], id=str(i)) for i in range(10001)]
json.dump({"objects": crowd}, open(sys.argv[2], "w"))
EOF

# The server's median ms over the rpc log lines written since line $1.
server_ms() {
  tail -n +"$(($1 + 1))" "$work/server.log" | grep '"event":"rpc"' | grep -o '"ms":[0-9.e+-]*' |
    cut -d: -f2 | sort -g | awk '{v[NR] = $1} END {print NR ? v[int((NR + 1) / 2)] : "nan"}'
}
declare -A targets=(
  [grpc_5000]="--server 127.0.0.1:$grpc_port --objects 5000"
  [http_5000]="--server 127.0.0.1:$http_port --http --objects 5000"
  [grpc_8]="--server 127.0.0.1:$grpc_port"
  [http_8]="--server 127.0.0.1:$http_port --http"
)
order=(grpc_5000 http_5000 grpc_8 http_8)
for round in $(seq "$rounds"); do
  for case in "${order[@]}"; do
    before="$(wc -l <"$work/server.log")"
    # shellcheck disable=SC2086
    timeout $((seconds + 300)) "$grpc_load" ${targets[$case]} --threads 1 --warmup 5 \
      --seconds "$seconds" >"$work/load.out" 2>"$work/load.err" || { cat "$work/load.out" "$work/load.err" >&2; exit 1; }
    p50="$(grep -o 'p50_ms [0-9.]*' "$work/load.out" | cut -d' ' -f2)"
    echo "round $round $case wall_p50_ms $p50 server_ms $(server_ms "$before")"
    echo "$case $p50 $(server_ms "$before")" >>"$work/figures"
  done
  before="$(wc -l <"$work/server.log")"
  for _ in $(seq 10); do
    curl -s -o "$work/refusal.json" -w '%{http_code} %{time_total}\n' -H 'Content-Type: application/json' \
      --data-binary "@$work/over.json" "http://127.0.0.1:$http_port/v1/RecognitionService/Recognize"
  done >"$work/refusals"
  refused_ms="$(awk '{print $2 * 1000}' "$work/refusals" | sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}')"
  echo "round $round over_10001 http $(cut -d' ' -f1 "$work/refusals" | sort -u | tr '\n' ' ')wall_p50_ms $refused_ms server_ms $(server_ms "$before") $(cat "$work/refusal.json")"
  echo "over_10001 $refused_ms $(server_ms "$before")" >>"$work/figures"
done

median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
figure() { awk -v c="$1" -v f="$2" '$1 == c {print $f}' "$work/figures" | median; }
echo
printf '%-11s %12s %12s\n' case wall_p50_ms server_ms
for case in "${order[@]}" over_10001; do
  printf '%-11s %12.3f %12s\n' "$case" "$(figure "$case" 2)" "$(figure "$case" 3)"
done
for n in 5000 8; do
  grpc="$(figure "grpc_$n" 2)"
  http="$(figure "http_$n" 2)"
  printf 'gateway on %-5s objects: http - grpc %.3f ms, http / grpc %.2f\n' "$n" \
    "$(echo "$http - $grpc" | bc -l)" "$(echo "$http / $grpc" | bc -l)"
done
