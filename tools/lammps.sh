#!/usr/bin/env bash
# Fetch (apt source packages) and build LAMMPS with PLUGIN + GRANULAR, cached
# outside the clone.  Usage: tools/lammps.sh {old|new|latest}
# Prints the install prefix of the build on the last line of stdout.
#   old = this machine's suite (bookworm: 29 Sep 2021 Update 2), new = trixie's
#   source package (4 Feb 2025), latest = the highest lammps source version apt
#   offers in any suite (unstable: 4 Jul 2026 at the time of writing).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
say() { printf '[granwave lammps] %s\n' "$*" >&2; }
die() { say "ERROR: $*"; exit 1; }

which=${1:-new}
cache=${GRANWAVE_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/granwave}
mkdir -p "$cache/src"

# Source package versions come from apt, never hard-coded: 'old' is the source
# package of this machine's suite (bookworm: 29 Sep 2021 Update 2), 'new' trixie's,
# 'latest' the highest version of any suite (dpkg's version order).
. /etc/os-release
madison=$(apt-cache madison lammps 2>/dev/null || true)
pick() { awk -F'|' -v s="$1/" '$3 ~ s && $3 ~ /Sources/ {gsub(/ /, "", $2); print $2; exit}' <<<"$madison"; }
highest() {
  local best="" v
  for v in $(awk -F'|' '$3 ~ /Sources/ {gsub(/ /, "", $2); print $2}' <<<"$madison"); do
    if [ -z "$best" ] || dpkg --compare-versions "$v" gt "$best"; then best=$v; fi
  done
  printf '%s' "$best"
}
case "$which" in
  old) ver=$(pick "${VERSION_CODENAME:-bookworm}") ;;
  new) ver=$(pick trixie) ;;
  latest) ver=$(highest) ;;
  *) die "unknown LAMMPS choice '$which' (expected old, new or latest)" ;;
esac
[ -n "$ver" ] || die "no lammps source package for '$which' in apt (run tools/provision.sh: deb-src entries + apt-get update)"
upstream=${ver%-*}

srcdir="$cache/src/lammps-$upstream"
if [ ! -f "$srcdir/.granwave-complete" ]; then
  say "fetching lammps source $ver with apt-get source"
  rm -rf "$srcdir"
  tmp=$(mktemp -d "$cache/src/fetch.XXXX")
  ( cd "$tmp" && apt-get source --download-only --tar-only "lammps=$ver" >&2 ) \
    || die "apt-get source lammps=$ver failed (is a deb-src entry present? run tools/provision.sh)"
  tarball=$(ls "$tmp"/lammps_*.orig.tar.* | head -n1)
  mkdir "$tmp/tree"
  ( cd "$tmp/tree" && tar xf "$tarball" ) || die "unpacking $tarball failed"
  # Two layouts: one top-level directory (lammps-x/src/...) or the tree itself (src/...).
  if [ -f "$tmp/tree/src/version.h" ]; then
    d="$tmp/tree"
  else
    d=$(find "$tmp/tree" -mindepth 2 -maxdepth 3 -path '*/src/version.h' | head -n1)
    d=${d%/src/version.h}
  fi
  [ -n "$d" ] && [ -f "$d/src/version.h" ] || die "$tarball has no src/version.h at its top or one directory down"
  mv "$d" "$srcdir" && rm -rf "$tmp"
  touch "$srcdir/.granwave-complete"
fi

# Build options; the cache key includes them.
opts=(-D PKG_PLUGIN=on -D PKG_GRANULAR=on -D BUILD_MPI=on -D BUILD_OMP=on
      -D BUILD_SHARED_LIBS=on -D LAMMPS_EXCEPTIONS=on -D BUILD_TOOLS=off
      -D WITH_JPEG=off -D WITH_PNG=off -D WITH_FFMPEG=off -D WITH_GZIP=on
      -D CMAKE_BUILD_TYPE=Release -D LAMMPS_SIZES=smallbig)
key=$(printf '%s ' "$upstream" "${opts[@]}" | sha1sum | cut -c1-10)
prefix="$cache/lammps-$upstream-$key"
if [ -x "$prefix/bin/lmp" ] && [ -f "$prefix/.complete" ]; then
  say "cached LAMMPS $upstream at $prefix"
  echo "$prefix"; exit 0
fi

for t in cmake mpicxx ccache; do command -v $t >/dev/null || die "'$t' not found; run tools/provision.sh"; done
export CCACHE_DIR="$cache/ccache"
build="$prefix/build"
say "configuring LAMMPS $upstream (source $srcdir) into $prefix"
cmake -S "$srcdir/cmake" -B "$build" "${opts[@]}" -D CMAKE_INSTALL_PREFIX="$prefix" \
      -D CMAKE_INSTALL_RPATH="$prefix/lib" \
      -D CMAKE_CXX_COMPILER_LAUNCHER=ccache -D CMAKE_C_COMPILER_LAUNCHER=ccache >"$prefix.configure.log" 2>&1 \
  || { tail -n 30 "$prefix.configure.log" >&2; die "cmake configure of LAMMPS failed (log $prefix.configure.log)"; }
say "building LAMMPS $upstream with $(nproc) jobs (about 5 minutes on 2 cores, seconds when ccache is warm)"
cmake --build "$build" -j"$(nproc)" >"$prefix.build.log" 2>&1 \
  || { tail -n 30 "$prefix.build.log" >&2; die "LAMMPS build failed (log $prefix.build.log)"; }
cmake --install "$build" >"$prefix.install.log" 2>&1 || die "LAMMPS install failed (log $prefix.install.log)"
ln -sfn "$srcdir" "$prefix/source"
touch "$prefix/.complete"
say "built LAMMPS $upstream at $prefix"
echo "$prefix"
