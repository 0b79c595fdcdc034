#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The latency and dropout experiment: installs the Debian packages, builds
# shoal and runs the default sweep (deploy/sweep.py --help): camera delay x
# loss x burst length x neighbour prediction x seed, each point a real
# multi-process lockstep run. Writes runs/sweep/results.csv and the figures;
# started again with the same --out it continues where it stopped.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/deploy/setup.sh"
bash "$here/deploy/build.sh"
exec /usr/bin/python3 "$here/deploy/sweep.py" "$@"
