"""The report of a sweep tree of one's own (``granwave report TREE`` when TREE is not section 3's).

Every finished run gets its own report (:func:`granwave.report.write_report`,
in ``OUT/<study>/<run>/``), and one summary table holds a row per run, done or
failed: its study, name and varied variables, V1, the front speed and omega0
(the sine fit), the status of its report and, for a failed run or analysis,
the error. Written as summary.md, summary.csv and summary.json.
"""

from __future__ import annotations

import csv
import json
import math
import os
from typing import Dict, List, Optional

from . import sweep
from .analysis import analyse_run
from .logs import error_line
from .report import write_report
from .run import load_run

__all__ = ["SUMMARY_SCHEMA", "summary_rows", "write_sweep_report"]

#: Identifies the layout of summary.json.
SUMMARY_SCHEMA = "granwave-sweep-summary/1"


def _failed_error(run_dir: str) -> str:
    """The engine's error of a failed run: its ERROR line in lmp.out (or the last line), with the exit code."""
    info = {}
    try:
        with open(os.path.join(run_dir, "failed.json")) as fh:
            info = json.load(fh)
    except (OSError, ValueError):
        pass
    try:
        with open(os.path.join(run_dir, "lmp.out"), errors="replace") as fh:
            line = error_line(fh.read())
    except OSError:
        line = None
    code = info.get("returncode")
    return (line or "no error message in lmp.out") + ("" if code is None else f" (exit {code})")


def summary_rows(tree_dir: str, out_dir: str, log=None) -> List[Dict[str, object]]:
    """Analyse and report every run of the tree; one row per run (dicts, JSON-ready)."""
    rows = []
    for study in sweep.read_tree(tree_dir)["studies"]:
        for r in study["runs"]:
            d = os.path.join(tree_dir, study["name"], r["name"])
            row: Dict[str, object] = {"study": study["name"], "run": r["name"], "varied": dict(r["varied"]),
                                      "V1": None, "front_speed": None, "omega0": None, "status": None,
                                      "not_measured": [], "error": None, "report": None}
            if os.path.isfile(os.path.join(d, "failed.json")):
                row.update(status="run failed", error=_failed_error(d))
            elif not os.path.isfile(os.path.join(d, "done.json")):
                row.update(status="not run", error="no done.json or failed.json (the sweep did not reach it)")
            else:
                try:
                    run = load_run(d)
                    res = analyse_run(run)
                    files = write_report(run, res, os.path.join(out_dir, study["name"], r["name"]))
                except (OSError, ValueError, KeyError) as exc:
                    row.update(status="analysis failed", error=f"{type(exc).__name__}: {exc}")
                else:
                    front = res.front[0] if res.front is not None else None
                    row.update(V1=_finite(None if res.linear is None else res.linear.velocity),
                               front_speed=_finite(None if front is None else front.velocity),
                               omega0=_finite(None if res.fit is None else res.fit.omega0),
                               status="complete" if not res.missing else f"{len(res.missing)} not measured",
                               not_measured=[f"{what}: {why}" for what, why in res.missing],
                               report=os.path.relpath(next(f for f in files if f.endswith("report.md")), out_dir))
            if log:
                log(f"granwave report: {study['name']}/{r['name']}: {row['status']}")
            rows.append(row)
    return rows


def _finite(x: Optional[float]) -> Optional[float]:
    return None if x is None or not math.isfinite(x) else float(x)


def _num(x: Optional[float], digits: int = 6) -> str:
    return "n/a" if x is None else f"{x:.{digits}g}"


def _varied_names(rows: List[Dict[str, object]]) -> List[str]:
    names: List[str] = []
    for row in rows:
        names += [k for k in row["varied"] if k not in names]  # type: ignore[union-attr]
    return names


def write_sweep_report(tree_dir: str, out_dir: str, log=None) -> List[str]:
    """Each run's report and summary.md, summary.csv, summary.json in out_dir; returns the summary paths."""
    os.makedirs(out_dir, exist_ok=True)
    rows = summary_rows(tree_dir, out_dir, log)
    names = _varied_names(rows)
    n_done = sum(1 for r in rows if r["report"] is not None)
    md = ["# Sweep summary", "",
          f"`granwave report` over the sweep tree {os.path.basename(os.path.abspath(tree_dir))}: {len(rows)} runs, "
          f"{n_done} reported, {len(rows) - n_done} without a report. V1: linear fit of the tracked stress "
          "peaks; front speed: a step source's front (blank for other sources); omega0: the sine fit of the "
          "dispersion (spacing fft). Each run's own report is linked.", "",
          "| study | run | " + " | ".join(names) + (" | " if names else "") +
          "V1 (m/s) | front speed (m/s) | omega0 (1/s) | status | error |",
          "| --- | --- | " + "--- | " * len(names) + "--- | --- | --- | --- | --- |"]
    for r in rows:
        run = f"[{r['run']}]({r['report']})" if r["report"] else str(r["run"])
        md.append(f"| {r['study']} | {run} | " + "".join(f"{r['varied'].get(k, '')} | " for k in names) +
                  f"{_num(r['V1'])} | {_num(r['front_speed'])} | {_num(r['omega0'])} | {r['status']} | "
                  f"{(r['error'] or '').replace('|', '/')} |")
    paths = [os.path.join(out_dir, f"summary.{ext}") for ext in ("md", "csv", "json")]
    with open(paths[0], "w", encoding="utf-8") as fh:
        fh.write("\n".join(md) + "\n")
    with open(paths[1], "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["study", "run"] + names + ["V1_m_per_s", "front_speed_m_per_s", "omega0_per_s", "status",
                                               "error", "report"])
        for r in rows:
            w.writerow([r["study"], r["run"]] + [r["varied"].get(k, "") for k in names] +
                       ["" if r[k] is None else repr(float(r[k])) for k in ("V1", "front_speed", "omega0")] +
                       [r["status"], r["error"] or "", r["report"] or ""])
    with open(paths[2], "w", encoding="utf-8") as fh:
        json.dump({"schema": SUMMARY_SCHEMA, "units": {"V1": "m/s", "front_speed": "m/s", "omega0": "1/s"},
                   "runs": rows}, fh, indent=1, allow_nan=False)
        fh.write("\n")
    return paths
