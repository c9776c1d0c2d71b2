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


def write_tree_report(tree_dir: str, out_dir: str, only: Optional[Sequence[str]] = None,
                      log=lambda s: print(s, file=sys.stderr)) -> List[str]:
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


def write_reproduction(tree_dir: str, out_dir: str, only: Optional[Sequence[str]] = None,
                       log=lambda s: print(s, file=sys.stderr)) -> List[str]:
    """Write reproduction.md, reproduction.json and figures/ into out_dir (section 3's tree only)."""
    if not is_section3(tree_dir):
        raise ValueError(f"{tree_dir}: not the sweep of section 3 (examples/section3.toml): it lacks some of "
                         "its studies; 'granwave report' writes each run's report and a summary table for it")
    tree = sweep.read_tree(tree_dir)
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    results = analyse_tree(tree_dir, only, log)
    sections = []
    for name, result in results.items():
        mod = studies.module(name)
        runs = _runs(tree_dir, mod.STUDIES)
        figs = mod.plot(result, runs, fig_dir)
        sections.append(mod.markdown(result, [os.path.join("figures", f) for f in figs]))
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
