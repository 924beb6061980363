#!/usr/bin/env bash
# Cold adaptive extraction, one process per row (docs/adaptive.md, "Cold
# adaptive, 2026-12-23"): per case the checked rule (the default) and the
# paper's rule, and full resolution, with triangles (tetrahedra in 4D), the
# stage sum and its conform part, the rounds of Conform (full / local, the
# seconds of each kind), the peak RSS (/usr/bin/time's maximum resident set)
# and the working memory in bytes per voxel, two ways:
#  - "beyond volume and mesh": the peak less that of the same process with
#    the volume and no surface (full resolution at an isovalue above every
#    sample: the program, its libraries and the volume) and less the mesh
#    it returns (4D bytes per vertex and per simplex, mesh.h);
#  - "beyond full res.": the peak less that of the same process at full
#    resolution, which holds the volume and a larger mesh, and works on it:
#    a lower bound.
# OpenVDB and Flying Edges + decimation are in bench/adaptive_comparison.cc's
# rows.
#
#   bench/cold_adaptive.sh                        # the cases below
#   bench/cold_adaptive.sh 'embryo.nrrd 60.5 --band 55:65'
#
# A case is "FILE ISO [extract options]": FILE in ../shared/data (or
# $ARISO_SHARED_DIR/data), build/bench-volumes (bench/make_volumes.py makes
# mri35 and ct112 there when the default cases run), or synth:....
set -euo pipefail
cd "$(dirname "$0")/.."
ariso=${ARISO:-build/release/core/ariso}
shared="${ARISO_SHARED_DIR:-../shared}"
[[ -x "$ariso" ]] || { echo "build first: ./dev build" >&2; exit 1; }
cases=("$@")
if [[ ${#cases[@]} -eq 0 ]]; then
  cases=("embryo.nrrd 60.5"
         "embryo.nrrd 60.5 --band 55:65"
         "mri_t1_chris.nrrd 55.5"
         "mri_t1_chris.nrrd 55.5 --band 45:65"
         "ct_head_cranium0051.nrrd 300.5"
         "ct_head_cranium0051.nrrd 300.5 --band 250:350"
         "synth:marschner-lobb:512,512,257 0.5"
         "synth:marschner-lobb:512,512,257 0.5 --band 0.45:0.55"
         "mri4d_asl_mpld.nrrd 615.5")
  # The issue's 35M-voxel MRI and 112M-voxel CT, made from the shared scans
  # (kept in build/bench-volumes, never committed).
  ARISO_SHARED_DIR=$shared /usr/bin/python3 bench/make_volumes.py build/bench-volumes ct112 mri35
  cases+=("mri35.nrrd 70.5" "ct112.nrrd 300.5")
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Runs one extraction; prints "peak_kB" and leaves the stats in $tmp/s.json.
run() {
  /usr/bin/time -f "%M" -o "$tmp/time" "$ariso" extract "$@" --threads 2 --stats "$tmp/s.json" > /dev/null 2> "$tmp/err" ||
    { cat "$tmp/err" >&2; return 1; }
  cat "$tmp/time"
}

echo "| case | rule | simplices | % of full | stage sum s | conform s | rounds full / local (s) | peak RSS MB | B/voxel beyond volume and mesh | B/voxel beyond full res. |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
  read -r file iso rest <<<"$c"
  path=$file
  for dir in "$shared/data" build/bench-volumes; do [[ -f "$dir/$file" ]] && path="$dir/$file"; done
  # shellcheck disable=SC2086
  full_kb=$(run "$path" --iso "$iso" --full)
  full=$(/usr/bin/python3 -c "import json; s=json.load(open('$tmp/s.json')); print(s['triangles'] or s['tetrahedra'])")
  empty_kb=$(run "$path" --iso 1e30 --full)
  for rule in checked paper; do
    # shellcheck disable=SC2086
    kb=$(run "$path" --iso "$iso" $rest --move-rule "$rule")
    /usr/bin/python3 - "$tmp/s.json" "$c" "$rule" "$kb" "$full_kb" "$full" "$empty_kb" << 'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
case, rule, kb, full_kb, full = sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
empty_kb = int(sys.argv[7])
n = s["triangles"] or s["tetrahedra"]
sec = s["seconds"]
stages = sum(sec.get(k, 0) for k in ("cleanup", "flags", "partition", "conform", "edges", "extract"))
voxels = 1
for d in s["grid"]:
    voxels *= d
mesh = 4 * s["dimension"] * (s["vertices"] + n)  # float coordinates, uint32 corners
rounds = s.get("conform_rounds", [])
full_r = [r for r in rounds if r["full"]]
local_r = [r for r in rounds if not r["full"]]
print(f"| {case} | {rule} | {n:,} | {100 * n / max(full, 1):.1f} | {stages:.2f} | {sec.get('conform', 0):.2f} | "
      f"{len(full_r)} / {len(local_r)} ({sum(r['seconds'] for r in full_r):.2f} / {sum(r['seconds'] for r in local_r):.2f}) | "
      f"{kb / 1024:.0f} | {max(kb * 1024 - empty_kb * 1024 - mesh, 0) / voxels:.1f} | "
      f"{max(kb - full_kb, 0) * 1024 / voxels:.1f} |")
EOF
  done
done
