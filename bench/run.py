#!/usr/bin/env python3
"""granwave benchmark: gran/hooke/stickslip against the stock LAMMPS styles.

Run through bench/run.sh (it builds/sources the LAMMPS environments):

    bash bench/run.sh                 # 3,200 and 51,200 particles, LAMMPS new and old
    bash bench/run.sh --large         # also 409,600 particles (heavy on 2 cores)
    bash bench/run.sh --quick         # 1 repeat, 3,200 particles only (smoke test)

Scene: examples/benchmark/in.bench = the P-wave scene of examples/p_wave on
the shared packing (examples/common/fcc_packing.lmp) with the same fixes,
compute stress/layer and layer output for every pair style; only the pair
style differs (stock styles at equal physics: same kn, kt, mu, zero damping).

For every (LAMMPS version, size, model, ranks) the styles are run
round-robin inside each repeat, so that ratios are taken between runs made
at nearly the same time (the machine is shared); the ratio of each repeat is
kept and the median and the spread (min..max) over the repeats reported.

Writes bench/results/<tag>.json (raw runs), bench/results/<tag>.csv,
doc/performance.png and the generated tables of doc/performance.md (between
the BENCH-TABLES markers; the hand-written text around them is kept).
"""
from __future__ import annotations

import argparse
import os
import hashlib
import csv
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lmprun import BENCH_DECK, REPO, STOCK_LABEL, bench_value, cpu_model, git_state, parse_timing, read_env, run_deck, write_marked_block  # noqa: E402

KN = 1e5
SIZES = {  # name: (ncell, nlayers)
    "3200": (4, 200),
    "51200": (16, 200),
    "409600": (32, 400),
}
# the law of the packing (examples/common/fcc_packing.lmp -var law), its two models
# and the styles run against gran/*/stickslip at equal physics (pair_style.lmp)
LAWS = {
    "linear": {
        "models": {"frictionless": {"kt": 0, "mus": 0}, "frictional": {"kt": 0.2 * KN, "mus": 0.5}},
        "styles": {"frictionless": ["stickslip", "hooke_history", "granular", "hooke"],
                   "frictional": ["stickslip", "hooke_history", "granular"]},
        # speed-up targets of Pair/loop time against this stock style
        "reference": "hooke_history", "targets": {"frictionless": 2.0, "frictional": 1.5},
    },
    # Hertz (N/m^2): kn 2e9 gives the tangent stiffness (3/2) kn a0 = 9.5e4 N/m at the
    # packing's delta/d = 1e-3, about the linear law's k; undamped (e = 1)
    "hertz": {
        "models": {"frictionless": {"law": "hertz", "kn": 2e9, "kt": 0, "mus": 0},
                   "frictional": {"law": "hertz", "kn": 2e9, "kt": 0.4e9, "mus": 0.5}},
        "styles": {"frictionless": ["stickslip", "hertz_history"],
                   "frictional": ["stickslip", "hertz_history", "granular_hertz"]},
        "reference": "hertz_history", "targets": {"frictionless": 4.0, "frictional": 2.5},
    },
}
MODELS = LAWS["linear"]["models"]
STYLES = LAWS["linear"]["styles"]
ATOM_STEPS = 6e6      # per run (about 1-3 s on one core)
MIN_STEPS = 150


def nsteps_for(natoms: int, scale: float) -> int:
    return int(max(MIN_STEPS, round(ATOM_STEPS * scale / natoms / 10.0) * 10))


