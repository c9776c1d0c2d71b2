#!/usr/bin/env bash
# granwave in LIGGGHTS 3.8: 'tangential stickslip' beside LIGGGHTS' own
# hooke/stiffness tangential models and the LAMMPS plugin, interleaved runs:
#   bash bench/liggghts/run.sh [--repeats N] [--sizes 3200,51200] [--quick] [--no-profile] [--no-doc]
# Uses existing builds, builds nothing (a LIGGGHTS build takes 11-16 min):
#   GRANWAVE_LIGGGHTS_ENV  env file printed by tools/liggghts.sh (GRANWAVE_LIGGGHTS)
#   GRANWAVE_LAMMPS_ENV    env file printed by tools/build.sh     (GRANWAVE_LMP, GRANWAVE_PLUGIN)
# default: the newest of each in ~/.cache/granwave (the LAMMPS one of the newest LAMMPS).
# Writes bench/results/liggghts-bench.json and the LIGGGHTS-TABLES block of doc/performance.md.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cache=${GRANWAVE_CACHE:-$HOME/.cache/granwave}
newest() { ls -1t $1 2>/dev/null | head -n1; }
lig_env=${GRANWAVE_LIGGGHTS_ENV:-$(newest "$cache/liggghts-*/env.sh")}
# the plugin env files of the newest LAMMPS version, the most recent build of them
newest_lammps=$(ls -1d "$cache"/plugin-lammps-*/env.sh 2>/dev/null | sed 's|.*/plugin-lammps-\([^/]*\)-[0-9a-f]*/env.sh|\1|' | sort -uV | tail -n1)
lmp_env=${GRANWAVE_LAMMPS_ENV:-$(newest "$cache/plugin-lammps-$newest_lammps-*/env.sh")}
[ -n "$lig_env" ] && [ -f "$lig_env" ] || { echo "bench/liggghts/run.sh: no LIGGGHTS env file (set GRANWAVE_LIGGGHTS_ENV; tools/liggghts.sh prints one)" >&2; exit 2; }
[ -n "$lmp_env" ] && [ -f "$lmp_env" ] || { echo "bench/liggghts/run.sh: no LAMMPS env file (set GRANWAVE_LAMMPS_ENV; tools/build.sh prints one)" >&2; exit 2; }
echo "[liggghts bench] LIGGGHTS: $lig_env" >&2
echo "[liggghts bench] LAMMPS:   $lmp_env" >&2
# shellcheck disable=SC1090
source "$lmp_env"
py=python3
[ -x "${GRANWAVE_VENV:-}/bin/python" ] && py=$GRANWAVE_VENV/bin/python
exec "$py" "$here/run.py" --liggghts-env "$lig_env" --lammps-env "$lmp_env" "$@"
