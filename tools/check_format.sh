#!/usr/bin/env bash
# Fails when a C++ source of the project is not as clang-format (Debian 12's
# clang-format 14, with .clang-format) writes it; prints the files and how
# to fix them.
#
#   tools/check_format.sh [SOURCE_DIR]      check
#   tools/check_format.sh --fix [SOURCE_DIR] reformat in place
set -euo pipefail
fix=0
if [[ "${1:-}" == "--fix" ]]; then fix=1; shift; fi
cd "${1:-$(dirname "$0")/..}"
command -v clang-format >/dev/null || { echo "clang-format is missing: deploy/install-deps.sh installs it"; exit 1; }
version=$(clang-format --version | sed -n 's/.*version \([0-9]*\)\..*/\1/p')
if [[ "$version" != 14 ]]; then
  echo "the format is defined by Debian 12's clang-format 14; this is clang-format $version"
  exit 1
fi
mapfile -t files < <(find core server client proto tests bench fuzz -name build -prune -o \( -name '*.h' -o -name '*.cc' \) -print | sort)
if [[ $fix == 1 ]]; then
  clang-format -i "${files[@]}"
  exit 0
fi
# One run over every file; each unformatted place is reported as FILE:LINE:COL: error: ...
mapfile -t bad < <(clang-format --dry-run -Werror "${files[@]}" 2>&1 | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error:.*/\1/p' | sort -u)
if [[ ${#bad[@]} -ne 0 ]]; then
  printf 'not clang-formatted: %s\n' "${bad[@]}"
  echo "${#bad[@]} file(s); tools/check_format.sh --fix reformats them"
  exit 1
fi
echo "format: ${#files[@]} files as clang-format writes them"
