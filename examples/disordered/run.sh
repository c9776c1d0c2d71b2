#!/usr/bin/env bash
# Disordered packings under pressure: the chains of disordered.toml (granwave sweep,
# resumable: a run whose done.json matches is skipped, and inside a chain each stage whose
# output is there), then doc/disordered.md and its figures (analyse.py).
# Usage: bash examples/disordered/run.sh [OUTPUT_DIR]   (default output/disordered)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$(dirname "$here")")
out=${1:-$repo/output/disordered}
# GRANWAVE_ENV: an env.sh of tools/build.sh already built (else this builds one)
envfile=${GRANWAVE_ENV:-$(bash "$repo/tools/build.sh" latest | tail -n1)}
# shellcheck disable=SC1090
source "$envfile"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# in.chain runs chain.py with the python3 on PATH: the environment's (granwave, LAMMPS' module)
# a failed chain (its error in its lmp.out) does not stop the doc, which names it
t0=$(date +%s)
"$GRANWAVE_VENV/bin/granwave" sweep "$here/disordered.toml" --out "$out" --jobs "${GRANWAVE_JOBS:-2}" ||
  echo "[granwave disordered] some chains failed; doc/disordered.md names them" >&2
t1=$(date +%s)
"$GRANWAVE_VENV/bin/python" "$here/analyse.py" "$out" --doc "$repo/doc" >/dev/null
t2=$(date +%s)
{
  echo
  echo "Wall time of this run of examples/disordered/run.sh on this machine ($(nproc) cores): sweep $((t1 - t0)) s (chains not already done in ${out#"$repo"/}), analysis $((t2 - t1)) s."
} >>"$repo/doc/disordered.md"
echo "[granwave disordered] sweep $((t1 - t0)) s, analysis $((t2 - t1)) s; wrote $repo/doc/disordered.md and $repo/doc/figures/disordered_*.png"
