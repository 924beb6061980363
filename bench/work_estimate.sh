#!/usr/bin/env bash
# The working-memory estimate against the measured peak on the largest
# volumes, through an ariso-server with its default work budget: the
# 512x512x257 Marschner-Lobb field, and two volumes this script makes from
# the shared scans (bench/make_volumes.py, into build/bench-volumes/, never
# committed): a 112M-voxel CT (the cranium CT upsampled 2x, mirrored along
# z, noise sigma 8) and a 35M-voxel T1 MRI (the T1 MRI resampled to
# 301x370x316, noise sigma 3). Each computation runs alone and is measured
# as tools/fit_work_costs.py measures them (its peak: VmHWM above VmRSS before
# it). Prints a Markdown table: the estimate the header reports, the peak,
# their ratio, the seconds.
#   bench/work_estimate.sh            (after ./dev build; needs python3-numpy and python3-scipy)
# Environment: ARISO_SHARED_DIR (default ../shared), VOLUMES (default build/bench-volumes).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
shared=${ARISO_SHARED_DIR:-$root/../shared}
volumes=${VOLUMES:-$root/build/bench-volumes}
ARISO_SHARED_DIR=$shared /usr/bin/python3 "$root/bench/make_volumes.py" "$volumes" ct112 mri35
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/volumes.txt" << EOF2
ml512 synth:marschner-lobb:512,512,257
ct112 $volumes/ct112.nrrd
mri35 $volumes/mri35.nrrd
EOF2
cat > "$tmp/cases.txt" << 'EOF2'
cold ml512 --iso 0.5
full ml512 --iso 0.5 --full
band ml512 --iso 0.5 --band 0.45:0.55
in-band ml512 --iso 0.52 --band 0.45:0.55
cold ct112 --iso 300.5
full ct112 --iso 300.5 --full
band ct112 --iso 300.5 --band 250:350
in-band ct112 --iso 320.5 --band 250:350
cold mri35 --iso 70.5
full mri35 --iso 70.5 --full
EOF2
# The default work budget (--work-mb 4096); a cache that keeps every stage.
ARISO_SHARED_DIR=$shared /usr/bin/python3 "$root/tools/fit_work_costs.py" measure "$tmp/cases.txt" "$tmp/out.jsonl" \
  --volumes "$tmp/volumes.txt" --server-args "--cache-mb 8192" 2> "$tmp/log" || { cat "$tmp/log"; exit 1; }
echo "# Working memory: estimate against peak ($(date -u +%F), $(nproc) cores, ariso-server with its default work budget)"
echo
python3 - "$tmp/out.jsonl" << 'PY'
import json, sys
print("| volume | query | kind | estimate MiB | peak MiB | estimate / peak | seconds |")
print("|---|---|---|---|---|---|---|")
for line in open(sys.argv[1]):
    r = json.loads(line)
    print(f"| {r['volume']} | {' '.join(r['args'])} | {r['kind']} | {r['estimate'] / 2**20:.0f} | "
          f"{r['peak'] / 2**20:.0f} | {r['estimate'] / max(r['peak'], 1):.2f} | {r['seconds']:.1f} |")
PY
