#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The lint gate, run by deploy/run-tests.sh before the tests (and on its own:
# deploy/lint.sh). Fails on the first kind of finding, naming the files:
#   1. formatting: every C and C++ source as .clang-format says (clang-format);
#   2. the Python scripts and tests: pyflakes (unused imports and names,
#      undefined names, f-strings without fields);
#   3. clang-tidy on common/ with the checks of .clang-tidy, warnings as
#      errors (needs a configured build: compile_commands.json);
#   0. before those: every source file names its license (an SPDX line in
#      its first three lines: LICENSE, Apache-2.0).
# Compiler warnings are errors in the build itself (SHOAL_WERROR=ON, set by
# deploy/build.sh for the tests).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SHOAL_BUILD_DIR:-$here/build}"
cd "$here"

# The files under version control (or, outside a git checkout of this tree,
# on disk, leaving out build folders).
files() {
  if [ "$(git -C "$here" rev-parse --show-toplevel 2>/dev/null)" = "$here" ]; then
    git -C "$here" ls-files -- "$@"
  else
    local p
    for p in "$@"; do
      find . \( -name 'build*' -o -name .git \) -prune -o -path "./$p" -type f -print
    done | sed 's|^\./||'
  fi
}
# Exits naming what is missing when a list came out empty (the tools would
# read standard input instead).
need() {
  if [ "$2" -eq 0 ]; then
    echo "lint: no $1 found under $here" >&2
    exit 1
  fi
}

mapfile -t sources < <(files '*.cpp' '*.hpp' '*.c' '*.h' '*.in' '*.idl' '*.py' '*.sh' '*.mjs' \
                             '*.js' '*.css' '*.html' '*.cmake' '*CMakeLists.txt' '*.service' \
                             '*Dockerfile')
need "source files" "${#sources[@]}"
echo "lint: license lines in ${#sources[@]} files"
unlicensed=()
for f in "${sources[@]}"; do
  head -n 3 -- "$f" | grep -q 'SPDX-License-Identifier: Apache-2.0' || unlicensed+=("$f")
done
if [ ${#unlicensed[@]} -gt 0 ]; then
  printf 'lint: no SPDX-License-Identifier line in the first 3 lines: %s\n' "${unlicensed[@]}" >&2
  exit 1
fi

mapfile -t cxx < <(files '*.cpp' '*.hpp' '*.c' '*.h')
need "C or C++ sources" "${#cxx[@]}"
echo "lint: clang-format on ${#cxx[@]} files"
format_log="$(mktemp)"
if ! clang-format --dry-run --Werror "${cxx[@]}" 2>"$format_log"; then
  if grep -q '^[^:]*:[0-9]*:[0-9]*: error' "$format_log"; then
    grep -o '^[^:]*:[0-9]*:[0-9]*: error' "$format_log" | cut -d: -f1 | sort -u |
      sed 's/^/lint: not formatted: /' >&2
  else
    cat "$format_log" >&2  # clang-format itself failed: say why
  fi
  rm -f "$format_log"
  echo "lint: run clang-format -i on those files" >&2
  exit 1
fi
rm -f "$format_log"

mapfile -t py < <(files '*.py')
need "Python files" "${#py[@]}"
echo "lint: pyflakes on ${#py[@]} files"
pyflakes3 "${py[@]}"

if [ ! -f "$build/compile_commands.json" ]; then
  echo "lint: $build/compile_commands.json is missing: configure the build first (deploy/build.sh)" >&2
  exit 1
fi
mapfile -t tidy < <(files 'common/*.cpp')
need "sources in common/" "${#tidy[@]}"
echo "lint: clang-tidy on ${#tidy[@]} files of common/"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
printf '%s\n' "${tidy[@]}" |
  xargs -P "$(nproc)" -n 4 clang-tidy -p "$build" --quiet --warnings-as-errors='*' >"$log" 2>&1 ||
  status=$?
grep -v -e '^[0-9]* warnings\? generated\.$' -e '^Suppressed [0-9]* warnings' \
        -e '^Use -header-filter=' -e '^[0-9]* warnings\? treated as errors$' "$log" >&2 || true
if [ "$status" -ne 0 ]; then
  echo "lint: clang-tidy found the problems above" >&2
  exit 1
fi
echo "lint: clean"
