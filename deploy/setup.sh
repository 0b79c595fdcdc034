#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs what shoal needs from Debian 12 packages. Idempotent; run as root
# (or with sudo available).
#   deploy/setup.sh          build and run (the mission, the launcher, sweeps)
#   deploy/setup.sh --test   also what the tests use: podman, podman-compose,
#                            docker-compose and debootstrap for the container
#                            swarms, iproute2 and nftables for emulated hosts,
#                            clang for the fuzz test (deploy/fuzz.sh),
#                            clang-format, clang-tidy and pyflakes3 for the
#                            lint gate (deploy/lint.sh), chromium for the
#                            browser tests of the live view, node and npm
#                            for the tests' MCAP and Foxglove clients
set -euo pipefail

packages=(
  build-essential cmake git pkg-config
  libeigen3-dev libspdlog-dev libfmt-dev catch2 libyaml-cpp-dev libcli11-dev
  nlohmann-json3-dev libbenchmark-dev libzstd-dev zlib1g-dev libboost-dev
  cyclonedds-dev cyclonedds-tools libssl-dev openssl
  python3 python3-matplotlib python3-numpy
  valgrind procps python3-yaml
)
if [ "${1:-}" = "--test" ]; then
  packages+=(
    podman podman-compose docker-compose debootstrap runc containernetworking-plugins
    iptables uidmap slirp4netns fuse-overlayfs
    iproute2 nftables
    clang
    clang-format clang-tidy pyflakes3
    chromium
  )
  # Debian 12's node 18 is enough for the node tests (tests/node); a newer
  # node already on PATH is used as it is.
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    packages+=(nodejs npm)
  fi
elif [ -n "${1:-}" ]; then
  echo "setup: unknown argument '$1' (expected nothing or --test)" >&2
  exit 2
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
else
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# DDS domains 102-214 have their fixed ports inside Linux's ephemeral port
# range: keep the kernel from handing those out to other sockets, which would
# stop a participant from starting on the domain (docs/dds-notes.md).
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if ! python3 "$here/dds-ports.py" check >/dev/null; then
  if [ -z "$SUDO" ] || command -v sudo >/dev/null; then
    $SUDO python3 "$here/dds-ports.py" reserve --persist \
      || echo "setup: warning: DDS ports not reserved; a run on domains 102-214 can fail to start (see above)" >&2
  else
    echo "setup: warning: DDS ports not reserved (needs root): run deploy/dds-ports.py reserve --persist as root" >&2
  fi
fi
