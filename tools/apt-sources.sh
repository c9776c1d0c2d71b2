#!/usr/bin/env bash
# Derive deb-src entries (this machine's suite, trixie and unstable) from the
# machine's own Debian source list, so no host name is written into the repository.
set -euo pipefail
say() { printf '[granwave apt-sources] %s\n' "$*"; }

out=/etc/apt/sources.list.d/granwave-src.sources
[ "$(id -u)" = 0 ] || { say "must run as root (apt source entries)"; exit 1; }

# First Debian archive URI (not the security archive) from deb822 or legacy lists.
uri=""
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] && [ "$f" != "$out" ] || continue
  u=$(awk '/^URIs:/{for(i=2;i<=NF;i++) print $i}' "$f" | grep -v -- '-security' | grep '/debian/\?$' | head -n1 || true)
  [ -n "$u" ] && { uri=$u; break; }
done
if [ -z "$uri" ] && [ -f /etc/apt/sources.list ]; then
  uri=$(awk '$1=="deb"{for(i=2;i<=NF;i++) if ($i ~ /^[a-z]+:\/\//) {print $i; exit}}' /etc/apt/sources.list | grep -v -- '-security' | head -n1 || true)
fi
[ -n "$uri" ] || { say "no Debian archive entry found in /etc/apt/sources.list*; cannot derive deb-src"; exit 1; }

. /etc/os-release
suite=${VERSION_CODENAME:-bookworm}
keyring=/usr/share/keyrings/debian-archive-keyring.gpg
tmp=$(mktemp)
cat >"$tmp" <<SRC
# Written by granwave tools/apt-sources.sh (derived from this machine's list).
Types: deb-src
URIs: $uri
Suites: $suite
Components: main
Signed-By: $keyring

Types: deb-src
URIs: $uri
Suites: trixie
Components: main
Signed-By: $keyring

Types: deb-src
URIs: $uri
Suites: unstable
Components: main
Signed-By: $keyring
SRC
if ! cmp -s "$tmp" "$out" 2>/dev/null; then
  say "writing $out (deb-src for $suite, trixie and unstable from $uri)"
  install -m 644 "$tmp" "$out"
  rm -f /var/lib/apt/periodic/granwave-updated
fi
rm -f "$tmp"
