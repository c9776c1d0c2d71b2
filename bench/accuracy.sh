#!/usr/bin/env bash
# The accuracy-cost chart (doc/accuracy.md): bash bench/accuracy.sh [--quick] [--lammps new|old]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/env.sh"
bench_exec "$here/accuracy.py" "$@"
