#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The whole test suite: installs the Debian packages, builds shoal (warnings
# as errors), runs the lint gate (deploy/lint.sh) and runs every test with
# ctest — Catch2 unit tests, the figures script's tests and the
# multi-process system tests (real processes over Cyclone DDS on loopback,
# each on its own domain; container swarms with podman-compose; emulated hosts
# in network namespaces). Extra arguments go to ctest, e.g. -L system.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/deploy/setup.sh" --test
SHOAL_WERROR=ON bash "$here/deploy/build.sh"
bash "$here/deploy/lint.sh"  # formatting, pyflakes, clang-tidy: before any test
build="${SHOAL_BUILD_DIR:-$here/build}"
exec ctest --test-dir "$build" -j"$(nproc)" --output-on-failure "$@"
