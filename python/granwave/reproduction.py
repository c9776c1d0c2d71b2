"""The report of a sweep tree (``granwave report TREE``): doc/reproduction.md for section 3's.

A tree is section 3's when it holds the main study of every study module of
:mod:`granwave.studies` (the sweep of examples/section3.toml); each module then
analyses its runs, draws its figures and writes its section, and this module
only collects them. Any other tree gets each run's report and a summary
table (:mod:`granwave.sweep_report`).
"""

from __future__ import annotations

import json
import os
import pickle
import sys
import time
from typing import Dict, List, Optional, Sequence

from . import studies, sweep
from .studies import _common

__all__ = ["is_section3", "analyse_tree", "write_reproduction", "write_tree_report"]


def is_section3(tree_dir: str) -> bool:
    """True when the tree holds the main study of every module in :data:`granwave.studies.ORDER`."""
    present = {s["name"] for s in sweep.read_tree(tree_dir)["studies"]}
    return all(studies.module(name).STUDIES[0] in present for name in studies.ORDER)


def _print_log(text: str) -> None:
    print(text, file=sys.stderr)


def write_tree_report(tree_dir: str, out_dir: str, only: Optional[Sequence[str]] = None,
                      log=_print_log) -> List[str]:
    """Section 3's document for section 3's tree (:func:`write_reproduction`), else the
    sweep summary with every run's report (:func:`granwave.sweep_report.write_sweep_report`)."""
    if is_section3(tree_dir):
        return write_reproduction(tree_dir, out_dir, only, log)
    if only:
        raise ValueError(f"--study {list(only)}: a module of section 3's document; this tree is not section 3's "
                         "sweep (it lacks some of its studies), so each run gets its own report")
    from . import sweep_report

    return sweep_report.write_sweep_report(tree_dir, out_dir, log)


def _runs(tree_dir: str, names: Sequence[str]) -> Dict[str, List[dict]]:
    present = {s["name"] for s in sweep.read_tree(tree_dir)["studies"]}
    return {n: sweep.study_runs(tree_dir, n) for n in names if n in present}


def analyse_tree(tree_dir: str, only: Optional[Sequence[str]] = None, log=None) -> Dict[str, dict]:
    """Results of every study module whose main study is in the tree."""
    out = {}
    for name in only or studies.ORDER:
        mod = studies.module(name)
        runs = _runs(tree_dir, mod.STUDIES)
        if not runs.get(mod.STUDIES[0]):
            continue
        t0 = time.monotonic()
        out[name] = mod.analyse(runs)
        if log:
            log(f"granwave report: {name}: {sum(len(r) for r in runs.values())} runs analysed "
                f"in {time.monotonic() - t0:.1f} s")
    return out


def _study(tree_dir: str, name: str, fig_dir: str, log):
    """(result, markdown section) of one study module (analysis, figures, text), or None
    when its main study is not in the tree."""
    result = analyse_tree(tree_dir, [name], log).get(name)
    if result is None:
        return None
    mod = studies.module(name)
    figs = mod.plot(result, _runs(tree_dir, mod.STUDIES), fig_dir)
    return result, mod.markdown(result, [os.path.join("figures", f) for f in figs])


def _studies_in_parallel(tree_dir: str, names: Sequence[str], fig_dir: str, log):
    """Every module's :func:`_study`, in worker processes (one per core, or $GRANWAVE_JOBS;
    the modules read separate runs), most runs first; results and sections in the order of
    ``names``. The workers log to stderr unless ``log`` is None or can be pickled."""
    import concurrent.futures
    import multiprocessing

    jobs = os.environ.get("GRANWAVE_JOBS", "")
    jobs = min(len(names), int(jobs) if jobs.isdigit() and int(jobs) > 0 else os.cpu_count() or 1)
    if jobs < 2:
        done = {n: _study(tree_dir, n, fig_dir, log) for n in names}
    else:
        count = {n: sum(len(r) for r in _runs(tree_dir, studies.module(n).STUDIES).values()) for n in names}
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("fork" if "fork" in methods else None)
        try:
            pickle.dumps(log)
        except Exception:    # a lambda or closure does not reach a worker process
            log = _print_log
        with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=ctx) as pool:
            futures = {n: pool.submit(_study, tree_dir, n, fig_dir, log)
                       for n in sorted(names, key=lambda n: -count[n])}
            done = {n: futures[n].result() for n in names}
    results = {n: d[0] for n, d in done.items() if d is not None}
    return results, [d[1] for d in done.values() if d is not None]


def write_reproduction(tree_dir: str, out_dir: str, only: Optional[Sequence[str]] = None,
                       log=_print_log) -> List[str]:
    """Write reproduction.md, reproduction.json and figures/ into out_dir (section 3's tree only)."""
    if not is_section3(tree_dir):
        raise ValueError(f"{tree_dir}: not the sweep of section 3 (examples/section3.toml): it lacks some of "
                         "its studies; 'granwave report' writes each run's report and a summary table for it")
    tree = sweep.read_tree(tree_dir)
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    results, sections = _studies_in_parallel(tree_dir, only or studies.ORDER, fig_dir, log)
    engine = os.path.basename(os.path.dirname(os.path.dirname(tree["lmp"][0]))) if tree.get("lmp") else "?"
    head = ["# Reproduction of section 3 of Mouraille & Luding (2006)", "",
            f"Written by `granwave report` from a sweep tree of `examples/section3.toml`'s studies "
            f"(LAMMPS {engine}, {time.strftime('%Y-%m-%d', time.gmtime())}); `bash examples/run_all.sh` "
            "runs that sweep and this report.",
            "Numbers are measured from those runs unless their column or sentence names them as theory "
            "(the lattice, the layer chain, eq. 10) or as derived from measured ones; the paper's values are "
            "from its text (granwave/paper.py). Each verdict (agrees, differs, holds) is computed from the "
            "numbers it summarises and states its threshold; differences from the paper above "
            f"{_common.REASON_THRESHOLD_PERCENT:g} % carry a reason, measured or marked as not explained.", ""]
    md = os.path.join(out_dir, "reproduction.md")
    with open(md, "w") as fh:
        fh.write("\n".join(head) + "\n" + "\n\n".join(s.rstrip() for s in sections) + "\n")
    js = os.path.join(out_dir, "reproduction.json")
    with open(js, "w") as fh:
        json.dump({"schema": "granwave-reproduction/1", "studies": results}, fh, indent=1, default=float)
    return [md, js] + sorted(os.path.join(fig_dir, f) for f in os.listdir(fig_dir))
