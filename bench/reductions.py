#!/usr/bin/env python3
"""granwave: model no more than a scene needs (doc/performance.md, of that title).

    bash bench/reductions.sh

Measures, on the P-wave scene of examples/benchmark/in.bench (1 rank,
repeats interleaved, median and spread), each reduction with the evidence
that the results do not change:

 1. frictionless model (gran/hooke/stickslip picks it when mu = 0 or
    kt = gammat = 0: no history, no torques, fix nve) against the full
    frictional machinery at mu = kt = 0 (stock gran/hooke/history with
    history and torques, rotations integrated by nve/sphere): cost, and the
    layer signals of both runs;
 2. thin periodic cross-section 4x4 against 16x16 (same 200 layers, same
    dt and steps): cost per atom-step and in total, and the difference of
    the per-layer signals;
 3. output: all 15 columns of all 200 layers every sample (as
    examples/p_wave) against only u_z of every 10th layer, against u_z of
    every layer from compute stress/layer with stress no or from stock
    compute displace/atom + ave/chunk (no stress, so no per-atom virial in
    the pair style), against no output.

Writes bench/results/reductions.json and the generated section of
doc/performance.md (between the REDUCTIONS markers).
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lmprun import BENCH_DECK, REPO, git_state, parse_timing, read_env, run_deck  # noqa: E402

from granwave import io as gio  # noqa: E402

KN = 1e5
FRICTION = {"kt": 0.2 * KN, "mus": 0.5}
NOFRICTION = {"kt": 0, "mus": 0}


def timed(env, work, var):
    out = run_deck(env, BENCH_DECK, work, var)
    t = parse_timing(out)
    return {"loop": t["loop"], "pair": t.get("Pair", 0.0), "modify": t.get("Modify", 0.0),
            "atom_steps": t["atoms"] * t["steps"], "ns_per_atom_step": t["loop"] / (t["atoms"] * t["steps"]) * 1e9}


def ms(values):
    return statistics.median(values), min(values), max(values)


def uz_field(path):
    """u_z (n_t, n_layers) of a stress/layer file (column 11 after Row)."""
    return gio.read_ave_time_vector(path).data[:, :, 11]


def read_chunks(path):
    """fix ave/chunk file: (n_t, n_chunks) of the last column."""
    blocks, cur, n = [], [], 0
    for line in Path(path).read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        if n == 0:
            n = int(f[1])
            cur = []
            continue
        cur.append(float(f[-1]))
        n -= 1
        if n == 0:
            blocks.append(cur)
    return np.array(blocks)


def rel_diff(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env", required=True)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--work", default="/tmp/granwave-reductions")
    ap.add_argument("--no-doc", action="store_true")
    args = ap.parse_args(argv)
    env = read_env(*args.env.split("=", 1))
    root = Path(args.work)
    res = {"meta": {"date": time.strftime("%Y-%m-%d %H:%M"), "version": env.version, "git": git_state(),
                    "repeats": args.repeats}}

    # --- 1 + 3: output variants and the frictionless reduction (3,200 particles, 1800 steps)
    base = {"ncell": 4, "nlayers": 200, "nsteps": 1800}
    variants = {
        "frictionless/all": dict(style="stickslip", output="all", **NOFRICTION),
        "frictionless/needed": dict(style="stickslip", output="needed", **NOFRICTION),
        "frictionless/motion": dict(style="stickslip", output="motion", **NOFRICTION),
        "frictionless/displacement": dict(style="stickslip", output="displacement", **NOFRICTION),
        "frictionless/none": dict(style="stickslip", output="none", **NOFRICTION),
        "frictional/all": dict(style="stickslip", output="all", **FRICTION),
        "frictional/needed": dict(style="stickslip", output="needed", **FRICTION),
        "frictional/motion": dict(style="stickslip", output="motion", **FRICTION),
        "frictional/displacement": dict(style="stickslip", output="displacement", **FRICTION),
        "frictional/none": dict(style="stickslip", output="none", **FRICTION),
        "full machinery at mu=kt=0 (gran/hooke/history + nve/sphere)/all":
            dict(style="hooke_history", output="all", rotations_forced=1, **NOFRICTION),
        # --- 2: cross-section (same steps)
        "16x16 frictionless/all": dict(style="stickslip", output="all", ncell=16, nsteps=600, **NOFRICTION),
        "4x4 frictionless/all (600 steps)": dict(style="stickslip", output="all", nsteps=600, **NOFRICTION),
        "16x16 frictional/all": dict(style="stickslip", output="all", ncell=16, nsteps=600, **FRICTION),
        "4x4 frictional/all (600 steps)": dict(style="stickslip", output="all", nsteps=600, **FRICTION),
    }
    times = {k: [] for k in variants}
    for rep in range(args.repeats):
        for name, var in variants.items():
            v = {**base, **var}
            work = root / name.replace("/", "_").replace(" ", "_").replace("=", "").replace("(", "").replace(")", "").replace("+", "")
            r = timed(env, work, v)
            times[name].append(r)
            print(f"[reductions {rep}] {name:60s} loop {r['loop']:.3f} s  {r['ns_per_atom_step']:.0f} ns/atom-step", flush=True)
    workdir = {name: root / name.replace("/", "_").replace(" ", "_").replace("=", "").replace("(", "").replace(")", "").replace("+", "")
               for name in variants}
    summary = {}
    for name, recs in times.items():
        summary[name] = {k: ms([r[k] for r in recs]) for k in ("loop", "pair", "modify", "ns_per_atom_step")}
        summary[name]["atom_steps"] = recs[0]["atom_steps"]
    res["summary"] = summary

    evidence = {}
    for model in ("frictionless", "frictional"):
        full = uz_field(workdir[f"{model}/all"] / "layers.dat")
        needed = gio.read_ave_time_vector(workdir[f"{model}/needed"] / "layers.dat").data[:, :, 0]
        evidence[f"{model}: needed vs all (u_z, every 10th layer)"] = rel_diff(needed, full[:, ::10][:, :needed.shape[1]])
        motion = gio.read_ave_time_vector(workdir[f"{model}/motion"] / "layers.dat").data[:, :, 0]
        evidence[f"{model}: stress/layer stress no vs all (u_z, all layers)"] = rel_diff(motion, full)
        disp = read_chunks(workdir[f"{model}/displacement"] / "layers.dat")
        # bin/1d may add an empty last bin at the box top (round-off of (hi - lo)/l0)
        evidence[f"{model}: displace/atom+ave/chunk vs stress/layer (u_z, all layers)"] = rel_diff(disp[:, :full.shape[1]], full)
    stock = uz_field(workdir["full machinery at mu=kt=0 (gran/hooke/history + nve/sphere)/all"] / "layers.dat")
    evidence["frictionless model vs full machinery at mu = kt = 0 (u_z, all layers)"] = \
        rel_diff(uz_field(workdir["frictionless/all"] / "layers.dat"), stock)
    for model in ("frictionless", "frictional"):
        big = uz_field(workdir[f"16x16 {model}/all"] / "layers.dat")
        small = uz_field(workdir[f"4x4 {model}/all (600 steps)"] / "layers.dat")
        evidence[f"{model}: 4x4 vs 16x16 cross-section (u_z, all layers, 600 steps)"] = rel_diff(small, big)
        a = gio.read_ave_time_vector(workdir[f"16x16 {model}/all"] / "layers.dat").data
        b = gio.read_ave_time_vector(workdir[f"4x4 {model}/all (600 steps)"] / "layers.dat").data
        evidence[f"{model}: 4x4 vs 16x16 cross-section (szz, all layers, 600 steps)"] = rel_diff(b[:, :, 5], a[:, :, 5])
    res["evidence"] = evidence

    def f(m, d=3):
        return f"{m[0]:.{d}g} ({m[1]:.{d}g}-{m[2]:.{d}g})"
    lines = [f"Measured {res['meta']['date']}, LAMMPS {env.version}, 1 rank, {args.repeats} repeats interleaved, "
             f"plugin from {res['meta']['git']}; 3,200 particles, 1,800 steps unless stated. Median (min-max).", "",
             "| run | loop (s) | Pair (s) | Modify (s) | ns/atom-step | cost vs reference |", "| --- | ---: | ---: | ---: | ---: | ---: |"]
    refs = {"frictionless": "frictionless/all", "frictional": "frictional/all",
            "full": "frictionless/all", "16x16 frictionless": "4x4 frictionless/all (600 steps)",
            "16x16 frictional": "4x4 frictional/all (600 steps)", "4x4": None}
    for name, s in summary.items():
        key = name.split("/")[0]
        ref = refs.get(key) or refs.get(key.split(" ")[0])
        if name.startswith("full"):
            ref = "frictionless/all"
        ratio = ""
        if ref and ref != name:
            ratio = f"{s['ns_per_atom_step'][0] / summary[ref]['ns_per_atom_step'][0]:.3g}x per atom-step of '{ref}'"
        lines.append(f"| {name} | {f(s['loop'])} | {f(s['pair'])} | {f(s['modify'])} | {f(s['ns_per_atom_step'])} | {ratio} |")
    lines += ["", "Evidence that the reduced runs give the same results (max |difference| / max |reference|):", "",
              "| comparison | relative difference |", "| --- | ---: |"]
    for k, v in evidence.items():
        lines.append(f"| {k} | {v:.3g} |")
    lines.append("")
    text = "\n".join(lines)
    print(text)
    out = REPO / "bench" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "reductions.json").write_text(json.dumps(res, indent=1))
    if not args.no_doc:
        doc = REPO / "doc" / "performance.md"
        begin, end = "<!-- REDUCTIONS:BEGIN (generated by bash bench/reductions.sh) -->", "<!-- REDUCTIONS:END -->"
        body = doc.read_text() if doc.exists() else "# Performance\n"
        if begin not in body:
            body += f"\n{begin}\n{end}\n"
        head, rest = body.split(begin, 1)
        _, tail = rest.split(end, 1)
        doc.write_text(head + begin + "\n" + text + "\n" + end + tail)


if __name__ == "__main__":
    main()
