#!/usr/bin/env bash
# The working-memory estimate against the measured peak on the largest
# volumes, through an ariso-server started with its default budgets: the
# 512x512x257 Marschner-Lobb field, and two volumes this script makes from
# the shared scans (bench/make_volumes.py, into build/bench-volumes/, never
# committed): a 112M-voxel CT (the cranium CT upsampled 2x, mirrored along
# z, noise sigma 8) and a 35M-voxel T1 MRI (the T1 MRI resampled to
# 301x370x316, noise sigma 3). Each computation runs alone, after a tiny one
# that makes the server hand its freed memory back; its peak is VmHWM (reset
# through /proc/PID/clear_refs) less VmRSS before it. Prints a Markdown table:
# the estimate the header reports, the peak, their ratio, the seconds.
#   bench/work_estimate.sh            (after ./dev build; needs python3-numpy and python3-scipy)
# Environment: ARISO_SHARED_DIR (default ../shared), VOLUMES (default build/bench-volumes).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$root/build/release
shared=${ARISO_SHARED_DIR:-$root/../shared}
volumes=${VOLUMES:-$root/build/bench-volumes}
ARISO_SHARED_DIR=$shared /usr/bin/python3 "$root/bench/make_volumes.py" "$volumes" ct112 mri35
tmp=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill "$pid" 2> /dev/null; rm -rf "$tmp"' EXIT
cat > "$tmp/catalog.toml" << EOF
[[volume]]
id = "ml512"
path = "synth:marschner-lobb:512,512,257"

[[volume]]
id = "ct112"
path = "$volumes/ct112.nrrd"

[[volume]]
id = "mri35"
path = "$volumes/mri35.nrrd"

[[volume]]
id = "tiny"
path = "synth:sphere:8,8,8"
EOF
# The default budgets (--work-mb 4096); a cache that keeps every stage.
"$bin/server/ariso-server" --listen 127.0.0.1:0 --catalog "$tmp/catalog.toml" --cache-mb 8192 --quiet \
  2> "$tmp/server.log" &
pid=$!
for _ in $(seq 1200); do
  grep -q "listening on" "$tmp/server.log" && break
  kill -0 "$pid" 2> /dev/null || { cat "$tmp/server.log"; exit 1; }
  sleep 0.1
done
address=$(sed -n 's/^ariso-server: listening on \(127\.0\.0\.1:[0-9]*\).*/\1/p' "$tmp/server.log")
client="$bin/client/ariso-client --server $address --timeout 3600"
kib() { awk -v k="$1" '$1 == k":" {print $2}' "/proc/$pid/status"; }
echo "# Working memory: estimate against peak ($(date -u +%F), $(nproc) cores, ariso-server with its default budgets)"
echo
echo "| volume | query | kind | estimate MiB | peak MiB | estimate / peak | seconds |"
echo "|---|---|---|---|---|---|---|"
n=0
row() {  # VOLUME ARGS...
  local volume=$1
  shift
  n=$((n + 1))
  $client extract tiny --full --iso "0.$((1000 + n))" --out "$tmp/t.drc" > /dev/null 2>&1
  local before
  before=$(kib VmRSS)
  echo 5 > "/proc/$pid/clear_refs"
  local start=$SECONDS
  $client extract "$volume" "$@" --out "$tmp/m.drc" --stats "$tmp/h.json" --no-topology > /dev/null 2> "$tmp/err" ||
    { cat "$tmp/err"; return 1; }
  local seconds=$((SECONDS - start)) peak
  peak=$(($(kib VmHWM) - before))
  python3 - "$tmp/h.json" "$volume" "$*" "$peak" "$seconds" << 'PY'
import json, sys
h = json.load(open(sys.argv[1]))
w, peak = h["work"], int(sys.argv[4]) * 1024
print(f"| {sys.argv[2]} | {sys.argv[3]} | {w['kind']} | {w['estimate_bytes'] / 2**20:.0f} | {peak / 2**20:.0f} | "
      f"{w['estimate_bytes'] / max(peak, 1):.2f} | {sys.argv[5]} |")
PY
}
row ml512 --iso 0.5
row ml512 --iso 0.5 --full
row ml512 --iso 0.5 --band 0.45:0.55
row ml512 --iso 0.52 --band 0.45:0.55
row ct112 --iso 300.5
row ct112 --iso 300.5 --full
row ct112 --iso 300.5 --band 250:350
row ct112 --iso 320.5 --band 250:350
row mri35 --iso 70.5
row mri35 --iso 70.5 --full
