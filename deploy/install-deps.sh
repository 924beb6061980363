#!/usr/bin/env bash
# Installs every Debian 12 package ariso needs. Idempotent: packages already
# present are left as they are, and nothing is done when all are there.
#
#   deploy/install-deps.sh             build + test dependencies
#   deploy/install-deps.sh --bench     also VTK and OpenVDB, the references the benchmarks measure
#                                      against and the tests read our files with, and numpy and scipy
#                                      (bench/make_volumes.py, tools/fit_work_costs.py)
#   deploy/install-deps.sh --browser   also Debian's Chromium, for the viewer's browser tests
#
# The web gateway and viewer need Node.js 20 or newer with npm (Debian 12's
# own nodejs is 18): this checks for it and says so when it is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libdraco-dev draco libopenexr-dev libimath-dev python3-imath
  libgtest-dev libgmock-dev libbenchmark-dev libqhull-dev libtbb-dev libcli11-dev
  libtomlplusplus-dev zlib1g-dev libnifti2-dev libniftiio-dev libgdcm-dev libgdcm-tools
  clang-format python3 python3-yaml python3-nibabel python3-pydicom curl nginx time
  nlohmann-json3-dev libblosc-dev libzstd-dev python3-zarr
)
for flag in "$@"; do
  case "$flag" in
    --bench) packages+=(libvtk9-dev python3-vtk9 libopenvdb-dev python3-numpy python3-scipy) ;;
    --browser) packages+=(chromium) ;;
    *) echo "install-deps: unknown flag $flag (--bench, --browser)" >&2; exit 2 ;;
  esac
done

node_major=$(node --version 2>/dev/null | sed -n 's/^v\([0-9]*\).*/\1/p')
if [[ -z "$node_major" || "$node_major" -lt 20 ]] || ! command -v npm >/dev/null; then
  echo "install-deps: the web gateway and viewer need Node.js >= 20 with npm (found: $(node --version 2>/dev/null || echo none))" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[[ $(id -u) -ne 0 ]] && sudo="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
