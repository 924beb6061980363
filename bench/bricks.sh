#!/usr/bin/env bash
# Bricked extraction against unbricked, one process per row (docs/bricks.md):
# per case and brick size the triangles (tetrahedra in 4D) and their ratio to
# the unbricked count, the topology (components, Euler characteristic,
# cracks), the bricks and the skipped ones, the stage seconds and the wall
# seconds, and the peak RSS (/usr/bin/time's maximum resident set); the
# unbricked row (brick 0) comes first, in the same run.
#
#   bench/bricks.sh                                   # the cases below, bricks 32..512
#   BRICKS="64 256" bench/bricks.sh 'embryo.nrrd 60.5'
#
# A case is "FILE ISO [extract options]": FILE in ../shared/data (or
# $ARISO_SHARED_DIR/data), build/bench-volumes (bench/make_volumes.py and
# bench/make_big_zarr.py make them there) or synth:....
set -euo pipefail
cd "$(dirname "$0")/.."
ariso=${ARISO:-build/release/core/ariso}
shared="${ARISO_SHARED_DIR:-../shared}"
[[ -x "$ariso" ]] || { echo "build first: ./dev build" >&2; exit 1; }
bricks=${BRICKS:-32 64 128 256 512}
cases=("$@")
if [[ ${#cases[@]} -eq 0 ]]; then
  cases=("embryo.nrrd 60.5"
         "ct_head_cranium0051.nrrd 300.5"
         "mri_t1_chris.nrrd 55.5"
         "walnut_ct.nrrd 4000"
         "ironprot.nrrd 64"
         "synth:marschner-lobb:512,512,257 0.5"
         "mri4d_asl_mpld.nrrd 615.5")
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-40s %6s %10s %7s %6s %6s %6s %8s %8s %8s %8s\n' case brick triangles ratio comps euler cracks bricks skipped wall_s peak_MB
for c in "${cases[@]}"; do
  read -r file iso opts <<<"$c"
  path=$file
  [[ $file == synth:* || -e $path ]] || path="$shared/data/$file"
  [[ $file == synth:* || -e $path ]] || path="build/bench-volumes/$file"
  base=""
  for b in 0 $bricks; do
    # shellcheck disable=SC2086
    /usr/bin/time -f "%e %M" -o "$tmp/time" "$ariso" extract "$path" --iso "$iso" $opts --brick "$b" \
      --stats "$tmp/s.json" 2>/dev/null >/dev/null
    read -r wall kb <"$tmp/time"
    base=$(/usr/bin/python3 - "$tmp/s.json" "$base" "$file $opts" "$b" "$wall" "$kb" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
base, name, brick, wall, kb = sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]), int(sys.argv[6])
n = s["tetrahedra"] if s["dimension"] == 4 else s["triangles"]
t = s.get("topology", {})
b = s.get("bricks") or {"bricks": 1, "skipped": 0}
ratio = n / int(base) if base else 1.0
print(f"{name:40s} {brick:>6s} {n:10d} {ratio:7.3f} {t.get('components', 0):6d} {t.get('euler', 0):6d} "
      f"{t.get('boundary_edges', 0):6d} {b['bricks']:8d} {b['skipped']:8d} {wall:8.2f} {kb / 1024:8.0f}",
      file=sys.stderr)
print(base or n)
EOF
    )
  done
done
