#!/usr/bin/env bash
# One command for the granwave benchmarks (doc/performance.md):
#   bash bench/run.sh [--large] [--quick] [--repeats N] [--lammps new|old|latest|new,latest|both|all] [...]
# Builds (cached) and sources the LAMMPS environments itself, then runs
# bench/run.py, which writes bench/results/, doc/performance.png and the
# generated tables of doc/performance.md.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")
source "$here/env.sh"
which=both
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --lammps) which=$2; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
envs=()
case "$which" in
  both) list="new old" ;;
  all) list="new old latest" ;;
  *) list=${which//,/ } ;;
esac
for v in $list; do
  case "$v" in
    new|old|latest) ;;
    *) echo "bench/run.sh: --lammps must be new, old, latest, a comma list of them, both (new,old) or all" >&2; exit 2 ;;
  esac
done
for v in $list; do
  envs+=(--env "$v=$(bench_env "$v")")
done
source "$(echo "${envs[1]}" | cut -d= -f2-)"
exec "$GRANWAVE_VENV/bin/python" "$here/run.py" "${envs[@]}" "${args[@]}"
