#!/usr/bin/env bash
# Hertz contacts: P and S waves at seven static pressures (hertz_pressure.toml), then
# doc/hertz.md and doc/hertz_pressure.png (analyse.py).
# Usage: bash examples/hertz_pressure/run.sh [OUTPUT_DIR]   (default output/hertz_pressure)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$(dirname "$here")")
out=${1:-$repo/output/hertz_pressure}
envfile=$(bash "$repo/tools/build.sh" latest | tail -n1)
# shellcheck disable=SC1090
source "$envfile"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$GRANWAVE_VENV/bin/granwave" sweep "$here/hertz_pressure.toml" --out "$out"
"$GRANWAVE_VENV/bin/python" "$here/analyse.py" "$out" --doc "$repo/doc" >/dev/null
echo "[granwave hertz_pressure] wrote $repo/doc/hertz.md and $repo/doc/hertz_pressure.png"
