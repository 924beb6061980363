#!/usr/bin/env bash
# Throughput and latency against concurrency (1, 4, 16, 64), for the
# `repeat` and `explore` mixes, on one replica and on 3 behind nginx with
# consistent hashing; then hashing against round robin on 3 replicas (cache
# hit rates and p99) with 4 volumes. Loopback, release build, one run.
#   bench/scale.sh [SECONDS_PER_POINT]     (default 10)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bench=$root/build/release/client/ariso-bench
seconds=${1:-10}
tmp=$(mktemp -d)
trap '"$root/deploy/cluster.sh" down --dir "$tmp/c" > /dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
shared=${ARISO_SHARED_DIR:-$root/../shared}
for i in 0 1 2 3; do
  printf '[[volume]]\nid = "head%d"\npath = "%s/data/ct_head_headsq.nrrd"\nisovalue = 1000\n\n' "$i" "$shared"
done > "$tmp/catalog.toml"

# One load run: prints "p50 p99 throughput hit(flags) hit(mesh) failed".
load() {  # ADDRESS VOLUME MIX CONCURRENCY
  "$bench" --server "$1" load "$2" --band 600:1400 --mix "$3" --concurrency "$4" --duration "$seconds" \
    --json "$tmp/r.json" > /dev/null || true
  python3 -c "import json; f=lambda v: '-' if v is None else f'{v:.2f}'; d=json.load(open('$tmp/r.json')); l=d['latency_ms']; \
print(f\"| {l['p50']:.1f} | {l['p99']:.1f} | {d['throughput_rps']:.1f} | {f(d['cache']['partition'])} | {f(d['cache']['mesh'])} | {sum(d['errors'].values())} |\")"
}

echo "ct_head_headsq (64x64x93), band [600, 1400], $seconds s per point, $(nproc) cores"
echo
echo "| setup | mix | clients | p50 ms | p99 ms | queries/s | partition hits | mesh hits | failed |"
echo "|---|---|---|---|---|---|---|---|---|"
for replicas in 1 3; do
  out=$("$root/deploy/cluster.sh" up --replicas "$replicas" --catalog "$tmp/catalog.toml" --dir "$tmp/c" -- --quiet)
  balancer=$(awk '$1 == "balancer" {print $2}' <<< "$out")
  for mix in repeat explore; do
    for c in 1 4 16 64; do
      echo "| $replicas behind nginx | $mix | $c $(load "$balancer" head0 "$mix" "$c")"
    done
  done
  "$root/deploy/cluster.sh" down --dir "$tmp/c" > /dev/null
done

echo
echo "Routing, 3 replicas, 4 volumes at once (16 clients each, mix sweep):"
echo
echo "| routing | volume | p50 ms | p99 ms | queries/s | partition hits | mesh hits | failed |"
echo "|---|---|---|---|---|---|---|---|"
for balance in hash round-robin; do
  out=$("$root/deploy/cluster.sh" up --replicas 3 --catalog "$tmp/catalog.toml" --dir "$tmp/c" --balance "$balance" -- --quiet)
  balancer=$(awk '$1 == "balancer" {print $2}' <<< "$out")
  pids=()
  for i in 0 1 2 3; do
    ( "$bench" --server "$balancer" load "head$i" --band 600:1400 --mix sweep --concurrency 16 --duration "$seconds" \
        --json "$tmp/v$i.json" > /dev/null || true ) &
    pids+=($!)
  done
  wait "${pids[@]}"
  for i in 0 1 2 3; do
    python3 -c "import json; f=lambda v: '-' if v is None else f'{v:.2f}'; d=json.load(open('$tmp/v$i.json')); l=d['latency_ms']; \
print(f\"| $balance | head$i | {l['p50']:.1f} | {l['p99']:.1f} | {d['throughput_rps']:.1f} | {f(d['cache']['partition'])} | {f(d['cache']['mesh'])} | {sum(d['errors'].values())} |\")"
  done
  "$root/deploy/cluster.sh" down --dir "$tmp/c" > /dev/null
done
