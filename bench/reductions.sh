#!/usr/bin/env bash
# Model no more than a scene needs (issue 5, section 4): bash bench/reductions.sh [--repeats N] [--lammps new|old]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")
source "$here/env.sh"
which=new
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --lammps) which=$2; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
envfile=$(bench_env "$which")
source "$envfile"
exec "$GRANWAVE_VENV/bin/python" "$here/reductions.py" --env "$which=$envfile" "${args[@]}"
