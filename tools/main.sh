#!/usr/bin/env bash
# The main job: on a fresh machine, install and build what is needed, run the
# paper's P-wave scene (figure 2) and analyse it.  Output in ${1:-output/p_wave}.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")
say() { printf '[granwave main] %s\n' "$*"; }

out=${1:-$repo/output/p_wave}
mkdir -p "$out"
out=$(cd "$out" && pwd)

bash "$here/provision.sh"
envfile=$(bash "$here/build.sh" latest | tail -n1)
# shellcheck disable=SC1090
source "$envfile"

say "running the P-wave scene (3200 particles, 200 layers, 1200 samples of 1e-6 s) in $out"
( cd "$out" && "$GRANWAVE_LMP" -in "$repo/examples/p_wave/in.p_wave" -log log.lammps \
    -var plugin "$GRANWAVE_PLUGIN" -var examples "$repo/examples" -var outdir "$out" >lmp.out 2>&1 ) \
  || { tail -n 20 "$out/lmp.out"; say "ERROR: LAMMPS run failed (log $out/log.lammps)"; exit 1; }
grep -E "^Loop time|critical time step|contact duration" "$out/log.lammps" || true

say "analysing: figure 2, speeds, dispersion, report in $out/report"
"$GRANWAVE_VENV/bin/granwave" report "$out" --out "$out/report"
say "done: $out/report/report.md"
cat "$out/report/report.md"
