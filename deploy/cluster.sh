#!/usr/bin/env bash
# ariso-server replicas behind nginx on loopback ports, for trying and
# testing the scale-out set-up of deploy/nginx/ariso.conf on one machine.
#
#   deploy/cluster.sh up --replicas N --dir DIR [--catalog FILE] [--port P] [--balance hash|round-robin]
#                        [--fail-timeout S] [-- SERVER_ARGS...]
#       starts N replicas (ports picked free) and nginx in front of them on
#       127.0.0.1:P (default: a free port), everything under DIR (logs,
#       nginx's config, pid and temp files); prints one line
#       `replica HOST:PORT PID` per replica and one `balancer HOST:PORT`.
#       Without --catalog the replicas serve the built-in volumes.
#       --balance round-robin drops the consistent hash (for comparing).
#       --fail-timeout S: how long nginx holds a replica down after it
#       failed (fail_timeout; 5 as in deploy/nginx/ariso.conf), shorter for
#       tests that kill replicas one after the other.
#   deploy/cluster.sh restart --dir DIR --replica K
#       starts replica K (1..N) again on its port (after it died or was
#       killed); prints its `replica` line.
#   deploy/cluster.sh down --dir DIR
#       stops every process `up` and `restart` started (by the pids recorded
#       in DIR, checked to be those programs still), nginx first.
#
# The server binary is $ARISO_SERVER when set, otherwise the release build's
# (`up` records it in DIR for `restart` and `down`).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
server=${ARISO_SERVER:-$root/build/release/server/ariso-server}
die() { echo "cluster.sh: $*" >&2; exit 2; }

command=${1:-}
[[ -n "$command" ]] && shift
replicas=3 dir="" catalog="" port="" replica="" balance=hash fail_timeout=5
server_args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --replicas) replicas=$2; shift 2 ;;
    --dir) dir=$2; shift 2 ;;
    --catalog) catalog=$2; shift 2 ;;
    --port) port=$2; shift 2 ;;
    --replica) replica=$2; shift 2 ;;
    --balance) balance=$2; shift 2 ;;
    --fail-timeout) fail_timeout=$2; shift 2 ;;
    --) shift; server_args=("$@"); break ;;
    *) die "unknown argument $1 (see the top of $0)" ;;
  esac
done
[[ -n "$dir" ]] || die "--dir DIR is required"

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# Starts replica $1 listening on 127.0.0.1:$2 (0: a free port); waits until
# it listens and prints its `replica` line. Records it in DIR/replicas.
start_replica() {
  local k=$1 want=$2 log="$dir/replica-$1.log"
  local args=(--listen "127.0.0.1:$want")
  [[ -n "$catalog" ]] && args+=(--catalog "$catalog")
  [[ -f "$dir/server-args" ]] && mapfile -t saved < "$dir/server-args" && args+=("${saved[@]}")
  : > "$log"  # before the start: the redirection below happens in the background
  setsid "$server" "${args[@]}" > "$log" 2>&1 < /dev/null &
  local pid=$!
  local address=""
  for _ in $(seq 1 1200); do  # loading large volumes takes a while
    address=$(sed -n 's/^ariso-server: listening on \(127\.0\.0\.1:[0-9]*\).*/\1/p' "$log" | head -n 1)
    [[ -n "$address" ]] && break
    kill -0 "$pid" 2>/dev/null || { cat "$log" >&2; die "replica $k did not start (log: $log)"; }
    sleep 0.1
  done
  [[ -n "$address" ]] || die "replica $k did not listen within 120 s (log: $log)"
  touch "$dir/replicas"
  sed -i "/^$k /d" "$dir/replicas"
  echo "$k $address $pid" >> "$dir/replicas"
  echo "replica $address $pid"
}

# Is $1 still the process we started (and not a reused pid)?
ours() {
  local exe
  exe=$(readlink "/proc/$1/exe" 2>/dev/null) || return 1
  [[ "$exe" == "$(readlink -f "$server")" || "$exe" == "$(readlink -f "$(command -v nginx)")" ]]
}

