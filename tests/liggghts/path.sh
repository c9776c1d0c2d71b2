#!/usr/bin/env bash
# The two-sphere stick-slip path (in.path.liggghts, in.path.lammps) in LIGGGHTS
# with 'tangential stickslip' and in LAMMPS with gran/hooke/stickslip: the same
# law (src/contact_law.h) must give the same trajectory to round-off scale.
# Needs tools/liggghts.sh and tools/build.sh (GRANWAVE_LIGGGHTS, GRANWAVE_LMP,
# GRANWAVE_PLUGIN; built here when unset).  Last line: PASS or FAIL.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
say() { printf '[granwave liggghts path] %s\n' "$*"; }
# shellcheck disable=SC1090
[ -n "${GRANWAVE_LIGGGHTS:-}" ] || source "$(bash "$repo/tools/liggghts.sh" | tail -n1)"
# shellcheck disable=SC1090
[ -n "${GRANWAVE_LMP:-}" ] || source "$(bash "$repo/tools/build.sh" latest | tail -n1)"
work=$(mktemp -d)
( cd "$work" && "$GRANWAVE_LIGGGHTS" -in "$here/in.path.liggghts" -log log.liggghts >out.liggghts 2>&1 ) \
  || { say "FAIL: LIGGGHTS run (see $work/out.liggghts)"; exit 1; }
( cd "$work" && "$GRANWAVE_LMP" -in "$here/in.path.lammps" -var plugin "$GRANWAVE_PLUGIN" -log log.lammps \
    >out.lammps 2>&1 ) || { say "FAIL: LAMMPS run (see $work/out.lammps)"; exit 1; }
/usr/bin/python3 - "$work" <<'PY'
import sys
import numpy as np

work = sys.argv[1]


def rows(path, ncol):
    out = []
    for line in open(path):
        f = line.split()
        if len(f) == ncol and f[0].isdigit():
            try:
                out.append([float(x) for x in f])
            except ValueError:
                continue
    return np.array(out)


lig = rows(f"{work}/out.liggghts", 5)     # step x2 y2 vy2 wz2
lmp = rows(f"{work}/out.lammps", 6)       # ... and the sliding contacts
assert lig.shape[0] == lmp.shape[0] == 81, (lig.shape, lmp.shape)
sliding = lmp[:, 5]
# the path has every phase: static, sliding, static again (re-sticking), and the
# pull reverses (vy changes sign)
phases = np.count_nonzero(np.diff(sliding) != 0)
ok = phases >= 4 and np.any(sliding == 0) and np.any(sliding == 1) and np.any(lmp[:, 3] > 0) and np.any(lmp[:, 3] < 0)
# round-off scale: the two engines sum the same forces in another order (~1e-16
# relative per step); over 8,000 steps of a stable, non-chaotic path it grows at
# most linearly (~1e-12).  1e-9 of each quantity's range leaves a margin of 1000
# while a different law (e.g. LIGGGHTS' own 'history' model, or mud = mus) moves
# the path by more than 1e-2 of it
worst = 0.0
for k, name in ((1, "x2"), (2, "y2"), (3, "vy2")):
    scale = np.ptp(lmp[:, k]) or 1.0
    d = np.max(np.abs(lig[:, k] - lmp[:, k])) / scale
    worst = max(worst, d)
    print(f"{name}: largest LIGGGHTS - LAMMPS difference {d:.3g} of its range")
print(f"stick/slip changes of state: {phases}")
good = ok and worst < 1e-9
print("PASS" if good else "FAIL")
sys.exit(0 if good else 1)
PY
