#!/usr/bin/env bash
# Install the Debian packages granwave needs and the deb-src entries that
# 'apt-get source lammps' needs.  Idempotent; quick when all is present.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
say() { printf '[granwave provision] %s\n' "$*" >&2; }
die() { say "ERROR: $*"; exit 1; }

packages=(build-essential g++ cmake ccache make dpkg-dev xz-utils patch
          libopenmpi-dev openmpi-bin libfftw3-dev libeigen3-dev libgtest-dev
          python3 python3-dev python3-venv python3-pip python3-setuptools
          python3-numpy python3-scipy python3-matplotlib python3-pytest
          python3-pyfftw python3-tqdm python3-mpi4py)

sudo=""
if [ "$(id -u)" != 0 ]; then
  command -v sudo >/dev/null || die "not root and no sudo: install as root: ${packages[*]}"
  sudo=sudo
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [ "$status" = "install ok installed" ] || missing+=("$p")
done

$sudo bash "$here/apt-sources.sh"
stamp=/var/lib/apt/periodic/granwave-updated
if [ ! -f "$stamp" ] || ! apt-cache showsrc lammps >/dev/null 2>&1 || [ "${#missing[@]}" -gt 0 ]; then
  say "apt-get update"
  $sudo apt-get update -q >&2 || die "apt-get update failed"
  $sudo mkdir -p "$(dirname "$stamp")" && $sudo touch "$stamp"
fi
if [ "${#missing[@]}" -gt 0 ]; then
  say "installing Debian packages: ${missing[*]}"
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >&2 \
    || die "apt-get install failed for: ${missing[*]}"
else
  say "all Debian packages present"
fi
sources=$(apt-cache showsrc lammps 2>/dev/null || true)
case "$sources" in *Version:*) ;; *) die "no lammps source package visible to apt after update" ;; esac
