#!/usr/bin/env bash
# Model no more than a scene needs (doc/performance.md): bash bench/reductions.sh [--repeats N] [--lammps new|old]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/env.sh"
bench_exec "$here/reductions.py" "$@"
