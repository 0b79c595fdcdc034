#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Fuzzes the scenario loader with libFuzzer (clang; AddressSanitizer and
# UndefinedBehaviorSanitizer on every target) for a bounded time.
#   deploy/fuzz.sh [SECONDS]     default 60; 0 runs until Ctrl-C
# Builds into build-fuzz/ (or $SHOAL_FUZZ_BUILD_DIR), seeds the corpus with
# the shipped scenarios and tests/fuzz/seeds, and keeps what it finds:
# build-fuzz/corpus grows with every new path, and an input that crashes,
# trips a sanitizer, lets another exception than ScenarioError escape or runs
# longer than 10 s is written to build-fuzz/artifacts/ (exit status non-zero).
# Reproduce one with: build-fuzz/tests/fuzz/scenario_fuzz build-fuzz/artifacts/<file>
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]]; then
  echo "fuzz: SECONDS must be a whole number, not '$seconds'" >&2
  exit 2
fi
for tool in clang clang++; do
  if ! command -v "$tool" >/dev/null; then
    echo "fuzz: $tool not found (deploy/setup.sh --test installs clang)" >&2
    exit 1
  fi
done
build="${SHOAL_FUZZ_BUILD_DIR:-$here/build-fuzz}"
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -DSHOAL_FUZZ=ON -DSHOAL_BUILD_TESTS=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j"$(nproc)" --target scenario_fuzz >/dev/null
corpus="$build/corpus"
mkdir -p "$corpus" "$build/artifacts"
cp "$here"/deploy/scenarios/*.yaml "$here"/tests/fuzz/seeds/* "$corpus"/
echo "fuzz: scenario loader, ${seconds} s (0: until stopped), corpus $corpus" >&2
exec "$build/tests/fuzz/scenario_fuzz" -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/artifacts/" "$corpus"
