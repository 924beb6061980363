#!/usr/bin/env bash
# Memory admission on the largest volumes: one server holds the 512x512x257
# Marschner-Lobb field, embryo (256^3), the cranium CT (256x256x108) and the
# 4D moving spheres; on each in turn 32 clients send 32 cold queries at once
# (mix explore: random bands, ROIs, isovalues, max boxes). The peak RSS of
# each run (VmHWM, reset before it through /proc/PID/clear_refs) is set
# against the bound of docs/reliability.md: the RSS once the volumes are
# loaded + 1.1 x (cache budget + work budget). Loopback, release build.
#   bench/memory.sh [CACHE_MB WORK_MB]     (default 512 1024)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
server=${ARISO_SERVER:-$root/build/release/server/ariso-server}
bench=$root/build/release/client/ariso-bench
cache_mb=${1:-512}
work_mb=${2:-1024}
shared=${ARISO_SHARED_DIR:-$root/../shared}
tmp=$(mktemp -d)
trap 'kill "$pid" 2> /dev/null || true; rm -rf "$tmp"' EXIT
cat > "$tmp/catalog.toml" << EOF
[[volume]]
id = "ml512"
path = "synth:marschner-lobb:512,512,257"

[[volume]]
id = "embryo"
path = "$shared/data/embryo.nrrd"

[[volume]]
id = "cranium"
path = "$shared/data/ct_head_cranium0051.nrrd"

[[volume]]
id = "moving-spheres"
path = "synth:moving-spheres"
EOF
"$server" --listen 127.0.0.1:0 --catalog "$tmp/catalog.toml" --cache-mb "$cache_mb" --work-mb "$work_mb" --quiet \
  2> "$tmp/server.log" &
pid=$!
for _ in $(seq 600); do
  grep -q "listening on" "$tmp/server.log" && break
  kill -0 "$pid" 2> /dev/null || { cat "$tmp/server.log"; exit 1; }
  sleep 0.1
done
address=$(sed -n 's/^ariso-server: listening on \(127\.0\.0\.1:[0-9]*\).*/\1/p' "$tmp/server.log")
kib() { awk -v k="$1" '$1 == k":" {print $2}' "/proc/$pid/status"; }
start=$(kib VmRSS)
bound=$((start + (cache_mb + work_mb) * 1024 * 11 / 10))
echo "$(nproc) cores; cache budget $cache_mb MiB, work budget $work_mb MiB, --max-inflight default"
echo "RSS once loaded: $((start / 1024)) MiB; bound $((bound / 1024)) MiB"
echo
echo "| volume | band | queries | failed | p50 ms | max ms | peak RSS MiB | within bound |"
echo "|---|---|---|---|---|---|---|---|"
failed_any=0
for run in "ml512 0.3:0.7" "embryo 40:120" "cranium -400:600" "moving-spheres 0.3:0.7"; do
  read -r volume band <<< "$run"
  echo 5 > "/proc/$pid/clear_refs"  # resets VmHWM to the current RSS
  "$bench" --server "$address" load "$volume" --band "$band" --mix explore --concurrency 32 --requests 32 \
    --seed 7 --json "$tmp/r.json" > "$tmp/r.txt" 2>&1 || true
  [ -s "$tmp/r.json" ] || { echo "ariso-bench failed on $volume:"; cat "$tmp/r.txt"; exit 1; }
  peak=$(kib VmHWM)
  within=yes
  [ "$peak" -le "$bound" ] || { within=NO; failed_any=1; }
  python3 -c "import json; d=json.load(open('$tmp/r.json')); l=d['latency_ms']; \
print(f\"| $volume | $band | {d['completed']}/{d['requests']} | {sum(d['errors'].values())} | {l['p50']:.0f} | {l['max']:.0f} | $((peak / 1024)) | $within |\")"
done
exit "$failed_any"