case "$command" in
  up)
    command -v nginx > /dev/null || die "nginx is missing: deploy/install-deps.sh installs it"
    [[ -x "$server" ]] || die "no server binary at $server (build it, or set ARISO_SERVER)"
    [[ "$replicas" =~ ^[0-9]+$ && "$replicas" -ge 1 ]] || die "--replicas wants a positive number"
    [[ -z "$catalog" ]] || catalog=$(readlink -f "$catalog")
    mkdir -p "$dir/tmp"
    dir=$(readlink -f "$dir")
    [[ -s "$dir/replicas" ]] && die "$dir already holds a cluster: cluster.sh down --dir $dir first"
    readlink -f "$server" > "$dir/server"
    printf '%s\n' "${server_args[@]}" > "$dir/server-args"
    [[ ${#server_args[@]} -eq 0 ]] && : > "$dir/server-args"
    echo "$catalog" > "$dir/catalog"
    for k in $(seq 1 "$replicas"); do start_replica "$k" 0; done
    [[ -n "$port" ]] || port=$(free_port)
    # deploy/nginx/ariso.conf with these replicas and this address.
    [[ "$fail_timeout" =~ ^[0-9]+$ && "$fail_timeout" -ge 1 ]] || die "--fail-timeout wants whole seconds >= 1"
    upstreams=$(awk -v t="$fail_timeout" '{printf "%s    server %s max_fails=1 fail_timeout=%ss;", (NR > 1 ? "\\n" : ""), $2, t}' \
      "$dir/replicas")
    [[ "$balance" == hash || "$balance" == round-robin ]] || die "--balance is hash or round-robin"
    sed -e "/# cluster.sh: replicas/d" \
        -e "s|^\(\s*\)listen .*# cluster.sh: listen|\1listen 127.0.0.1:$port http2;|" \
        -e "s|^\(\s*hash \$http_x_ariso_volume consistent;\)|\1\n$upstreams|" \
        "$root/deploy/nginx/ariso.conf" > "$dir/nginx.conf"
    [[ "$balance" == round-robin ]] && sed -i '/hash \$http_x_ariso_volume consistent;/d' "$dir/nginx.conf"
    nginx -p "$dir" -c "$dir/nginx.conf" -e "$dir/error.log" || die "nginx did not start (log: $dir/error.log)"
    up=""
    for _ in $(seq 1 600); do  # up to 30 s on a busy machine
      (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null && up=1 && break
      sleep 0.05
    done
    [[ -n "$up" ]] || die "nginx does not accept connections on 127.0.0.1:$port (log: $dir/error.log)"
    echo "127.0.0.1:$port" > "$dir/balancer"
    echo "balancer 127.0.0.1:$port"
    ;;
  restart)
    [[ -s "$dir/replicas" ]] || die "no cluster in $dir"
    dir=$(readlink -f "$dir")
    line=$(awk -v k="$replica" '$1 == k' "$dir/replicas")
    [[ -n "$line" ]] || die "no replica $replica in $dir/replicas"
    server=$(cat "$dir/server")
    read -r _ address pid <<< "$line"
    ! ours "$pid" || die "replica $replica (pid $pid) is still running"
    catalog=$(cat "$dir/catalog")
    start_replica "$replica" "${address##*:}"
    ;;
  down)
    [[ -d "$dir" ]] || die "no directory $dir"
    [[ -f "$dir/server" ]] && server=$(cat "$dir/server")
    if [[ -f "$dir/nginx.pid" ]]; then
      pid=$(cat "$dir/nginx.pid")
      if ours "$pid"; then
        kill -QUIT "$pid"
        for _ in $(seq 1 100); do kill -0 "$pid" 2> /dev/null || break; sleep 0.05; done
      fi
    fi
    if [[ -f "$dir/replicas" ]]; then
      pids=()
      while read -r _ _ pid; do ours "$pid" && pids+=("$pid"); done < "$dir/replicas"
      [[ ${#pids[@]} -gt 0 ]] && kill -TERM "${pids[@]}" 2> /dev/null || true
      for pid in "${pids[@]}"; do
        for _ in $(seq 1 100); do kill -0 "$pid" 2> /dev/null || break; sleep 0.05; done
        kill -0 "$pid" 2> /dev/null && kill -KILL "$pid" 2> /dev/null || true
      done
      rm -f "$dir/replicas"
    fi
    rm -f "$dir/balancer"
    ;;
  *)
    die "usage: cluster.sh up|restart|down --dir DIR ... (see the top of $0)"
    ;;
esac
