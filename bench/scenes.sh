#!/usr/bin/env bash
# The scene suite (doc/performance.md, "Scenes"): gran/hooke/stickslip against
# the stock linear styles per run phase on LAMMPS' granular example decks, the
# paper's wave scene and a packing under pressure, 1 and 2 ranks.
#   bash bench/scenes.sh [--lammps latest|new|old] [--scenes pour,box,...] [--ranks 1,2]
#                        [--repeats N] [--smoke] [--no-doc] [--plugin PATH]
# Builds (cached) and sources the LAMMPS environment (default latest, whose
# example decks are read), the plugin from a clean export of HEAD
# (bench/env.sh; GRANWAVE_BENCH_WORKTREE=1: the working tree), then runs
# bench/scenes.py (about 6 minutes per repeat on this 2-core machine).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/env.sh"
bench_exec "$here/scenes.py" --lammps latest "$@"
