#!/usr/bin/env bash
# ThreadSanitizer on the server end to end, the caches, admission and the
# engine (docs/reliability.md). Debian's TBB, abseil, protobuf and gRPC are
# built without TSan: their atomics, futexes and locks would be invisible,
# and every hand-over through them would be reported as a race. So this
# builds, once, Debian's own source packages of the installed versions
# (from deb.debian.org, each tarball checked against its .dsc's SHA-256)
# with -fsanitize=thread into build/tsan-deps/prefix, then the tsan preset
# against them (CMAKE_PREFIX_PATH), then runs `ctest --preset tsan`.
#
#   tools/tsan.sh     the first time about 35 min on 2 cores (gRPC is 25 of
#                     them), then a build of the tests and ~10 min of tests
set -euo pipefail
cd "$(dirname "$0")/.."
deps=$PWD/build/tsan-deps
prefix=$deps/prefix
flags="-fsanitize=thread -O1 -g1 -fno-omit-frame-pointer"
mkdir -p "$deps"

# Unpacks the Debian source of the installed binary package $1 into
# $deps/src-$2 (the source package's name) and prints that folder.
debian_source() {
  local package=$1 source=$2
  local version dsc sha tarball
  version=$(dpkg-query -W -f='${source:Version}' "$package")
  local pool="http://deb.debian.org/debian/pool/main/${source:0:1}/$source"
  dsc=$(curl -fsS "$pool/${source}_${version}.dsc")
  # The .orig tarball's line of the Checksums-Sha256 section: "SHA256 SIZE NAME".
  read -r sha _ tarball < <(sed -n '/^Checksums-Sha256:/,/^[A-Z]/p' <<<"$dsc" | grep -E " ${source}_[^ ]*\.orig\.tar\.[a-z]+$")
  curl -fsS -o "$deps/$tarball" "$pool/$tarball"
  echo "$sha  $deps/$tarball" | sha256sum -c --quiet >&2
  rm -rf "$deps/src-$source" && mkdir "$deps/src-$source"
  tar -xf "$deps/$tarball" -C "$deps/src-$source" --strip-components=1
  echo "$deps/src-$source"
}

# Builds and installs into $prefix with TSan: NAME PACKAGE SOURCE [CMAKE ARGS...]
build_dep() {
  local name=$1 package=$2 source=$3
  shift 3
  [[ -f $prefix/.$name-built ]] && return
  echo "== $name: Debian's source of $package, with ThreadSanitizer" >&2
  local src
  src=$(debian_source "$package" "$source")
  # gRPC's CMake downloads the opencensus protos unless the folder exists;
  # its sources are pre-generated and do not need them.
  [[ $name == grpc ]] && mkdir -p "$src/third_party/opencensus-proto/src"
  cmake -S "$src" -B "$deps/build-$name" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
    -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib -DCMAKE_PREFIX_PATH="$prefix" "$@" >/dev/null
  cmake --build "$deps/build-$name" -j "$(nproc)"
  cmake --install "$deps/build-$name" >/dev/null
  touch "$prefix/.$name-built"
}

build_dep tbb libtbb-dev onetbb -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF
build_dep abseil libabsl-dev abseil -DCMAKE_CXX_STANDARD=17 -DABSL_PROPAGATE_CXX_STD=ON -DBUILD_SHARED_LIBS=ON \
  -DBUILD_TESTING=OFF
build_dep protobuf libprotobuf-dev protobuf -Dprotobuf_BUILD_TESTS=OFF -Dprotobuf_BUILD_SHARED_LIBS=ON
build_dep grpc libgrpc++-dev grpc -DCMAKE_CXX_STANDARD=17 -DBUILD_SHARED_LIBS=ON -DgRPC_INSTALL=ON \
  -DgRPC_BUILD_TESTS=OFF -DgRPC_ABSL_PROVIDER=package -DgRPC_PROTOBUF_PROVIDER=package \
  -DgRPC_CARES_PROVIDER=package -DgRPC_RE2_PROVIDER=package -DgRPC_SSL_PROVIDER=package \
  -DgRPC_ZLIB_PROVIDER=package -DgRPC_BUILD_CSHARP_EXT=OFF -DgRPC_BUILD_GRPC_CSHARP_PLUGIN=OFF \
  -DgRPC_BUILD_GRPC_NODE_PLUGIN=OFF -DgRPC_BUILD_GRPC_OBJECTIVE_C_PLUGIN=OFF -DgRPC_BUILD_GRPC_PHP_PLUGIN=OFF \
  -DgRPC_BUILD_GRPC_PYTHON_PLUGIN=OFF -DgRPC_BUILD_GRPC_RUBY_PLUGIN=OFF

# --fresh: a build/tsan configured against the system's libraries would
# keep them in its cache.
cmake --preset tsan --fresh >/dev/null
cmake --build --preset tsan -j "$(nproc)"
ctest --preset tsan
