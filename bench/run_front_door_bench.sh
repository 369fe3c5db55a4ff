#!/usr/bin/env bash
# Front-door benchmark: what TLS, token checks and the HTTP/JSON gateway
# cost a Recognize round trip (bench/RESULTS.md, "Front door").
#
#   bench/run_front_door_bench.sh [--build-dir DIR] [--seconds N] [--rounds N] [--threads N]
#
# Builds nothing. Makes a throwaway CA and server certificate with openssl,
# starts three sightlined on 127.0.0.1 with fresh SQLite stores: one
# plaintext (gRPC + HTTP), one with TLS (gRPC + HTTPS, same certificate), one
# plaintext with --auth on and a robot token made on its store. Uploads
# story_1 to each and learns its four categories as stars. Then, --rounds
# times, runs grpc_load for --seconds against each of grpc, grpcs, token,
# http and https in turn (interleaved, so drift of the machine hits all alike),
# and prints each transport's median p50/p99 over the rounds and its ratio
# to plaintext gRPC. Every step is bounded by a timeout; both servers are
# stopped at the end, on error or on Ctrl-C.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir=/tmp/build-bench
seconds=5
rounds=3
threads=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "run_front_door_bench: unknown argument $1" >&2; exit 2 ;;
  esac
done
sightlined="$build_dir/server/sightlined"
sightline="$build_dir/clients/sightline"
grpc_load="$build_dir/bench/grpc_load"
for binary in "$sightlined" "$sightline" "$grpc_load"; do
  [[ -x "$binary" ]] || { echo "run_front_door_bench: $binary not found; build first" >&2; exit 2; }
done
data="${SIGHTLINE_DATA_DIR:-$repo/../shared/data}"
if [[ ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** run_front_door_bench: real data not found at $data; nothing was measured (set SIGHTLINE_DATA_DIR) ***" >&2
  exit 0
fi
export SIGHTLINE_DATA_DIR="$data"

work="$(mktemp -d /tmp/sightline-front-door.XXXXXX)"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do timeout 15 tail --pid="$pid" -f /dev/null || kill -KILL "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=bench-ca \
  -keyout "$work/ca.key" -out "$work/ca.pem" 2>/dev/null
openssl req -newkey rsa:2048 -nodes -subj /CN=localhost -keyout "$work/server.key" \
  -out "$work/server.csr" 2>/dev/null
openssl x509 -req -in "$work/server.csr" -CA "$work/ca.pem" -CAkey "$work/ca.key" -CAcreateserial \
  -days 2 -out "$work/server.pem" \
  -extfile <(printf 'subjectAltName=IP:127.0.0.1,DNS:localhost') 2>/dev/null

# start NAME FLAGS...: starts a server, sets NAME_grpc and NAME_http to its ports.
start() {
  local name=$1; shift
  "$sightlined" --listen 127.0.0.1:0 --http-listen 127.0.0.1:0 --store "sqlite://$work/$name.db" \
    "$@" 2>"$work/$name.log" &
  pids+=($!)
  local line=""
  for _ in $(seq 200); do
    line="$(grep -m1 '"event":"startup.serving"' "$work/$name.log" || true)"
    [[ -n "$line" ]] && break
    sleep 0.1
  done
  [[ -n "$line" ]] || { echo "run_front_door_bench: $name did not start:" >&2; cat "$work/$name.log" >&2; exit 1; }
  printf -v "${name}_grpc" '%s' "$(grep -o '"port":[0-9]*' <<<"$line" | cut -d: -f2)"
  printf -v "${name}_http" '%s' "$(grep -o '"http_port":[0-9]*' <<<"$line" | cut -d: -f2)"
}
start plain
start tls --tls-cert "$work/server.pem" --tls-key "$work/server.key"
# The tokens are made on the store before its server starts, as a deployment is set up.
new_token() {
  timeout 60 "$sightline" admin token create --role "$1" --namespace default --store "sqlite://$work/auth.db" 2>/dev/null
}
trainer_token="$(new_token trainer)"
robot_token="$(new_token robot)"
start auth --auth on --rate-limit 0  # the bench measures the check, not the limit
echo "servers     plain grpc :$plain_grpc http :$plain_http; tls grpcs :$tls_grpc https :$tls_http; auth grpc :$auth_grpc"

for server in "127.0.0.1:$plain_grpc" "127.0.0.1:$tls_grpc" "127.0.0.1:$auth_grpc"; do
  flags=()
  [[ $server == "127.0.0.1:$tls_grpc" ]] && flags=(--ca-file "$work/ca.pem")
  [[ $server == "127.0.0.1:$auth_grpc" ]] && flags=(--token "$trainer_token")
  cli() { timeout 300 "$sightline" --server "$server" "${flags[@]}" "$@"; }
  cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" >/dev/null
  for category in Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3; do
    cli learn "$category" --topology star >/dev/null 2>"$work/learn.err" || { cat "$work/learn.err" >&2; exit 1; }
  done
done
echo "learned     story_1, 4 categories, star, on all three"

declare -A targets=(
  [grpc]="--server 127.0.0.1:$plain_grpc"
  [grpcs]="--server 127.0.0.1:$tls_grpc --ca-file $work/ca.pem"
  [token]="--server 127.0.0.1:$auth_grpc --token $robot_token"
  [http]="--server 127.0.0.1:$plain_http --http"
  [https]="--server 127.0.0.1:$tls_http --http --ca-file $work/ca.pem"
)
order=(grpc grpcs token http https)
for round in $(seq "$rounds"); do
  for transport in "${order[@]}"; do
    # shellcheck disable=SC2086
    timeout $((seconds + 120)) "$grpc_load" ${targets[$transport]} --threads "$threads" \
      --seconds "$seconds" >"$work/load.out" 2>"$work/load.err" || { cat "$work/load.out" "$work/load.err" >&2; exit 1; }
    echo "round $round     $(cat "$work/load.out")"
    awk -v t="$transport" '{for (i = 1; i < NF; ++i) if ($i == "p50_ms") p50 = $(i+1); else if ($i == "p99_ms") p99 = $(i+1); else if ($i == "rps") rps = $(i+1)}
      END {print t, p50, p99, rps}' "$work/load.out" >>"$work/figures"
  done
done

median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
base_p50="$(awk '$1 == "grpc" {print $2}' "$work/figures" | median)"
base_p99="$(awk '$1 == "grpc" {print $3}' "$work/figures" | median)"
echo
printf '%-6s %10s %10s %10s %9s %9s\n' transport p50_ms p99_ms rps p50/grpc p99/grpc
for transport in "${order[@]}"; do
  p50="$(awk -v t="$transport" '$1 == t {print $2}' "$work/figures" | median)"
  p99="$(awk -v t="$transport" '$1 == t {print $3}' "$work/figures" | median)"
  rps="$(awk -v t="$transport" '$1 == t {print $4}' "$work/figures" | median)"
  printf '%-9s %10.3f %10.3f %10.1f %9.2f %9.2f\n' "$transport" "$p50" "$p99" "$rps" \
    "$(echo "$p50 / $base_p50" | bc -l)" "$(echo "$p99 / $base_p99" | bc -l)"
done
