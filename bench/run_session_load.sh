#!/usr/bin/env bash
# Search sessions under load (bench/RESULTS.md, "Search sessions under
# load"): how long a robot waits for NextView and ReportDetections when
# one, ten or fifty simulated robots search the story_1 lab on one replica
# at once.
#
#   bench/run_session_load.sh [--build-dir DIR] [--topology T] [--views N] [--robots "1 10 50"]
#                             [--store FILE] [--sightlined BINARY] [--server-flags "..."]
#
# Builds nothing (DIR defaults to build/rel and must hold sightlined,
# sightline and clients/sim/sightline-sim). Learns story_1's four
# categories on a fresh SQLite store (default learning, Gedeck_Ende
# complete as in run_sim_bench.sh; --topology forces one), then for each
# count in --robots starts that many sightline-sim episodes together on
# the story_1 world (seed i, start group i mod 3, --max-views N, default
# 30) and waits for all. Prints per count: NextView and ReportDetections
# server time (the rpc log's "ms", p50/p99), NextView calls per second of
# the burst's wall time, and for one robot the p50 of views 21-30 and the
# session's first NextView. --store starts from a copy of a store that
# holds the four models already (no learning); --sightlined and
# --server-flags choose the server, for before/after runs.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$repo/build/rel"
topology=""
views=30
robots="1 10 50"
store=""
server_flags=""
sightlined=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --topology) topology="$2"; shift 2 ;;
    --views) views="$2"; shift 2 ;;
    --robots) robots="$2"; shift 2 ;;
    --store) store="$2"; shift 2 ;;
    --sightlined) sightlined="$2"; shift 2 ;;
    --server-flags) server_flags="$2"; shift 2 ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "run_session_load: unknown argument $1" >&2; exit 2 ;;
  esac
done
bench_name=run_session_load
sightlined="${sightlined:-$build_dir/server/sightlined}"
sightline="$build_dir/clients/sightline"
sim="$build_dir/clients/sim/sightline-sim"
for binary in "$sightlined" "$sightline" "$sim"; do
  [[ -x "$binary" ]] || { echo "$bench_name: $binary not found; build first" >&2; exit 2; }
done
data="${SIGHTLINE_DATA_DIR:-$repo/../shared/data}"
if [[ ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** $bench_name: real data not found at $data; nothing was measured (set SIGHTLINE_DATA_DIR) ***" >&2
  exit 0
fi
source "$repo/bench/lib.sh"
work="$(mktemp -d /tmp/sightline-session-load.XXXXXX)"
cleanup() { bench_stop_server; rm -rf "$work"; }
trap cleanup EXIT
trap 'exit 130' INT TERM

[[ -z "$store" ]] || cp "$store" "$work/store.db"
# shellcheck disable=SC2086  # --server-flags are words
bench_start_server "$work/store.db" "$work/server.log" --object-db "$data/env/object_database.json" $server_flags
cli() { timeout 1800 "$sightline" --server "$address" "$@"; }
if [[ -z "$store" ]]; then
  cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" >/dev/null
  for category in Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3; do
    flags=()
    [[ -z "$topology" ]] || flags+=(--topology "$topology")
    [[ -n "$topology" || $category != Gedeck_Ende ]] || flags+=(--topology complete)
    cli learn "$category" "${flags[@]}" >/dev/null 2>"$work/learn.err" || { cat "$work/learn.err" >&2; exit 1; }
  done
fi

# A robot that puts the lab's map first, so the bursts find it stored.
"$sim" --server "$address" --world "$data/worlds/story_1.json" --max-views 1 >/dev/null 2>&1

echo "search sessions on the story_1 lab, $views views each (topology ${topology:-default}; server time)"
for count in $robots; do
  from=$(($(wc -l <"$work/server.log") + 1))
  start=$(date +%s.%N)
  pids=()
  for i in $(seq "$count"); do
    "$sim" --server "$address" --world "$data/worlds/story_1.json" --seed "$i" --start $((i % 3)) \
      --max-views "$views" >"$work/sim.$i.log" 2>&1 &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do
    wait "$pid" || { echo "$bench_name: an episode failed:" >&2; tail -5 "$work"/sim.*.log >&2; exit 1; }
  done
  seconds=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')
  calls=$(tail -n +"$from" "$work/server.log" | grep '"event":"rpc"' | grep -c '"method":"NextView"' || true)
  printf '%3d robots: NextView %s, %.1f calls/s; ReportDetections %s\n' "$count" \
    "$(bench_server_ms "$work/server.log" NextView "$from")" "$(awk -v c="$calls" -v s="$seconds" 'BEGIN {print c / s}')" \
    "$(bench_server_ms "$work/server.log" ReportDetections "$from")"
  if [[ $count -eq 1 ]]; then
    tail -n +"$from" "$work/server.log" | grep '"event":"rpc"' | grep '"method":"NextView"' |
      grep -o '"ms":[0-9.]*' | cut -d: -f2 >"$work/one.ms"
    echo "           first NextView $(head -1 "$work/one.ms") ms; views 21-30 p50 $(sed -n 21,30p "$work/one.ms" | sort -g | awk '{v[NR]=$1} END {if (NR) printf "%.1f", v[int(NR*0.5)+1]}') ms"
  fi
done