def one_run(env, size, model, style, ranks, steps, workroot, output="all"):
    ncell, nlayers = SIZES[size]
    variables = {"style": style, "ncell": ncell, "nlayers": nlayers, "nsteps": steps, "output": output,
                 **MODELS[model]}
    work = workroot / f"{env.name}-{MODELS[model].get('law', 'linear')}-{size}-{model}-{style}-np{ranks}-{output}"
    t0 = time.time()
    text = run_deck(env, BENCH_DECK, work, variables, nprocs=ranks)
    wall = time.time() - t0
    t = parse_timing(text)
    contacts = bench_value(text, "contacts")
    n, s, p = t["atoms"], t["steps"], t["procs"]
    rec = {
        "lammps": env.name, "version": env.version, "size": size, "model": model, "style": style,
        "ranks": ranks, "output": output, "steps": s, "atoms": n, "contacts": contacts,
        "timers": {k: t.get(k, 0.0) for k in ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")},
        # CPU time of the Pair section (timer full of in.bench): the time the law took on a
        # machine shared with other work, where wall time also holds the waits for a core
        "pair_cpu": t.get("cpu", {}).get("Pair"),
        "loop": t["loop"], "process_wall": wall,
        "atom_steps_per_s": n * s / t["loop"],
        "core_ns_per_atom_step": t["loop"] * p / (n * s) * 1e9,
        "pair_core_ns_per_contact": t.get("Pair", 0.0) * p / (contacts * s) * 1e9 if contacts else None,
        "ke_end": bench_value(text, "ke"),
    }
    return rec


def med_spread(values):
    values = [v for v in values if v is not None]
    if not values:
        return None, None, None
    return statistics.median(values), min(values), max(values)


def summarise(records):
    """Group by (lammps, size, model, ranks, style) -> medians; ratios per repeat."""
    groups = {}
    for r in records:
        key = (r["lammps"], r["size"], r["model"], r["ranks"], r["output"])
        groups.setdefault(key, {}).setdefault(r["style"], []).append(r)
    rows = []
    for key, by_style in sorted(groups.items(), key=lambda kv: (kv[0][0], int(kv[0][1]), kv[0][2], kv[0][3])):
        ss = by_style.get("stickslip", [])
        for style, recs in by_style.items():
            row = dict(zip(("lammps", "size", "model", "ranks", "output"), key))
            row["style"] = style
            row["version"] = recs[0]["version"]
            row["repeats"] = len(recs)
            row["contacts"] = recs[0]["contacts"]
            for name, f in (("Matom_steps_per_s", lambda r: r["atom_steps_per_s"] / 1e6),
                            ("core_ns_per_atom_step", lambda r: r["core_ns_per_atom_step"]),
                            ("pair_core_ns_per_contact", lambda r: r["pair_core_ns_per_contact"]),
                            ("pair_fraction", lambda r: r["timers"]["Pair"] / r["loop"]),
                            ("modify_fraction", lambda r: r["timers"]["Modify"] / r["loop"])):
                row[name] = med_spread([f(r) for r in recs])
            # paired ratios (same repeat index): throughput of stickslip / this style
            if style != "stickslip" and ss:
                pairs = list(zip(sorted(ss, key=lambda r: r["repeat"]), sorted(recs, key=lambda r: r["repeat"])))
                row["speedup_loop"] = med_spread([b["loop"] / a["loop"] for a, b in pairs])
                row["speedup_pair"] = med_spread([b["timers"]["Pair"] / a["timers"]["Pair"] for a, b in pairs])
                row["speedup_pair_cpu"] = med_spread([b["pair_cpu"] / a["pair_cpu"] for a, b in pairs
                                                      if a.get("pair_cpu") and b.get("pair_cpu")])
            rows.append(row)
    # 2-rank parallel efficiency: T1 / (2 T2), median over repeats (paired)
    for row in rows:
        if row["ranks"] != 2:
            continue
        one = [r for r in records if r["lammps"] == row["lammps"] and r["size"] == row["size"]
               and r["model"] == row["model"] and r["style"] == row["style"] and r["ranks"] == 1
               and r["output"] == row["output"]]
        two = [r for r in records if r["lammps"] == row["lammps"] and r["size"] == row["size"]
               and r["model"] == row["model"] and r["style"] == row["style"] and r["ranks"] == 2
               and r["output"] == row["output"]]
        if one and two:
            p1 = {r["repeat"]: r["core_ns_per_atom_step"] for r in one}
            row["efficiency"] = med_spread([p1[r["repeat"]] / r["core_ns_per_atom_step"] for r in two
                                            if r["repeat"] in p1])
    return rows


def pair_target_ratio(row):
    """The Pair ratio a target is judged on: the CPU-time ratio's median where the runs
    have it (timer full), else the wall-time ratio's."""
    cpu = row.get("speedup_pair_cpu")
    return cpu[0] if cpu and cpu[0] is not None else row["speedup_pair"][0]


def style_label(style, law):
    """The pair style a run's 'style' names (stickslip: the law's own granwave style)."""
    return "gran/hertz/stickslip" if style == "stickslip" and law == "hertz" else STOCK_LABEL[style]


def fmt(ms, digits=3, pct=False):
    if ms is None or ms[0] is None:
        return "-"
    m, lo, hi = ms
    if pct:
        return f"{100 * m:.0f}%"
    if lo == hi:
        return f"{m:.{digits}g}"
    return f"{m:.{digits}g} ({lo:.{digits}g}-{hi:.{digits}g})"


def tables_markdown(rows, meta):
    lines = [f"Measured {meta['date']} on `{meta['host']}` ({meta['cpu']}), {meta['repeats']} repeats, "
             f"plugin built from {meta['git']}. Median (min-max over repeats). "
             "Throughput = atoms x steps / loop time (wall); core-ns = loop (or Pair) time x ranks; "
             "speed-up = stock time / stickslip time of the same repeat (>1: stickslip faster); "
             "Pair CPU = the Pair section's CPU time (LAMMPS' timer full), which leaves out the waits "
             "for a core that a shared machine adds to its wall time. "
             f"Scene output (in.bench): {', '.join(sorted({r['output'] for r in rows}))}.", ""]
    for lammps in sorted({r["lammps"] for r in rows}, reverse=True):
        sub = [r for r in rows if r["lammps"] == lammps]
        lines += [f"### LAMMPS {sub[0]['version']} ({lammps})", "",
                  "| particles | model | ranks | style | M atom-steps/s | core-ns/atom-step | Pair core-ns/contact | Pair % | Modify % | speed-up loop | speed-up Pair | speed-up Pair CPU | 2-rank eff. |",
                  "| ---: | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for r in sub:
            lines.append("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
                r["size"], r["model"], r["ranks"], style_label(r["style"], meta.get("law", "linear")),
                fmt(r["Matom_steps_per_s"]),
                fmt(r["core_ns_per_atom_step"]), fmt(r["pair_core_ns_per_contact"]),
                fmt(r["pair_fraction"], pct=True), fmt(r["modify_fraction"], pct=True),
                fmt(r.get("speedup_loop")), fmt(r.get("speedup_pair")), fmt(r.get("speedup_pair_cpu")),
                fmt(r.get("efficiency"), 2)))
        lines.append("")
    # targets
    law = LAWS[meta.get("law", "linear")]
    reference = STOCK_LABEL[law["reference"]]
    lines += [f"### Speed targets against {reference}", "",
              "met?: the loop time's median ratio meets the target (yes), else the Pair time's, by CPU "
              "time where the run has it, else by wall time (Pair only), else no.", "",
              "| LAMMPS | particles | ranks | target | measured (loop) | measured (Pair only) | measured (Pair CPU) | met? |",
              "| --- | ---: | ---: | --- | ---: | ---: | ---: | --- |"]
    for r in rows:
        if r["style"] != law["reference"]:
            continue
        target = law["targets"][r["model"]]
        lm, pm = r["speedup_loop"][0], pair_target_ratio(r)
        verdict = "yes" if lm >= target else ("Pair only" if pm >= target else "no")
        scene = "" if r["output"] == "all" else f" (output {r['output']})"
        lines.append(f"| {r['lammps']} | {r['size']} | {r['ranks']} | {r['model']} >= {target}x {reference}{scene} "
                     f"| {fmt(r['speedup_loop'])} | {fmt(r['speedup_pair'])} | {fmt(r.get('speedup_pair_cpu'))} "
                     f"| {verdict} |")
    effs = [r for r in rows if r["ranks"] == 2 and r["style"] == "stickslip" and r.get("efficiency")]
    for r in effs:
        ok = "yes" if r["efficiency"][0] >= 0.9 else "no"
        lines.append(f"| {r['lammps']} | {r['size']} | 2 | {r['model']} 2-rank efficiency >= 90% "
                     f"(target stated at 409,600) | {fmt(r['efficiency'], 2)} | | | {ok} |")
    lines.append("")
    return "\n".join(lines)


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    lammps_names = sorted({r["lammps"] for r in rows}, reverse=True)
    fig, axes = plt.subplots(len(lammps_names), 2, figsize=(12, 4.2 * len(lammps_names)), squeeze=False)
    colors = {"stickslip": "tab:red", "hooke_history": "tab:blue", "granular": "tab:green", "hooke": "tab:gray"}
    for i, lammps in enumerate(lammps_names):
        for j, model in enumerate(("frictionless", "frictional")):
            ax = axes[i, j]
            sub = [r for r in rows if r["lammps"] == lammps and r["model"] == model and r["output"] == "all"]
            cases = sorted({(int(r["size"]), r["ranks"]) for r in sub})
            styles = [s for s in STYLES[model] if any(r["style"] == s for r in sub)]
            w = 0.8 / max(len(styles), 1)
            for k, style in enumerate(styles):
                ys, lo, hi = [], [], []
                for (size, ranks) in cases:
                    r = next((r for r in sub if int(r["size"]) == size and r["ranks"] == ranks and r["style"] == style), None)
                    m = r["Matom_steps_per_s"] if r else (np.nan, np.nan, np.nan)
                    ys.append(m[0]); lo.append(m[0] - m[1]); hi.append(m[2] - m[0])
                x = np.arange(len(cases)) + (k - (len(styles) - 1) / 2) * w
                ax.bar(x, ys, w, yerr=[lo, hi], capsize=2, color=colors[style], label=STOCK_LABEL[style])
            ax.set_xticks(np.arange(len(cases)))
            ax.set_xticklabels([f"{s:,} p\n{r} rank{'s' if r > 1 else ''}" for s, r in cases], fontsize=8)
            ax.set_ylabel("million atom-steps / s (wall)")
            ax.set_title(f"{model}, LAMMPS {sub[0]['version'] if sub else lammps}", fontsize=9)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env", action="append", required=True, help="NAME=path of a tools/build.sh env file")
    ap.add_argument("--large", action="store_true", help="add 409,600 particles (32x32x400)")
    ap.add_argument("--quick", action="store_true", help="3,200 particles, 1 repeat, 1 rank")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--sizes", default=None, help="comma list among 3200,51200,409600")
    ap.add_argument("--scale", type=float, default=1.0, help="scale the number of steps")
    ap.add_argument("--styles", default=None, help="comma list among stickslip,hooke_history,granular,hooke")
    ap.add_argument("--output", default="all", choices=["all", "needed", "motion", "displacement", "none"],
                    help="what the scene records (in.bench): all = as examples/p_wave")
    ap.add_argument("--law", default="linear", choices=sorted(LAWS),
                    help="the packing's contact law: linear (gran/hooke/stickslip) or hertz (gran/hertz/stickslip)")
    ap.add_argument("--tag", default=None, help="results name (default bench; bench-hertz, or bench-hertz-OUTPUT unless --output all, for --law hertz)")
    ap.add_argument("--no-doc", action="store_true", help="do not touch doc/performance.*")
    ap.add_argument("--work", default="/tmp/granwave-bench")
    ap.add_argument("--resume", action="store_true", help="keep the runs of an interrupted bench (same arguments)")
    args = ap.parse_args(argv)

    global MODELS, STYLES
    MODELS, STYLES = LAWS[args.law]["models"], LAWS[args.law]["styles"]
    # Hertz: one file per output (bench-hertz.json for all, bench-hertz-none.json ...)
    args.tag = args.tag or ("bench" if args.law == "linear" else
                            f"bench-{args.law}" + ("" if args.output == "all" else f"-{args.output}"))
    envs = [read_env(*e.split("=", 1)) for e in args.env]
    sizes = args.sizes.split(",") if args.sizes else ["3200", "51200"] + (["409600"] if args.large else [])
    ranks = [int(r) for r in args.ranks.split(",")]
    repeats = args.repeats
    if args.quick:
        sizes, ranks, repeats = ["3200"], [1], 1
    workroot = Path(args.work)
    git_at_start = git_state()    # the plugin was built from this tree by bench/run.sh
    records = []
    cases = [(env, size, model, r) for env in envs for size in sizes for model in MODELS for r in ranks]
    total = sum(len([s for s in STYLES[m] if not args.styles or s in args.styles.split(",")])
                for _, _, m, _ in cases) * repeats
    done = 0
    partial = workroot / f"{args.tag}.partial.json"
    workroot.mkdir(parents=True, exist_ok=True)
    if args.resume and partial.exists():
        records = json.loads(partial.read_text())
    have = {(r["repeat"], r["lammps"], r["size"], r["model"], r["style"], r["ranks"]) for r in records}
    for rep in range(repeats):
        for env, size, model, r in cases:
            steps = nsteps_for(SIZES[size][0] ** 2 * SIZES[size][1] * 2, args.scale)
            for style in STYLES[model]:
                if args.styles and style not in args.styles.split(","):
                    continue
                if (rep, env.name, size, model, style, r) in have:
                    done += 1
                    continue
                rec = one_run(env, size, model, style, r, steps, workroot, output=args.output)
                rec["repeat"] = rep
                records.append(rec)
                partial.write_text(json.dumps(records))
                done += 1
                print(f"[bench {done}/{total}] {env.name} {size} {model:12s} np{r} {style:14s} "
                      f"{rec['atom_steps_per_s'] / 1e6:7.3f} M atom-steps/s  Pair {rec['timers']['Pair']:.3f} s "
                      f"of {rec['loop']:.3f} s", flush=True)

    import platform
    cpu = cpu_model()
    meta = {"date": time.strftime("%Y-%m-%d %H:%M"), "host": platform.node(), "cpu": cpu, "law": args.law,
            "repeats": repeats, "git": git_at_start, "argv": [a.replace(os.path.expanduser("~"), "~") for a in sys.argv[1:]],
            "plugins": {e.name: {"path": e.plugin, "sha1": hashlib.sha1(Path(e.plugin).read_bytes()).hexdigest()[:12]}
                        for e in envs}}
    rows = summarise(records)
    outdir = REPO / "bench" / "results"
    outdir.mkdir(parents=True, exist_ok=True)
    (outdir / f"{args.tag}.json").write_text(json.dumps({"meta": meta, "runs": records, "summary": rows}, indent=1))
    with open(outdir / f"{args.tag}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["lammps", "size", "model", "ranks", "style", "Matom_steps_per_s", "core_ns_per_atom_step",
                    "pair_core_ns_per_contact", "speedup_loop", "speedup_pair", "speedup_pair_cpu", "efficiency"])
        for r in rows:
            w.writerow([r["lammps"], r["size"], r["model"], r["ranks"], r["style"]] +
                       [None if r.get(k) is None else r[k][0] for k in
                        ("Matom_steps_per_s", "core_ns_per_atom_step", "pair_core_ns_per_contact",
                         "speedup_loop", "speedup_pair", "speedup_pair_cpu", "efficiency")])
    tables = tables_markdown(rows, meta)
    print(tables)
    if not args.no_doc and not args.quick and args.law == "linear" and args.output == "all":
        plot(rows, REPO / "doc" / "performance.png")
        write_marked_block(REPO / "doc" / "performance.md", "BENCH", "bench/run.sh", "Performance", tables)
        print(f"wrote doc/performance.md, doc/performance.png, bench/results/{args.tag}.json")
    elif not args.no_doc and not args.quick and args.law != "linear":
        block = f"BENCH-{args.law.upper()}-{args.output.upper()}"
        write_marked_block(REPO / "doc" / "performance.md", block, f"bench/run.sh --law {args.law} --output {args.output}",
                           "Performance", tables)
        print(f"wrote doc/performance.md ({block}), bench/results/{args.tag}.json")


if __name__ == "__main__":
    main()
