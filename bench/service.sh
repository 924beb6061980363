#!/usr/bin/env bash
# The service from a client's side: starts ariso-server on embryo and a
# 512x512x257 Marschner-Lobb field, then runs ariso-bench on each:
#   - cold query vs new isovalue in the cached band vs identical query,
#   - the full-resolution mesh (about 1M triangles on embryo) from the mesh cache,
#   - Draco bytes per triangle at 11 and 14 bits,
#   - server RSS against volumes + cache,
#   - a load run: 8 clients, random isovalues in a prepared band,
#   - how soon a cancelled cold query frees its worker, at deadlines 0.3-9 s.
#
#   bench/service.sh            # after ./dev build (or: ./dev bench service)
# Environment: ARISO_SHARED_DIR (default ../shared), REPS (default 3),
# CACHE_MB (default 4096), PORT (default 50071).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release
data="$(cd "${ARISO_SHARED_DIR:-../shared}/data" && pwd)"
reps="${REPS:-3}"
port="${PORT:-50071}"
for b in server/ariso-server client/ariso-bench client/ariso-client; do
  [[ -x "$bin/$b" ]] || { echo "build first: ./dev build" >&2; exit 1; }
done
tmp=$(mktemp -d)
cat > "$tmp/catalog.toml" <<TOML
[[volume]]
id = "embryo"
path = "$data/embryo.nrrd"
isovalue = 60
[[volume]]
id = "ml512"
path = "synth:marschner-lobb:512,512,257"
isovalue = 0.5
TOML
"$bin/server/ariso-server" --catalog "$tmp/catalog.toml" --listen "127.0.0.1:$port" --cache-mb "${CACHE_MB:-4096}" \
  --max-inflight 16 --quiet 2> "$tmp/server.log" &
server=$!
trap 'kill $server 2>/dev/null; wait $server 2>/dev/null; rm -rf "$tmp"' EXIT
for _ in $(seq 300); do
  "$bin/client/ariso-client" --server "127.0.0.1:$port" --timeout 1 list >/dev/null 2>&1 && break
  kill -0 $server 2>/dev/null || { cat "$tmp/server.log"; exit 1; }
  sleep 0.2
done
cat "$tmp/server.log"
echo
bench="$bin/client/ariso-bench --server 127.0.0.1:$port"
echo "# ariso-server from the client side ($(date -u +%F), $(nproc) cores)"
echo
$bench caches embryo --iso 60 --iso2 62 --band 55:65 --reps "$reps"
$bench caches ml512 --iso 0.5 --iso2 0.52 --band 0.45:0.55 --reps "$reps"
$bench load embryo --band 55:65 --concurrency 8 --requests 200
$bench cancel embryo --iso 60 --band 55:65
$bench cancel ml512 --iso 0.5 --band 0.45:0.55
