#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Makes the Debian 12 base image shoal's Dockerfile starts FROM, for podman on
# a machine that reaches a Debian mirror but no image registry: a minbase root
# filesystem from debootstrap, imported as a local image. Does nothing when the
# image already exists. With a registry (docker), skip this and build with
#   --build-arg BASE_IMAGE=debian:bookworm
#
#   deploy/containers/base-image.sh [IMAGE]        (default shoal-debian:bookworm)
#
# The mirror is the one this machine's apt uses (SHOAL_DEBIAN_MIRROR overrides).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
image="${1:-shoal-debian:bookworm}"
export CONTAINERS_CONF="${CONTAINERS_CONF:-$here/deploy/containers/containers.conf}"

if podman image exists "$image"; then
  echo "base-image: $image already exists"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "base-image: debootstrap needs root" >&2
  exit 1
fi

mirror="${SHOAL_DEBIAN_MIRROR:-}"
if [ -z "$mirror" ]; then
  mirror="$(grep -hsE '^URIs:' /etc/apt/sources.list.d/*.sources | awk '{print $2}' \
            | grep -v security | head -1 || true)"
fi
if [ -z "$mirror" ]; then
  mirror="$(grep -hsE '^deb ' /etc/apt/sources.list | awk '{print $2}' | grep -v security \
            | head -1 || true)"
fi
mirror="${mirror:-http://deb.debian.org/debian}"

work="$(mktemp -d "${TMPDIR:-/tmp}/shoal-rootfs.XXXXXX")"
trap 'rm -rf "$work"' EXIT
echo "base-image: debootstrap bookworm from $mirror (about a minute)"
debootstrap --variant=minbase bookworm "$work/root" "$mirror" > "$work/debootstrap.log" 2>&1 || {
  tail -20 "$work/debootstrap.log" >&2
  echo "base-image: debootstrap failed (log above)" >&2
  exit 1
}
# The image's apt uses the same mirror, with the security suite beside it.
security="${mirror%/debian}/debian-security"
printf 'deb %s bookworm main\ndeb %s bookworm-updates main\n' "$mirror" "$mirror" \
  > "$work/root/etc/apt/sources.list"
if [ "$security" != "$mirror/debian-security" ]; then
  printf 'deb %s bookworm-security main\n' "$security" >> "$work/root/etc/apt/sources.list"
fi
rm -rf "$work/root/var/cache/apt/archives/"*.deb "$work/root/var/lib/apt/lists/"*
tar -C "$work/root" -c . | podman import -q --change 'CMD ["/bin/bash"]' - "$image" >/dev/null
echo "base-image: $image imported"
