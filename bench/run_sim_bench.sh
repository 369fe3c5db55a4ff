#!/usr/bin/env bash
# Search experiments (bench/RESULTS.md, docs/sim.md): sightline-sim on every
# story_1 world of the lab and on the bundled example kitchen, with the
# strategies asr, direct and coverage, from every documented start, with
# several seeds, noise-free and with noise, misses and occlusion.
#
#   bench/run_sim_bench.sh [--build-dir DIR] [--topology T] [--seeds "1 2 3 4 5"]
#                          [--noisy-seeds "1 2 3 4 5"] [--starts "0 1 2"]
#                          [--worlds "a b"] [--strategies "asr direct coverage"]
#                          [--no-example] [--no-lab] [--out DIR] [--max-views N]
#                          [--sim-flags "..."]
#
# Builds nothing. Starts DIR/server/sightlined (DIR defaults to
# /tmp/build-bench) with --object-db on a fresh SQLite store: for the lab,
# uploads story_1 with the `sightline` CLI and learns its four categories
# with --topology (default: the server's default, topology selection;
# `star` is quicker); for the example, the example demonstrations and its
# two categories as stars (--environment kitchen --completion all, as
# scripts/demo). Then runs DIR/clients/sim/sightline-sim for every world x
# start x strategy x seed, noise-free with --seeds and with
# `--noise-position 0.02 --miss-probability 0.2 --occlusion` with
# --noisy-seeds (empty: none), keeps each episode's --summary-json in --out
# (default a temp dir) and prints the table (bench/sim_table.py).
# Noise-free, direct and coverage run once: neither depends on the seed
# without noise. --max-views (default 1500: more than the lab's direct
# search needs to see every place, so every strategy stops by itself) and
# --sim-flags are passed to every episode. Episodes run at nice 10.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir=/tmp/build-bench
topology=""
seeds="1 2 3 4 5"
noisy_seeds="1 2 3 4 5"
starts="0 1 2"
worlds="story_1 story_1_all_in_schrank story_1_all_in_spuelkorb story_1_marker5_in_spuelkorb_rest_on_table story_1_only_gedeck_rotated_and_displaced_on_same_tabel"
strategies="asr direct coverage"
example=1
lab=1
out=""
sim_flags=""
max_views=1500
noise_flags="--noise-position 0.02 --miss-probability 0.2 --occlusion"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --topology) topology="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --noisy-seeds) noisy_seeds="$2"; shift 2 ;;
    --starts) starts="$2"; shift 2 ;;
    --worlds) worlds="$2"; shift 2 ;;
    --strategies) strategies="$2"; shift 2 ;;
    --no-example) example=0; shift ;;
    --no-lab) lab=0; shift ;;
    --out) out="$2"; shift 2 ;;
    --sim-flags) sim_flags="$2"; shift 2 ;;
    --max-views) max_views="$2"; shift 2 ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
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
if [[ $lab -eq 1 && ! -f "$data/demonstrations/story_1.json" ]]; then
  echo "*** run_sim_bench: real data not found at $data; the lab is skipped (set SIGHTLINE_DATA_DIR) ***" >&2
  lab=0
fi

work="$(mktemp -d /tmp/sightline-sim-bench.XXXXXX)"
out="${out:-$work/episodes}"
mkdir -p "$out"
bench_name=run_sim_bench
source "$repo/bench/lib.sh"
stop_server() {
  bench_stop_server
  rm -rf "$work/store.db"*
}
trap stop_server EXIT
trap 'exit 130' INT TERM

# start_server OBJECT_DB: a fresh server; sets $address.
start_server() {
  stop_server
  bench_start_server "$work/store.db" "$work/server.log" --object-db "$1"
}
cli() { timeout 1800 "$sightline" --server "$address" "$@"; }
learn() {
  cli learn "$@" >/dev/null 2>"$work/learn.err" || { cat "$work/learn.err" >&2; exit 1; }
}

# episodes WORLD_FILE [sim flags...]: every start x strategy x seed x noise.
episodes() {
  local world_file="$1"; shift
  local world; world="$(basename "$world_file" .json)"
  for start in $starts; do
    for strategy in $strategies; do
      for noise in clean noisy; do
        local run_seeds="$seeds" flags=""
        if [[ $noise == noisy ]]; then run_seeds="$noisy_seeds"; flags="$noise_flags"; fi
        for seed in $run_seeds; do
          # Without noise only asr's server predictions depend on the seed.
          [[ $noise == clean && $strategy != asr && $seed != "${run_seeds%% *}" ]] && continue
          local name="$world.$start.$strategy.$noise.$seed"
          if ! timeout 3600 nice -n 10 "$sim" --server "$address" --world "$world_file" --strategy "$strategy" \
              --seed "$seed" --start "$start" --max-views "$max_views" $flags $sim_flags "$@" \
              --summary-json "$out/$name.json" >"$out/$name.log" 2>&1; then
            echo "run_sim_bench: $name failed:" >&2; tail -5 "$out/$name.log" >&2; exit 1
          fi
          echo "$name: $(grep -m1 '^simulated time' "$out/$name.log"); $(tail -1 "$out/$name.log")" >&2
        done
      done
    done
  done
}

if [[ $lab -eq 1 ]]; then
  start_server "$data/env/object_database.json"
  cli upload "$data/demonstrations/story_1.json" --object-db "$data/env/object_database.json" >/dev/null
  for category in Gedeck_Ende gedeck Gedeck_Schrank_2 Spuelkorb_3; do
    learn_flags=()
    [[ -z "$topology" ]] || learn_flags+=(--topology "$topology")
    # Gedeck_Ende has 220 demonstrations; selection on it takes minutes for
    # little gain, so it is learned complete unless a topology is forced.
    [[ -n "$topology" || $category != Gedeck_Ende ]] || learn_flags+=(--topology complete)
    learn "$category" "${learn_flags[@]}"
  done
  echo "lab: server $address, models learned with topology ${topology:-default}; episodes in $out" >&2
  for world in $worlds; do episodes "$data/worlds/$world.json"; done
fi
if [[ $example -eq 1 ]]; then
  start_server "$repo/examples/env/object_database.json"
  cli upload "$repo/examples/breakfast.json" >/dev/null
  for category in breakfast_setting coffee_corner; do learn "$category" --topology star; done
  echo "example: server $address; episodes in $out" >&2
  episodes "$repo/examples/worlds/breakfast_kitchen.json" --environment kitchen --completion all
fi
python3 "$repo/bench/sim_table.py" "$out"
