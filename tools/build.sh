#!/usr/bin/env bash
# Build (cached) LAMMPS {old|new}, the granwave plugin against it and a Python
# virtual environment with LAMMPS' 'lammps' module and granwave installed.
# Writes an environment file and prints its path on stdout:
#   source "$(tools/build.sh new)"
# sets GRANWAVE_LMP, GRANWAVE_PLUGIN, GRANWAVE_VENV, PATH.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")
say() { printf '[granwave build] %s\n' "$*" >&2; }
die() { say "ERROR: $*"; exit 1; }

which=${1:-new}
cache=${GRANWAVE_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/granwave}
export CCACHE_DIR="$cache/ccache"

prefix=${GRANWAVE_LAMMPS_PREFIX:-}
if [ -z "$prefix" ]; then
  prefix=$(bash "$here/lammps.sh" "$which" | tail -n1) || die "LAMMPS build ($which) failed"
fi
[ -x "$prefix/bin/lmp" ] || die "no LAMMPS executable at $prefix/bin/lmp"
src="$prefix/source"
[ -f "$src/src/version.h" ] || die "no LAMMPS source tree at $src"
tag=$(basename "$prefix")

# The plugin build lives outside the clone too, keyed by the clone's path.
key=$(printf '%s' "$repo" | sha1sum | cut -c1-8)
build="$cache/plugin-$tag-$key"
say "building the granwave plugin against $tag in $build"
cmake -S "$repo" -B "$build" -D LAMMPS_SOURCE_DIR="$src" -D LAMMPS_DIR="$prefix/lib/cmake/LAMMPS" \
      -D CMAKE_CXX_COMPILER_LAUNCHER=ccache >"$build.configure.log" 2>&1 \
  || { tail -n 20 "$build.configure.log" >&2; die "plugin configure failed (log $build.configure.log)"; }
cmake --build "$build" -j"$(nproc)" >"$build.build.log" 2>&1 \
  || { grep -E 'error|Error' "$build.build.log" | head -n 20 >&2; die "plugin build failed (log $build.build.log)"; }
plugin="$build/granwaveplugin.so"
[ -f "$plugin" ] || die "plugin $plugin was not built"

# Virtual environment from Debian's python3 with system site packages.
venv="$cache/venv-$tag"
if [ ! -x "$venv/bin/python" ]; then
  say "creating virtual environment $venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv" >&2 || die "python3 -m venv failed (package python3-venv)"
fi
site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
if [ ! -f "$site/lammps/.granwave-$tag" ]; then
  say "installing LAMMPS' python module into $venv"
  rm -rf "$site/lammps"
  cp -r "$src/python/lammps" "$site/lammps"
  ln -sf "$prefix/lib/liblammps.so" "$site/lammps/liblammps.so"
  touch "$site/lammps/.granwave-$tag"
fi
say "installing the granwave python package into $venv"
if [ -f "$repo/python/pyproject.toml" ] || [ -f "$repo/python/setup.py" ]; then
  "$venv/bin/python" -m pip install -q --no-deps --no-build-isolation --no-index "$repo/python" >&2 \
    || die "pip install of python/ failed"
fi
# the record's C parser (src/record_reader.cpp) beside the installed package, where granwave.io looks
record_lib="$build/libgranwave_record.so"
[ -f "$record_lib" ] || die "$record_lib was not built"
cp "$record_lib" "$site/granwave/"

envfile="$build/env.sh"
cat >"$envfile" <<ENV
export GRANWAVE_LAMMPS_PREFIX="$prefix"
export GRANWAVE_LMP="$prefix/bin/lmp"
export GRANWAVE_PLUGIN="$plugin"
export GRANWAVE_PLUGIN_BUILD="$build"
export GRANWAVE_VENV="$venv"
export GRANWAVE_RECORD_LIB="$record_lib"
export PATH="$venv/bin:$prefix/bin:\$PATH"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
ENV
say "ready: LAMMPS $tag, plugin $plugin"
echo "$envfile"
