#!/usr/bin/env bash
# The accuracy-cost chart (issue 5, section 2): bash bench/accuracy.sh [--quick] [--lammps new|old]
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
exec "$GRANWAVE_VENV/bin/python" "$here/accuracy.py" --env "$which=$envfile" "${args[@]}"
