# Shared by the bench/run_*.sh scripts: one sightlined at a time on a
# loopback port, stopped on exit. Source it after setting `sightlined` (the
# binary) and `bench_name` (for messages).

server_pid=""

# bench_stop_server: SIGTERM, then SIGKILL after 15 s.
bench_stop_server() {
  [[ -n "$server_pid" ]] || return 0
  kill -TERM "$server_pid" 2>/dev/null || true
  for _ in $(seq 150); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$server_pid" 2>/dev/null || true
  wait "$server_pid" 2>/dev/null || true
  server_pid=""
}

# bench_start_server STORE_FILE LOG [FLAGS...]: a server on a SQLite store,
# its JSON log in LOG; sets server_pid, address and grpc_port once it
# serves, and http_port with --http-listen.
bench_start_server() {
  local store="$1" log="$2"
  shift 2
  "$sightlined" --listen 127.0.0.1:0 --store "sqlite://$store" --log-format json "$@" 2>"$log" &
  server_pid=$!
  local port=""
  for _ in $(seq 600); do
    port="$(grep -m1 '"event":"startup.serving"' "$log" | grep -o '"port":[0-9]*' | cut -d: -f2 || true)"
    [[ -n "$port" ]] && break
    kill -0 "$server_pid" 2>/dev/null || { echo "$bench_name: sightlined exited:" >&2; cat "$log" >&2; exit 1; }
    sleep 0.1
  done
  [[ -n "$port" ]] || { echo "$bench_name: no startup.serving within 60 s" >&2; exit 1; }
  address="127.0.0.1:$port"
  grpc_port="$port"
  http_port="$(grep -m1 '"event":"startup.serving"' "$log" | grep -o '"http_port":[0-9]*' | cut -d: -f2 || true)"
}

# bench_server_ms LOG METHOD [FROM_LINE]: p50 and p99 of METHOD's server
# time (the rpc log's "ms") in LOG, from line FROM_LINE on.
bench_server_ms() {
  tail -n +"${3:-1}" "$1" | grep '"event":"rpc"' | grep "\"method\":\"$2\"" |
    grep -o '"ms":[0-9.]*' | cut -d: -f2 | sort -g |
    awk '{v[NR]=$1} END {if (NR) printf "p50 %.1f ms, p99 %.1f ms (%d calls)", v[int(NR*0.5)+1], v[int(NR*0.99)+1], NR; else printf "no calls"}'
}
