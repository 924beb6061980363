#!/usr/bin/env bash
# The cost of the guarantee: each case of the band issue with the three move
# rules side by side (docs/adaptive.md, "Move rules"). Per rule: simplices
# kept against full resolution, components and Euler characteristic (the
# full-resolution ones in the first column), non-manifold faces, cracks, and
# for 3D the grid vertices that the surface put on the wrong side of the
# band, farther than a voxel from the full-resolution surface
# (band_sides.h; "-" for 4D), and the conform seconds. Every run is cold.
#
#   bench/move_rules.sh                          # the cases below
#   bench/move_rules.sh 'embryo.nrrd 60.5 --band 55:65 --min-component 1000'
#
# A case is "FILE ISO [extract options]": FILE in ../shared/data (or
# $ARISO_SHARED_DIR/data), ../shared/cases, or synth:...
set -euo pipefail
cd "$(dirname "$0")/.."
ariso=build/release/core/ariso
shared="${ARISO_SHARED_DIR:-../shared}"
[[ -x "$ariso" ]] || { echo "build first: ./dev build" >&2; exit 1; }
cases=("$@")
if [[ ${#cases[@]} -eq 0 ]]; then
  cases=("noisy-sphere-96.nrrd 30 --band 20:40"
         "noisy-sphere-96.nrrd 30 --band 25:35"
         "ct_head_cranium0051.nrrd 300.5 --band 250:350 --min-component 1000"
         "ct_head_cranium0051.nrrd 300.5"
         "ct_head_headsq.nrrd 1150.5 --band 1050:1250 --min-component 1000"
         "embryo.nrrd 60.5 --band 55:65 --min-component 1000"
         "mri4d_asl_mpld.nrrd 615.5 --band 585:645"
         "mri4d_asl_mpld.nrrd 615.5"
         "synth:moving-spheres:48,48,48,24:0.05:9 0.5")
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "| case | full | checked (default) | strict | paper |"
echo "|---|---|---|---|---|"
for c in "${cases[@]}"; do
  read -r file iso rest <<<"$c"
  path=$file
  for dir in "$shared/data" "$shared/cases"; do [[ -f "$dir/$file" ]] && path="$dir/$file"; done
  # shellcheck disable=SC2086
  "$ariso" extract "$path" --iso "$iso" --full --stats "$tmp/full.json" 2>/dev/null
  for rule in checked strict paper; do
    error=(--error)
    [[ $("$ariso" info "$path" --json 2>/dev/null | python3 -c "import json,sys; print(json.load(sys.stdin)['dimension'])") == 4 ]] && error=()
    # shellcheck disable=SC2086
    "$ariso" extract "$path" --iso "$iso" $rest --move-rule "$rule" "${error[@]}" --stats "$tmp/$rule.json" 2>/dev/null
  done
  python3 - "$tmp" "$c" <<'PY'
import json, sys
tmp, case = sys.argv[1:]
d = {n: json.load(open(f"{tmp}/{n}.json")) for n in ("full", "checked", "strict", "paper")}
key = "triangles" if d["full"]["dimension"] == 3 else "tetrahedra"
full = d["full"][key]
def topo(s):
    t = s["topology"]
    return f"{t['components']} / {t['euler']}"
cells = [f"{full:,}, {topo(d['full'])}"]
for rule in ("checked", "strict", "paper"):
    s = d[rule]
    t = s["topology"]
    sides = s.get("band_sides")
    far = f"{sides['wrong_far']} ({sides['max_wrong_distance']:.1f})" if sides else "-"
    cells.append(f"**{100 * s[key] / full:.1f} %**, {topo(s)}, nm {t['nonmanifold_edges']}, cracks {t['boundary_edges']}, "
                 f"far {far}, {s['seconds']['conform']:.2f} s")
print(f"| {case} | " + " | ".join(cells) + " |")
PY
done
