#!/usr/bin/env bash
# The whole test suite: provision, then for each LAMMPS (bookworm's 29 Sep 2021,
# trixie's 4 Feb 2025 and the newest source package apt offers, 4 Jul 2026 from
# unstable when written) build the plugin, run the C++ unit tests and pytest.
# Extra arguments go to pytest (e.g. -m slow for the heavier runs, -k dropin).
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
for which in ${GRANWAVE_LAMMPS_VERSIONS:-old new latest}; do
  envfile=$(bash "$here/build.sh" "$which" | tail -n1) || { say "build against LAMMPS '$which' failed"; status=1; continue; }
  # shellcheck disable=SC1090
  ( source "$envfile"
    say "C++ unit tests ($which)"
    ctest --test-dir "$GRANWAVE_PLUGIN_BUILD" --output-on-failure -j2 --output-junit "$results/ctest-$which.xml" || exit 1
    dirs=(tests/lammps)
    [ "$first" = 1 ] && dirs=(tests/python tests/lammps)
    say "pytest against LAMMPS '$which' ($GRANWAVE_LAMMPS_PREFIX)"
    cd "$repo" && GRANWAVE_REQUIRE_LAMMPS=1 "$GRANWAVE_VENV/bin/python" -m pytest -p no:cacheprovider \
        --junitxml="$results/pytest-$which.xml" "${dirs[@]}" "$@" ) || status=1
  first=0
done

# One closing line over all runs (C++ unit tests and pytest, all LAMMPS versions).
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
