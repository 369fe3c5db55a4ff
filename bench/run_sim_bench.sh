#!/usr/bin/env bash
# Search experiments: sightline-sim on every story_1 world of the lab, both
# strategies, several seeds and the documented start poses (bench/RESULTS.md).
#
#   bench/run_sim_bench.sh [--build-dir DIR] [--topology T] [--seeds "1 2 3"]
#                          [--starts "0 1 2"] [--worlds "a b"] [--out DIR]
#                          [--max-views N] [--sim-flags "--coverage-tilts=-35"]
#
# Builds nothing. Starts DIR/server/sightlined (DIR defaults to
# /tmp/build-bench) with --object-db on a fresh SQLite store, uploads
# story_1 with the `sightline` CLI, learns its four categories with
# --topology (default: the server's default, topology selection; `star` is
# quicker), then runs DIR/clients/sim/sightline-sim for every world x start x
# strategy x seed, keeps each episode's --summary-json in --out (default a
# temp dir) and prints the table of medians (bench/sim_table.py).
# --max-views (default 400, more than the lab's 384 coverage views) and
# --sim-flags are passed to every episode.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir=/tmp/build-bench
topology=""
seeds="1 2 3 4 5"
starts="0 1 2"
worlds="story_1 story_1_all_in_schrank story_1_all_in_spuelkorb story_1_marker5_in_spuelkorb_rest_on_table story_1_only_gedeck_rotated_and_displaced_on_same_tabel"
out=""
sim_flags=""
max_views=400
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --topology) topology="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --starts) starts="$2"; shift 2 ;;
    --worlds) worlds="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --sim-flags) sim_flags="$2"; shift 2 ;;
    --max-views) max_views="$2"; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "run_sim_bench: unknown argument $1" >&2; exit 2 ;;
  esac
done
sightlined="$build_dir/server/sightlined"
sightline="$build_dir/clients/sightline"
sim="$build_dir/clients/sim/sightline-sim"
for binary in "$sightlined" "$sightline" "$sim"; do
  [[ -x "$binary" ]] || { echo "run_sim_bench: $binary not found; build first (see bench/RESULTS.md)" >&2; exit 2; }
done

data="${SIGHTLINE_DATA_DIR:-$repo/../shared/data}"
if [[ ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** run_sim_bench: real data not found at $data; nothing was measured (set SIGHTLINE_DATA_DIR) ***" >&2
  exit 0
fi

work="$(mktemp -d /tmp/sightline-sim-bench.XXXXXX)"
out="${out:-$work/episodes}"
mkdir -p "$out"
server_pid=""
cleanup() {
  if [[ -n "$server_pid" ]]; then kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
  rm -rf "$work/store.db"*
}
trap cleanup EXIT
trap 'exit 130' INT TERM

"$sightlined" --listen 127.0.0.1:0 --store "sqlite://$work/store.db" --log-format json \
  --object-db "$data/env/object_database.json" 2>"$work/server.log" &
server_pid=$!
port=""
for _ in $(seq 200); do
  port="$(grep -m1 '"event":"startup.serving"' "$work/server.log" | grep -o '"port":[0-9]*' | cut -d: -f2 || true)"
  [[ -n "$port" ]] && break
  kill -0 "$server_pid" 2>/dev/null || { echo "run_sim_bench: sightlined exited:" >&2; cat "$work/server.log" >&2; exit 1; }
  sleep 0.1
done
[[ -n "$port" ]] || { echo "run_sim_bench: no startup.serving line within 20 s" >&2; exit 1; }
address="127.0.0.1:$port"
cli() { timeout 1800 "$sightline" --server "$address" "$@"; }
cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" >/dev/null
for category in Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3; do
  learn_flags=()
  [[ -z "$topology" ]] || learn_flags+=(--topology "$topology")
  # Gedeck_Ende has 220 demonstrations; selection on it takes minutes for
  # little gain, so it is learned complete unless a topology is forced.
  [[ -n "$topology" || $category != Gedeck_Ende ]] || learn_flags+=(--topology complete)
  cli learn "$category" "${learn_flags[@]}" >/dev/null 2>"$work/learn.err" || { cat "$work/learn.err" >&2; exit 1; }
done
echo "server $address, models learned with topology ${topology:-default}; episodes in $out" >&2

for world in $worlds; do
  for start in $starts; do
    for strategy in asr coverage; do
      for seed in $seeds; do
        # Coverage does not depend on the seed (no noise, no server choices).
        [[ $strategy == coverage && $seed != "${seeds%% *}" ]] && continue
        name="$world.$start.$strategy.$seed"
        if ! timeout 1800 "$sim" --server "$address" --world "$data/worlds/$world.json" --strategy "$strategy" \
            --seed "$seed" --start "$start" --max-views "$max_views" $sim_flags --summary-json "$out/$name.json" >"$out/$name.log" 2>&1; then
          echo "run_sim_bench: $name failed:" >&2; tail -5 "$out/$name.log" >&2; exit 1
        fi
        echo "$name: $(tail -1 "$out/$name.log")" >&2
      done
    done
  done
done
python3 "$repo/bench/sim_table.py" "$out"
