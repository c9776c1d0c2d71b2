#!/usr/bin/env bash
# Smoke test of the LIGGGHTS build (tools/liggghts.sh): the head-on collision
# of tests/liggghts/in.smoke with 'tangential stickslip' on 1 and 2 MPI ranks,
# beside the stock 'history' and 'no_history' models and an elastic run.
# Checks: every run ends, uses the optimised (whitelisted) contact model, the
# rebound velocities agree across ranks and models and give the restitution
# of a linear spring-dashpot, e = exp(-eta0 pi/omega).  Last line: the verdict.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
say() { printf '[granwave liggghts smoke] %s\n' "$*"; }

if [ -z "${GRANWAVE_LIGGGHTS:-}" ]; then
  envfile=$(bash "$repo/tools/liggghts.sh" | tail -n1) || { say "FAIL: tools/liggghts.sh failed"; exit 1; }
  # shellcheck disable=SC1090
  source "$envfile"
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
[ -x "$GRANWAVE_LIGGGHTS" ] || { say "FAIL: no executable $GRANWAVE_LIGGGHTS"; exit 1; }
work=$(mktemp -d)
say "LIGGGHTS $GRANWAVE_LIGGGHTS, runs in $work"

status=0
run() {  # name np args...
  local name=$1 np=$2; shift 2
  ( cd "$work" && mpirun -np "$np" "$GRANWAVE_LIGGGHTS" -in "$here/in.smoke" -log "log.$name" "$@" \
      >"out.$name" 2>&1 ) || { say "FAIL: run $name (np $np) failed: $(tail -n 3 "$work/out.$name" | tr '\n' ' ')"; status=1; return; }
  if grep -q 'not located in any whitelist' "$work/out.$name"; then
    say "FAIL: run $name used the unoptimised contact model (not in the whitelist)"; status=1
  fi
  grep '^granwave-smoke' "$work/out.$name" | tail -n1 | sed "s/^/$name /" >>"$work/results"
}
run stickslip_np1 1
run stickslip_np2 2
run history_np1 1 -var tangential history
run no_history_np1 1 -var tangential no_history
run elastic_np1 1 -var gamman 0
run elastic_np2 2 -var gamman 0

/usr/bin/python3 - "$work/results" <<'PY' || status=1
import math, sys
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    rows[f[0]] = dict(vx1=float(f[5]), vx2=float(f[7]))
m = 2000.0 * 4.0 / 3.0 * math.pi * 1e-3 ** 3          # in.smoke: a = 1 mm, rho = 2000
mij, k, v0 = m / 2, 1e5, 0.05
def e_theory(gamma):
    eta = gamma / (2 * mij)
    return math.exp(-eta * math.pi / math.sqrt(k / mij - eta * eta))
ok = True
def check(name, gamma, tol):
    global ok
    if name not in rows:
        print(f"FAIL: no result of {name}"); ok = False; return
    r = rows[name]
    e = -r["vx1"] / v0
    good = abs(r["vx1"] + r["vx2"]) < 1e-12 and abs(e / e_theory(gamma) - 1) < tol
    print(f"{'ok  ' if good else 'FAIL'} {name}: vx1 {r['vx1']:.12g} vx2 {r['vx2']:.12g} e {e:.6f} (theory {e_theory(gamma):.6f})")
    ok &= good
for n in ("stickslip_np1", "stickslip_np2", "history_np1", "no_history_np1"):
    check(n, 0.1, 5e-3)
for n in ("elastic_np1", "elastic_np2"):
    check(n, 0.0, 5e-3)
base = rows.get("stickslip_np1")
for n in ("stickslip_np2", "history_np1", "no_history_np1"):
    if base and n in rows and abs(rows[n]["vx1"] - base["vx1"]) > 1e-12:
        print(f"FAIL: {n} differs from stickslip_np1 by {rows[n]['vx1'] - base['vx1']:.3g} m/s"); ok = False
sys.exit(0 if ok else 1)
PY
if [ "$status" = 0 ]; then rm -rf "$work"; say "PASS (6 runs)"; else say "FAIL (logs in $work)"; fi
exit $status
