#!/usr/bin/env bash
# Runs every fuzz target of a SIGHTLINE_FUZZ=ON build (tests/fuzz/fuzz_*) for
# a bounded time, each on a copy of its seed corpus corpus/<target>/ in a
# temporary directory (tests/ is never written), with <target>.dict when there
# is one. Fails if any target finds a crash, leak, timeout or memory blow-up,
# and prints the input and the command that reproduces it.
# Usage: tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS
set -euo pipefail
if (($# != 2)); then
  echo "usage: $0 BUILD_DIR SECONDS" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
seconds=$2
here=$(cd "$(dirname "$0")" && pwd)

# Largest input per target: a few times its largest seed. Default 4096.
declare -A max_len=([fuzz_demonstration_json]=8192 [fuzz_asr_recording]=16384 [fuzz_http_gateway]=16384)

mapfile -t binaries < <(find "$build/tests/fuzz" -maxdepth 1 -type f -name 'fuzz_*' ! -name '*_corpus' -perm -u+x | sort)
if ((${#binaries[@]} == 0)); then
  echo "run_fuzzers: no fuzz targets in $build/tests/fuzz; build the target fuzz_all" >&2
  exit 2
fi
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
work=$(mktemp -d /tmp/sightline_fuzz.XXXXXX)
failed=0
for binary in "${binaries[@]}"; do
  name=$(basename "$binary")
  corpus=$work/$name/corpus
  artifacts=$work/$name/artifacts/
  mkdir -p "$corpus" "$artifacts"
  if [[ -d $here/corpus/$name ]]; then cp "$here/corpus/$name"/* "$corpus/"; fi
  options=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10
           -max_len="${max_len[$name]:-4096}" -artifact_prefix="$artifacts" -print_final_stats=1)
  if [[ -f $here/$name.dict ]]; then options+=(-dict="$here/$name.dict"); fi
  echo "-- $name: ${seconds} s"
  if "$binary" "${options[@]}" "$corpus" >"$work/$name/log" 2>&1; then
    grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$work/$name/log" || true
  else
    failed=1
    tail -n 60 "$work/$name/log"
    for input in "$artifacts"*; do
      [[ -e $input ]] || continue
      echo "FAILED: $name: input $input"
      echo "  reproduce: $binary $input"
    done
    echo "FAILED: $name: full log $work/$name/log"
  fi
done

if ((failed)); then
  echo "run_fuzzers: findings kept in $work" >&2
  exit 1
fi
rm -rf "$work"
echo "run_fuzzers: no findings"
