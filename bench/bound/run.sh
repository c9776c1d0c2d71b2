#!/usr/bin/env bash
# A bound to measure the pair loop against (doc/performance.md, "A bound to measure against"):
#   bash bench/bound/run.sh [--no-doc] [--max-load L] [--wait S]
# Builds bench/bound/stream.c (gcc -O2 -march=native) and bench/bound/kernel.cpp
# (the plugin's flags: -O3 -fno-math-errno -fno-trapping-math, AVX2/FMA, against
# src/contact_law.h of the committed HEAD), waits until the 1-minute load is at
# most L (default 1.2; checks every 30 s for up to S seconds, default 600, then
# runs anyway and says so), runs stream 3 times and the replica once (about 40 s + 40 s, single-threaded),
# writes bench/results/bound.json, doc/bound.png and the BOUND-TABLES block of
# doc/performance.md.  Does not run LAMMPS: the measured ns per contact come
# from bench/results/bench.json and bench-409600.json.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
max_load=1.2
wait_s=600
doc=()
while [ $# -gt 0 ]; do
  case "$1" in
    --no-doc) doc=(--no-doc); shift ;;
    --max-load) max_load=$2; shift 2 ;;
    --wait) wait_s=$2; shift 2 ;;
    *) echo "bench/bound/run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
build=${TMPDIR:-/tmp}/granwave-bound
raw=$build/raw
mkdir -p "$raw"
sha=$(git -C "$repo" rev-parse --short=12 HEAD)
git -C "$repo" show HEAD:src/contact_law.h >"$build/contact_law.h"
gcc -O2 -march=native -o "$build/stream" "$here/stream.c" -lm
g++ -O3 -std=c++17 -fno-math-errno -fno-trapping-math -mavx2 -mfma -I "$build" \
    -o "$build/kernel" "$here/kernel.cpp"

load1() { cut -d' ' -f1 /proc/loadavg; }
waited=0
while awk -v l="$(load1)" -v m="$max_load" 'BEGIN { exit !(l > m) }'; do
  if [ "$waited" -ge "$wait_s" ]; then
    echo "[bound] load $(load1) still above $max_load after ${waited} s: measuring anyway" >&2
    break
  fi
  echo "[bound] 1-minute load $(load1) > $max_load: waiting 30 s" >&2
  sleep 30
  waited=$((waited + 30))
done
# what else runs: %CPU over one second (top's second frame)
others() {
  top -b -n 2 -d 1 -w 200 | awk '/^top -/ { f++ } f == 2 && $1 ~ /^[0-9]+$/ && $9 + 0 >= 5 && $12 != "top" {
    printf "%s%s %s%%", sep, $12, $9; sep = ", " }'
}
others_before=$(others)
before=$(uptime)
rm -f "$raw"/stream-*.json
for n in 1 2 3; do    # the best of 3 runs: the other tenants of the host move the bandwidth by ~30 %
  echo "[bound] $(uptime); stream run $n ..." >&2
  "$build/stream" >"$raw/stream-$n.json"
done
others_mid=$(others)
mid=$(uptime)
echo "[bound] $mid; kernel replica ..." >&2
"$build/kernel" >"$raw/kernel.json"
after=$(uptime)
echo "[bound] $after" >&2
lscpu -J >"$raw/lscpu.json"
python3 - "$raw/meta.json" "$sha" "$before" "$mid" "$after" "${others_before:-none}" "${others_mid:-none}" "$waited" <<'EOF'
import json, platform, sys, time
out, sha, before, mid, after, others, others_mid, waited = sys.argv[1:]
json.dump({"date": time.strftime("%Y-%m-%d %H:%M"), "host": platform.node(), "git": sha,
           "uptime_before": before, "uptime_between": mid, "uptime_after": after,
           "others": others, "others_between": others_mid, "waited_s": int(waited),
           "compile": {"stream": "gcc -O2 -march=native", "kernel":
                       "g++ -O3 -std=c++17 -fno-math-errno -fno-trapping-math -mavx2 -mfma (contact_law.h of HEAD)"}},
          open(out, "w"), indent=1)
EOF
py=/usr/bin/python3
"$py" -c 'import matplotlib' 2>/dev/null || py=python3
"$py" "$here/plot.py" --collect "$raw" "${doc[@]}"
