#!/usr/bin/env bash
# Memory and time of bricked runs that write the mesh brick by brick (no
# --stats: docs/bricks.md, "Writing the mesh brick by brick"), against the
# same volume read whole (--brick 0) where WHOLE=1, one process per row:
# simplices, wall seconds and peak RSS (/usr/bin/time's maximum resident set).
#
#   bench/make_big_zarr.py build/bench-volumes spheres2g spheres4d
#   WHOLE=1 bench/bricks_memory.sh 'spheres2g.zarr 127.5 .ply'
#   bench/bricks_memory.sh 'spheres4d.zarr 127.5 .tet'      # about 20 minutes, 6 GB of spool
#   BRICK=64 WHOLE=1 bench/bricks_memory.sh 'small.zarr 127.5 .ply'
#
# A case is "STORE ISO EXT [extract options]", STORE in build/bench-volumes;
# BRICK sets --brick for the bricked run (default: the store's default).
# The output and its spool go to $TMPDIR.
set -euo pipefail
cd "$(dirname "$0")/.."
ariso=${ARISO:-build/release/core/ariso}
[[ -x "$ariso" ]] || { echo "build first: ./dev build" >&2; exit 1; }
cases=("$@")
[[ ${#cases[@]} -gt 0 ]] || cases=("spheres2g.zarr 127.5 .ply")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-36s %-16s %12s %9s %9s\n' case run simplices wall_s peak_MB
for c in "${cases[@]}"; do
  read -r store iso ext opts <<<"$c"
  path=build/bench-volumes/$store
  [[ -e $path ]] || { echo "$path: make it with bench/make_big_zarr.py build/bench-volumes" >&2; exit 1; }
  runs=("bricks:${BRICK:+--brick $BRICK}")
  [[ ${WHOLE:-0} == 1 ]] && runs+=("whole:--brick 0")
  for r in "${runs[@]}"; do
    name=${r%%:*}
    # shellcheck disable=SC2086
    /usr/bin/time -f "%e %M" -o "$tmp/time" "$ariso" extract "$path" --iso "$iso" $opts ${r#*:} \
      --out "$tmp/mesh$ext" 2>"$tmp/err" >/dev/null
    read -r wall kb <"$tmp/time"
    simplices=$(sed -nE 's/.* vertices, ([0-9]+) (triangles|tetrahedra).*/\1/p' "$tmp/err" | tail -1)
    printf '%-36s %-16s %12s %9.2f %9.0f\n' "$store $iso $opts" "$name" "$simplices" "$wall" "$((kb / 1024))"
    rm -f "$tmp/mesh$ext"
  done
done
