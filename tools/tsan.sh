#!/usr/bin/env bash
# ThreadSanitizer on the caches, admission and the engine under real
# concurrency (docs/reliability.md): builds Debian's own oneTBB source (the
# version of the installed libtbb-dev, from deb.debian.org, checked against
# its .dsc's SHA-256) with -fsanitize=thread into build/tsan-tbb, then the
# tsan preset, then runs `ctest --preset tsan`, whose tests load that TBB
# (LD_LIBRARY_PATH). Debian's TBB is built without TSan: its joins would be
# invisible and every parallel stage would report races on our memory.
#
#   tools/tsan.sh          about 1 min for TBB, 3-10 for the build, 1-2 for the tests
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/tsan-tbb
lib=$out/lib
if [[ ! -f $lib/libtbb.so.12 ]]; then
  version=$(dpkg-query -W -f='${Version}' libtbb-dev)
  pool=http://deb.debian.org/debian/pool/main/o/onetbb
  mkdir -p "$out/src"
  dsc=$(curl -fsS "$pool/onetbb_${version}.dsc")
  # The .orig tarball's line of the Checksums-Sha256 section: "SHA256 SIZE NAME".
  read -r sha _ tarball < <(sed -n '/^Checksums-Sha256:/,/^[A-Z]/p' <<<"$dsc" | grep -E ' onetbb_[^ ]*\.orig\.tar\.[a-z]+$')
  curl -fsS -o "$out/src/$tarball" "$pool/$tarball"
  echo "$sha  $out/src/$tarball" | sha256sum -c --quiet
  rm -rf "$out/src/tree" && mkdir "$out/src/tree"
  tar -xf "$out/src/$tarball" -C "$out/src/tree" --strip-components=1
  cmake -S "$out/src/tree" -B "$out/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTBB_SANITIZE=thread \
    -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF >/dev/null
  cmake --build "$out/build" -j "$(nproc)"
  mkdir -p "$lib"
  cp -P "$out"/build/*_relwithdebinfo/libtbb.so* "$lib/"
fi
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$(nproc)"
ctest --preset tsan
