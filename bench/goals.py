#!/usr/bin/env python3
"""The Pair speed-up goals against gran/hooke/history read off bench/run.py results (no runs of its own).

    python3 bench/goals.py bench/results/pair-vs-history-none.json bench/results/pair-vs-history-all.json [...] [--doc]

A later file's rows replace an earlier one's (same LAMMPS, output, model, size).

Pair time of gran/hooke/history / Pair time of gran/hooke/stickslip in the same
repeat (median, min-max), 1 rank, against the goals (frictional >= 2.5x,
frictionless >= 5x), and the 2-rank efficiency T1 / (2 T2) of stickslip
(goal >= 0.9 at 51,200 and 409,600 particles).  --doc writes the tables into
doc/performance.md between the PAIR-GOALS markers.
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lmprun import REPO, write_marked_block  # noqa: E402

PAIR_GOAL = {"frictional": 2.5, "frictionless": 5.0}
EFFICIENCY_GOAL = 0.9
EFFICIENCY_SIZES = ("51200", "409600")


def spread(ms):
    return f"{ms[0]:.2f} ({ms[1]:.2f}-{ms[2]:.2f})"


def verdict(ms, goal):
    return "yes" if ms[0] >= goal else ("median no, max yes" if ms[2] >= goal else "no")


def tables(results):
    """A later file's rows replace an earlier one's of the same LAMMPS, output, model and size."""
    rows, eff, meta = {}, {}, []
    for d in results:
        meta.append(d["meta"])
        for r in d["summary"]:
            key = (r["version"], r["output"], r["model"], int(r["size"]))
            if r["style"] == "hooke_history" and r["ranks"] == 1 and "speedup_pair" in r:
                ss = next(s for s in d["summary"] if s["style"] == "stickslip" and s["ranks"] == 1
                          and s["lammps"] == r["lammps"] and s["size"] == r["size"] and s["model"] == r["model"])
                rows[key] = key + (r["speedup_pair"], ss["pair_core_ns_per_contact"][0],
                                   r["pair_core_ns_per_contact"][0], d["meta"]["git"])
            if r["style"] == "stickslip" and r["ranks"] == 2 and "efficiency" in r:
                eff[key] = key + (r["efficiency"], d["meta"]["git"])
    rows, eff = list(rows.values()), list(eff.values())
    out = []
    for m in meta:
        out.append(f"Measured {m['date']} on `{m['host']}` ({m['cpu']}), {m['repeats']} repeats, plugin "
                   f"{m['git']}, output `{m.get('output', '?')}`.")
    out += ["", "Pair time per contact (1 rank, median) and the Pair speed-up over gran/hooke/history in the "
            "same repeat (median (min-max)):", "",
            "| LAMMPS | output | model | particles | stickslip ns/contact | gran/hooke/history ns/contact "
            "| Pair speed-up | goal | met? | plugin |", "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- | --- |"]
    for v, o, m, n, sp, a, b, git in sorted(rows, key=lambda t: (t[0], t[1], t[2], t[3])):
        out.append(f"| {v} | {o} | {m} | {n:,} | {a:.1f} | {b:.1f} | {spread(sp)} | {PAIR_GOAL[m]:g}x "
                   f"| {verdict(sp, PAIR_GOAL[m])} | {git} |")
    if eff:
        out += ["", "| LAMMPS | output | model | particles | 2-rank efficiency (stickslip) | goal | met? | plugin |",
                "| --- | --- | --- | ---: | ---: | ---: | --- | --- |"]
        for v, o, m, n, e, git in sorted(eff, key=lambda t: (t[0], t[1], t[2], t[3])):
            goal = f"{EFFICIENCY_GOAL:g}" if str(n) in EFFICIENCY_SIZES else "-"
            met = verdict(e, EFFICIENCY_GOAL) if str(n) in EFFICIENCY_SIZES else "-"
            out.append(f"| {v} | {o} | {m} | {n:,} | {spread(e)} | {goal} | {met} | {git} |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="+", help="bench/results/*.json of bench/run.py")
    ap.add_argument("--doc", action="store_true", help="write the tables into doc/performance.md")
    args = ap.parse_args(argv)
    results = []
    for path in args.results:
        d = json.loads(Path(path).read_text())
        outputs = {r["output"] for r in d["summary"]}
        d["meta"]["output"] = ", ".join(sorted(outputs))
        results.append(d)
    text = tables(results)
    print(text)
    if args.doc:
        write_marked_block(REPO / "doc" / "performance.md", "PAIR-GOALS", "bench/goals.py --doc", "Performance", text)


if __name__ == "__main__":
    main()
