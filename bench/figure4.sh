#!/usr/bin/env bash
# The paper's Figure 4 on our data: per volume and isovalue, triangles at full
# resolution, adaptive without band, adaptive with a band (and cleanup), the
# geometric error of the no-band surface, stage times and peak memory.
# Every run is cold (a fresh process: nothing cached).
#
#   bench/figure4.sh                      # the default cases below
#   bench/figure4.sh ct_head_headsq.nrrd:1150:100 neghip.nrrd:64:4
#
# A case is FILE:ISOVALUE:HALF_WIDTH (the band is ISO-W:ISO+W) read from
# ../shared/data (or $ARISO_SHARED_DIR/data). Cleanup size: $CLEANUP
# (default 1000, the paper's), max box: $MAX_BOX (default 8).
set -euo pipefail
cd "$(dirname "$0")/.."
ariso=build/release/core/ariso
data="${ARISO_SHARED_DIR:-../shared}/data"
cleanup="${CLEANUP:-1000}"
max_box="${MAX_BOX:-8}"
[[ -x "$ariso" ]] || { echo "build first: ./dev build" >&2; exit 1; }
cases=("$@")
if [[ ${#cases[@]} -eq 0 ]]; then
  cases=(ct_head_headsq.nrrd:1150:100 ct_head_headsq.nrrd:500:50 neghip.nrrd:64:4 carotid.nrrd:200:10
         ironprot.nrrd:64:4 hydrogen.nrrd:0.05:0.005 embryo.nrrd:60:5 walnut_ct.nrrd:4000:200
         fmri4d_nibabel_example4d.nrrd:250:10)
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run() {  # run NAME ARGS...: stats to $tmp/NAME.json, peak RSS (KB) to $tmp/NAME.rss
  local name=$1; shift
  /usr/bin/time -f "%M" -o "$tmp/$name.rss" "$ariso" extract "$@" --max-box "$max_box" --stats "$tmp/$name.json" 2>/dev/null
}

echo "| volume | iso | full | adaptive, no band | % | band (±w), cleanup $cleanup | % | error mean / p99 / max (voxels) | seconds cleanup+flags / partition / conform / extract (no band) | full s | peak MB (adaptive) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
  IFS=: read -r file iso w <<<"$c"
  lo=$(python3 -c "print($iso - $w)"); hi=$(python3 -c "print($iso + $w)")
  run full "$data/$file" --iso "$iso" --full
  error=(--error)
  [[ $file == *4d* ]] && error=()  # --error measures 3D surfaces only
  run adaptive "$data/$file" --iso "$iso" "${error[@]}"
  run band "$data/$file" --iso "$iso" --band "$lo:$hi" --min-component "$cleanup"
  python3 - "$tmp" "$file" "$iso" "$w" <<'PY'
import json, sys
tmp, file, iso, w = sys.argv[1:]
d = {n: json.load(open(f"{tmp}/{n}.json")) for n in ("full", "adaptive", "band")}
rss = {n: int(open(f"{tmp}/{n}.rss").read().split()[-1]) // 1024 for n in ("full", "adaptive", "band")}
key = "triangles" if d["full"]["dimension"] == 3 else "tetrahedra"
f, a, b = (d[n][key] for n in ("full", "adaptive", "band"))
s = d["adaptive"]["seconds"]
e = d["adaptive"].get("error", {}).get("reference_to_mesh")
err = f"{e['mean']:.3f} / {e['p99']:.2f} / {e['max']:.2f}" if e else "(4D)"
print(f"| {file} | {iso} | {f:,} | {a:,} | {100*a/f:.1f} | {b:,} (±{w}) | {100*b/f:.1f} | {err} | "
      f"{s['cleanup']+s['flags']:.3f} / {s['partition']:.3f} / {s['conform']:.2f} / {s['extract']:.3f} | "
      f"{d['full']['seconds']['extract']:.3f} | {rss['adaptive']} |")
PY
done
