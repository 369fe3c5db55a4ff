#!/usr/bin/env bash
# Server benchmark: Recognize round trips over loopback and the server's peak
# memory with all story_1 models loaded (bench/RESULTS.md).
#
#   bench/run_server_bench.sh [--build-dir DIR] [--seconds N] [--threads N]
#                             [--server-threads N] [--topologies "star complete default"]
#                             [SIGHTLINED]
#
# Builds nothing. Starts SIGHTLINED (default DIR/server/sightlined; DIR
# defaults to /tmp/build-bench) on 127.0.0.1 with a free port and a fresh
# SQLite store in a temp dir, uploads story_1 with the `sightline` CLI, and
# for each topology (star, complete, then default: `sightline learn` without
# --topology, what users get) learns the four story_1 categories, runs
# grpc_load with --threads client threads for --seconds each (a story_1
# snapshot against every model, the --floor request that measures the RPC
# path alone, and the original's 285 story_1 benchmark queries in turn) and
# reads the server's VmHWM/VmRSS from /proc. --server-threads is passed to
# sightlined as --threads (default: the server's own). Stops the server
# with SIGTERM at the end, on error or on Ctrl-C. Every step is bounded by
# a timeout.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir=/tmp/build-bench
seconds=10
threads=2
server_threads=""
topologies="star complete default"
sightlined=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --server-threads) server_threads="$2"; shift 2 ;;
    --topologies) topologies="$2"; shift 2 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "run_server_bench: unknown flag $1" >&2; exit 2 ;;
    *) sightlined="$1"; shift ;;
  esac
done
sightlined="${sightlined:-$build_dir/server/sightlined}"
sightline="$build_dir/clients/sightline"
grpc_load="$build_dir/bench/grpc_load"
for binary in "$sightlined" "$sightline" "$grpc_load"; do
  [[ -x "$binary" ]] || { echo "run_server_bench: $binary not found; build first (see bench/RESULTS.md)" >&2; exit 2; }
done

data="${SIGHTLINE_DATA_DIR:-$repo/../shared/data}"
if [[ ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** run_server_bench: real data not found at $data; nothing was measured (set SIGHTLINE_DATA_DIR) ***" >&2
  exit 0
fi
export SIGHTLINE_DATA_DIR="$data"

work="$(mktemp -d /tmp/sightline-server-bench.XXXXXX)"
server_pid=""
stop_server() {
  [[ -n "$server_pid" ]] || return 0
  if kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid"
    # Graceful shutdown waits for in-flight RPCs; give it 15 s, then insist.
    for _ in $(seq 150); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$server_pid" 2>/dev/null; then
      echo "run_server_bench: server did not stop on SIGTERM within 15 s; killing it" >&2
      kill -KILL "$server_pid"
    fi
  fi
  wait "$server_pid" 2>/dev/null || true
  server_pid=""
}
cleanup() { stop_server; rm -rf "$work"; }
trap cleanup EXIT
trap 'exit 130' INT TERM

memory() {  # VmHWM and VmRSS of the server, e.g. "VmHWM 41236 kB VmRSS 40112 kB"
  awk '/^VmHWM|^VmRSS/ {printf "%s %s %s ", $1, $2, $3}' "/proc/$server_pid/status" | sed 's/: / /g; s/ $//'
}

server_flags=(--listen 127.0.0.1:0 --store "sqlite://$work/store.db")
[[ -z "$server_threads" ]] || server_flags+=(--threads "$server_threads")
"$sightlined" "${server_flags[@]}" 2>"$work/server.log" &
server_pid=$!
port=""
for _ in $(seq 200); do
  port="$(grep -m1 '"event":"startup.serving"' "$work/server.log" | grep -o '"port":[0-9]*' | cut -d: -f2 || true)"
  [[ -n "$port" ]] && break
  kill -0 "$server_pid" 2>/dev/null || { echo "run_server_bench: sightlined exited:" >&2; cat "$work/server.log" >&2; exit 1; }
  sleep 0.1
done
[[ -n "$port" ]] || { echo "run_server_bench: no startup.serving line within 20 s" >&2; cat "$work/server.log" >&2; exit 1; }
address="127.0.0.1:$port"
echo "server      pid $server_pid at $address, store $work/store.db, flags ${server_flags[*]}"
echo "startup     $(memory)"

cli() { timeout 300 "$sightline" --server "$address" "$@"; }
cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" | sed 's/^/upload      /'

categories=(Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3)
for topology in $topologies; do
  case "$topology" in
    star|complete) learn_flags=(--topology "$topology") ;;
    default) learn_flags=() ;;
    *) echo "run_server_bench: unknown topology $topology (star, complete, default)" >&2; exit 2 ;;
  esac
  for category in "${categories[@]}"; do
    # The progress bar goes to stderr; keep it out of the report unless learning fails.
    start="$(date +%s.%N)"
    if ! cli learn "$category" "${learn_flags[@]}" >"$work/learn.out" 2>"$work/learn.err"; then
      cat "$work/learn.out" "$work/learn.err" >&2
      exit 1
    fi
    wall="$(echo "$(date +%s.%N) - $start" | bc)"
    awk -v c="$category" -v t="$topology" -v w="$wall" '/^learned/ {v=$4} /duration/ {d=$2" "$3}
      END {printf "learn       %s %s version %s: job %s, CLI wall %.2f s\n", c, t, v, d, w}' "$work/learn.out"
  done
  echo "memory      $topology, learned: $(memory)"
  # grpc_load's warm-up requests use every model once before measuring. Its
  # errors are findings, not a reason to stop: report them and go on. The
  # --floor run is the same RPC path without recognition work.
  for mode in snapshot floor queries; do
    flags=(--server "$address" --threads "$threads" --seconds "$seconds")
    [[ $mode == snapshot ]] || flags+=("--$mode")
    load_rc=0
    timeout $((seconds + 120)) "$grpc_load" "${flags[@]}" >"$work/load.out" 2>"$work/load.err" || load_rc=$?
    sed "s/^grpc_load:/load        $topology:/" "$work/load.out" "$work/load.err"
    [[ $load_rc -eq 0 ]] || echo "load        $topology: grpc_load exited $load_rc"
  done
  echo "memory      $topology, after load: $(memory)"
done
stop_server
echo "shutdown    SIGTERM, clean: $(grep -c '"event":"shutdown.done"' "$work/server.log") shutdown.done line"
