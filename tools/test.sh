#!/usr/bin/env bash
# The whole test suite: provision, then for each LAMMPS (bookworm's 29 Sep 2021,
# trixie's 4 Feb 2025 and the newest source package apt offers, 4 Jul 2026 from
# unstable when written) build the plugin, run the C++ unit tests and pytest;
# then tests/liggghts against LIGGGHTS 3.8 with granwave's styles
# (tools/liggghts.sh, cached; 11-16 minutes on a fresh machine, built in the
# background from the start) and the LAMMPS plugin of the last version built.
# Extra arguments go to pytest (e.g. -m slow for the heavier runs, -k dropin).
# Environment: GRANWAVE_LAMMPS_VERSIONS (default "old new latest");
# GRANWAVE_TEST_LIGGGHTS=0 skips the LIGGGHTS stage; GRANWAVE_LIGGGHTS_ENV=<the
# env.sh of a LIGGGHTS build> makes the stage use that build instead of calling
# tools/liggghts.sh (which rebuilds LIGGGHTS whenever src/liggghts changed).
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")
say() { printf '[granwave test] %s\n' "$*"; }

bash "$here/provision.sh" || { say "provisioning failed"; exit 1; }
# every version is built here: a LAMMPS prefix from a sourced env.sh (build.sh
# honours GRANWAVE_LAMMPS_PREFIX for the benchmarks) must not stand in for all three
unset GRANWAVE_LAMMPS_PREFIX
results=$(mktemp -d)
status=0
first=1
# LIGGGHTS is built in the background, at the lowest CPU priority, beside the
# LAMMPS builds and tests: it takes the core they leave idle (configure and
# link steps, single-process pytest), which on a fresh 2-core machine saves
# most of its 11-16 minutes.  Provisioning above did the apt work it needs.
liggghts_pid=""
liggghts_out="$results/liggghts-build.out"
if [ "${GRANWAVE_TEST_LIGGGHTS:-1}" != 0 ] && [ -z "${GRANWAVE_LIGGGHTS_ENV:-}" ]; then
  say "building LIGGGHTS in the background (log $liggghts_out)"
  nice -n 19 bash "$here/liggghts.sh" >"$liggghts_out" 2>&1 &
  liggghts_pid=$!
fi
lammps_env=""   # env file of the last LAMMPS version built, for the LIGGGHTS stage
for which in ${GRANWAVE_LAMMPS_VERSIONS:-old new latest}; do
  envfile=$(bash "$here/build.sh" "$which" | tail -n1) || { say "build against LAMMPS '$which' failed"; status=1; continue; }
  lammps_env=$envfile
  # shellcheck disable=SC1090
  ( source "$envfile"
    say "C++ unit tests ($which)"
    ctest --test-dir "$GRANWAVE_PLUGIN_BUILD" --no-tests=error --output-on-failure -j2 --output-junit "$results/ctest-$which.xml" || exit 1
    dirs=(tests/lammps)
    [ "$first" = 1 ] && dirs=(tests/python tests/lammps)
    say "pytest against LAMMPS '$which' ($GRANWAVE_LAMMPS_PREFIX)"
    cd "$repo" && GRANWAVE_REQUIRE_LAMMPS=1 "$GRANWAVE_VENV/bin/python" -m pytest -p no:cacheprovider \
        --junitxml="$results/pytest-$which.xml" "${dirs[@]}" "$@" ) || status=1
  first=0
done

# LIGGGHTS: tests/liggghts need GRANWAVE_LIGGGHTS (tools/liggghts.sh's env
# file) and, for the checks against the LAMMPS plugin and for pytest itself,
# the env of the last LAMMPS build above.
if [ "${GRANWAVE_TEST_LIGGGHTS:-1}" = 0 ]; then
  say "LIGGGHTS stage skipped (GRANWAVE_TEST_LIGGGHTS=0)"
else
  liggghts_env=""
  if [ -n "${GRANWAVE_LIGGGHTS_ENV:-}" ]; then
    if [ -f "$GRANWAVE_LIGGGHTS_ENV" ]; then
      liggghts_env=$GRANWAVE_LIGGGHTS_ENV
      say "LIGGGHTS from GRANWAVE_LIGGGHTS_ENV=$liggghts_env (tools/liggghts.sh not called)"
    else
      say "GRANWAVE_LIGGGHTS_ENV=$GRANWAVE_LIGGGHTS_ENV: no such file"; status=1
    fi
  else
    say "waiting for the LIGGGHTS build"
    if wait "$liggghts_pid"; then
      liggghts_env=$(tail -n1 "$liggghts_out")
    else
      tail -n 20 "$liggghts_out"
      say "LIGGGHTS build failed (tools/liggghts.sh, log above): tests/liggghts not run"; status=1
    fi
  fi
  if [ -n "$liggghts_env" ] && [ -z "$lammps_env" ]; then
    say "no LAMMPS build to run tests/liggghts with (its python and the LAMMPS plugin): not run"; status=1
  elif [ -n "$liggghts_env" ]; then
    # shellcheck disable=SC1090
    ( source "$lammps_env" && source "$liggghts_env"
      say "pytest tests/liggghts ($GRANWAVE_LIGGGHTS, LAMMPS $GRANWAVE_LAMMPS_PREFIX)"
      cd "$repo" && GRANWAVE_REQUIRE_LIGGGHTS=1 "$GRANWAVE_VENV/bin/python" -m pytest -p no:cacheprovider \
          --junitxml="$results/pytest-liggghts.xml" tests/liggghts "$@"
      rc=$?
      # 5: no test selected (e.g. -m slow: tests/liggghts has no slow tests)
      if [ "$rc" = 5 ]; then say "no test of tests/liggghts selected by: $*"; rc=0; fi
      exit $rc ) || status=1
  fi
fi

# One closing line over all runs (C++ unit tests and pytest, all LAMMPS versions, LIGGGHTS).
/usr/bin/python3 - "$results" <<'PY'
import glob, sys, xml.etree.ElementTree as ET
tests = failed = skipped = 0
for f in glob.glob(sys.argv[1] + "/*.xml"):
    root = ET.parse(f).getroot()
    for s in ([root] if root.tag == "testsuite" else root.iter("testsuite")):
        tests += int(s.get("tests", 0)); skipped += int(s.get("skipped", 0))
        failed += int(s.get("failures", 0)) + int(s.get("errors", 0))
print(f"granwave: {tests - failed - skipped} passed, {failed} failed, {skipped} skipped")
PY
exit $status
