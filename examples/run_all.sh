#!/usr/bin/env bash
# Every study of section 3 (examples/section3.toml) on the newest LAMMPS, then
# doc/reproduction.md and doc/figures/ from its sweep tree.
# Usage: bash examples/run_all.sh [OUTPUT_DIR]   (default output/section3)
# An interrupted run resumes: finished runs (done.json) are not run again.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")
out=${1:-$repo/output/section3}
envfile=$(bash "$repo/tools/build.sh" latest | tail -n1)
# shellcheck disable=SC1090
source "$envfile"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
t0=$(date +%s)
"$GRANWAVE_VENV/bin/granwave" sweep "$here/section3.toml" --out "$out"
t1=$(date +%s)
"$GRANWAVE_VENV/bin/granwave" report "$out" --out "$out/report" >/dev/null
t2=$(date +%s)
mkdir -p "$repo/doc/figures"
rm -f "$repo"/doc/figures/*.png
cp "$out"/report/figures/*.png "$repo/doc/figures/"
{
  cat "$out/report/reproduction.md"
  echo
  echo "Wall time of this regeneration on this machine ($(nproc) cores): sweep $((t1 - t0)) s (runs not already done in ${out#"$repo"/}), report $((t2 - t1)) s."
} >"$repo/doc/reproduction.md"
echo "[granwave section3] sweep $((t1 - t0)) s, report $((t2 - t1)) s; wrote $repo/doc/reproduction.md"
