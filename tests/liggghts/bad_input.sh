#!/usr/bin/env bash
# Bad input to LIGGGHTS' 'tangential stickslip' stops with an ERROR that names
# the property (tests/liggghts/in.smoke, mutated by -var).  Last line: PASS or FAIL.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
say() { printf '[granwave liggghts bad input] %s\n' "$*"; }
# shellcheck disable=SC1090
[ -n "${GRANWAVE_LIGGGHTS:-}" ] || source "$(bash "$repo/tools/liggghts.sh" | tail -n1)"
work=$(mktemp -d)
status=0
expect() {  # name needle deck-edit(sed expression)
  local name=$1 needle=$2 edit=$3
  sed -e "$edit" "$here/in.smoke" >"$work/in.$name"
  ( cd "$work" && timeout 60 "$GRANWAVE_LIGGGHTS" -in "in.$name" -log none >"out.$name" 2>&1 )
  local rc=$?
  local line
  line=$(grep -m1 '^ERROR' "$work/out.$name" || true)
  if [ "$rc" -eq 0 ] || [ "$rc" -eq 124 ] || ! grep -qF -- "$needle" <<<"$line"; then
    say "FAIL: $name: rc $rc, error line: ${line:-none} (expected one naming '$needle')"; status=1
  else
    say "ok   $name: $line"
  fi
}
expect mud_above_mus coefficientFrictionDynamic 's/coefficientFrictionDynamic peratomtypepair 1 0.5/coefficientFrictionDynamic peratomtypepair 1 0.7/'
expect mud_negative coefficientFrictionDynamic 's/coefficientFrictionDynamic peratomtypepair 1 0.5/coefficientFrictionDynamic peratomtypepair 1 -0.1/'
expect mud_missing coefficientFrictionDynamic '/coefficientFrictionDynamic/d'
expect mus_missing coefficientFriction '/property\/global coefficientFriction peratomtypepair/d'
[ "$status" = 0 ] && say PASS || say FAIL
exit $status
