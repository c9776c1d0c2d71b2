#!/usr/bin/env python3
"""granwave benchmark: the analysis against the simulation it analyses.

    source <env.sh of tools/build.sh>; python3 bench/analysis.py [--repeats 3] [--work DIR]

Runs the paper's P-wave scene (examples/p_wave/in.p_wave, as tools/main.sh
does) with $GRANWAVE_LMP and $GRANWAVE_PLUGIN, reads LAMMPS' loop time from
its log, then times in the same session, in separate processes:

* the record reader on layers.dat: line by line (the reader before the fast
  path), numpy's parser and the C parser of src/record_reader.cpp
  ($GRANWAVE_RECORD_LIB of env.sh; the first read of a record), the side-car
  cache (every later read);
* ``granwave report`` on the run, first read (no cache) and cached.

The Python processes run the package of this checkout with its bytecode
compiled once before the timed runs (in the work directory), as an installed
package has it: the compile of a first import is not a cost of each report.

Prints each wall time and its ratio to the loop time (report) or to the
line-by-line read (reader); the median over the repeats, and min..max; the
report's CPU time (user + system) beside it, as a ratio to the loop's CPU
time (the loop time times LAMMPS' "% CPU use"), and the load average before
and after (other work on the machine slows every row).
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))
from granwave import logs  # noqa: E402

READ = """
import sys, time
from granwave import io
mode, path = sys.argv[1], sys.argv[2]
t0 = time.perf_counter()
if mode == "line":
    io._read_sections_by_line(path, False, "keep")
else:
    if mode == "numpy":
        io._NATIVE = None
    elif io._native_parser() is None:
        raise SystemExit("bench/analysis.py: the C record parser is not built ($GRANWAVE_RECORD_LIB)")
    io.read_ave_time_record(path, truncated="keep")
print(time.perf_counter() - t0)
"""


def loop_time(log: Path):
    """The loop time (s) of the log's one run (:mod:`granwave.logs`) and its CPU time (s)."""
    runs = logs.read_log(log).runs
    if len(runs) != 1 or runs[0].loop_time is None or runs[0].cpu_use is None:
        raise SystemExit(f"bench/analysis.py: {log}: {len(runs)} runs, expected one closed by 'Loop time' "
                         "and its '% CPU use'")
    return runs[0].loop_time, runs[0].loop_time * runs[0].cpu_use


def py_env(cache: bool, pycache: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(REPO / "python"), PYTHONPYCACHEPREFIX=str(pycache))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.pop("GRANWAVE_NO_CACHE", None)
    if not cache:
        env["GRANWAVE_NO_CACHE"] = "1"
    return env


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def timed(cmd, env, cpu: list) -> float:
    """Wall time of cmd (s); its CPU time (s) appended to cpu."""
    c0, t0 = _children_cpu(), time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    cpu.append(_children_cpu() - c0)
    return wall


def read_time(mode: str, record: Path, cache: bool, pycache: Path) -> float:
    out = subprocess.run([sys.executable, "-c", READ, mode, str(record)], env=py_env(cache, pycache), check=True,
                         capture_output=True, text=True).stdout
    return float(out.split()[-1])


def summary(values) -> str:
    return f"{statistics.median(values):.3g} ({min(values):.3g}..{max(values):.3g})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--work", help="work directory (default a new temporary one)")
    args = ap.parse_args()
    lmp, plugin = os.environ.get("GRANWAVE_LMP"), os.environ.get("GRANWAVE_PLUGIN")
    if not lmp or not plugin:
        raise SystemExit("bench/analysis.py: source an env.sh of tools/build.sh first (GRANWAVE_LMP, GRANWAVE_PLUGIN)")
    work = Path(args.work or tempfile.mkdtemp(prefix="granwave-bench-analysis-"))
    work.mkdir(parents=True, exist_ok=True)
    rows = {k: [] for k in ("loop", "loop_cpu", "line", "numpy", "native", "cache", "report", "report_cached")}
    pycache = work / "pycache"
    cpu = {"report": [], "report_cached": []}
    load = [Path("/proc/loadavg").read_text().split()[0] if Path("/proc/loadavg").exists() else "?"]
    for rep in range(args.repeats):
        run = work / f"p_wave-{rep}"
        run.mkdir(exist_ok=True)
        subprocess.run([lmp, "-in", str(REPO / "examples/p_wave/in.p_wave"), "-log", "log.lammps",
                        "-var", "plugin", plugin, "-var", "examples", str(REPO / "examples"),
                        "-var", "outdir", str(run)], cwd=run, check=True, stdout=subprocess.DEVNULL)
        record = run / "layers.dat"
        wall, cpu_s = loop_time(run / "log.lammps")
        rows["loop"].append(wall)
        rows["loop_cpu"].append(cpu_s)
        report = [sys.executable, "-m", "granwave", "--no-progress", "report", str(run), "--out", str(run / "report")]
        if rep == 0:    # compiles the bytecode (untimed)
            subprocess.run(report, env=py_env(False, pycache), check=True, stdout=subprocess.DEVNULL)
        rows["report"].append(timed(report, py_env(False, pycache), cpu["report"]))
        rows["line"].append(read_time("line", record, False, pycache))
        rows["numpy"].append(read_time("numpy", record, False, pycache))
        rows["native"].append(read_time("native", record, False, pycache))
        # the cache is written for a record settled for granwave.io._CACHE_MIN_AGE (2 s)
        old = time.time_ns() - 10**10
        os.utime(record, ns=(old, old))
        read_time("native", record, True, pycache)
        rows["cache"].append(read_time("native", record, True, pycache))
        rows["report_cached"].append(timed(report, py_env(True, pycache), cpu["report_cached"]))
    size = (work / "p_wave-0" / "layers.dat").stat().st_size / 1e6
    loop, line = rows["loop"], rows["line"]
    load.append(Path("/proc/loadavg").read_text().split()[0] if Path("/proc/loadavg").exists() else "?")
    print(f"P-wave scene, {args.repeats} repeats (median (min..max)); record {size:.1f} MB; "
          f"load average {load[0]} before, {load[1]} after")
    print(f"LAMMPS loop time                 {summary(loop)} s; CPU {summary(rows['loop_cpu'])} s")
    for key, label in (("line", "read line by line"), ("numpy", "read, numpy parser"), ("native", "read, C parser"),
                       ("cache", "read, cached")):
        print(f"{label:32s} {summary(rows[key])} s, speed-up {summary([a / b for a, b in zip(line, rows[key])])}x")
    for key, label in (("report", "granwave report, first read"), ("report_cached", "granwave report, cached")):
        print(f"{label:32s} {summary(rows[key])} s, / loop time {summary([a / b for a, b in zip(rows[key], loop)])}; "
              f"CPU {summary(cpu[key])} s, / loop CPU {summary([a / b for a, b in zip(cpu[key], rows['loop_cpu'])])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
