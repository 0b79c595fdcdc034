#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The main job: installs the Debian packages, builds shoal and flies the
# paper's complete mission (formation, Bezier obstacle detour, narrow area) as
# separate processes over DDS — one shoal-plant, three shoal-drone, one
# shoal-supervisor — then prints the summary and where the figures are.
# Extra arguments go to the launcher (deploy/launch.py --help), e.g.
#   deploy/run-mission.sh --clock realtime --rate 5
#   deploy/run-mission.sh --scenario deploy/scenarios/crossing.yaml
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scenario="$here/deploy/scenarios/paper-complete.yaml"
if [ "${1:-}" = "--scenario" ]; then
  [ $# -ge 2 ] || { echo "run-mission: --scenario needs a file" >&2; exit 2; }
  scenario="$2"
  shift 2
fi
bash "$here/deploy/setup.sh"
bash "$here/deploy/build.sh"
exec /usr/bin/python3 "$here/deploy/launch.py" "$scenario" "$@"
