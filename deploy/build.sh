#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Configures and builds shoal into ./build (Release with debug info).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SHOAL_BUILD_DIR:-$here/build}"
# SHOAL_WERROR=ON (the tests set it): compiler warnings are errors. Unset, the
# build keeps what it was configured with (no rebuild between the two).
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE="${SHOAL_BUILD_TYPE:-RelWithDebInfo}" \
  ${SHOAL_WERROR:+-DSHOAL_WERROR="$SHOAL_WERROR"} >/dev/null
cmake --build "$build" -j"$(nproc)"
